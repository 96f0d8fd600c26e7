// Fast DDS implementation of the transport seam. The only file of the runtime
// that includes Fast DDS headers.
//
// One generic TopicDataType carries the CDR bytes of any topic type, under the
// topic type's own name ("vg::PointCloud"), so it matches typed endpoints of any
// vendor. It sends no TypeInformation (Cyclone rejects endpoints that do).
//
// Data sharing (QosSpec::max_sample_bytes > 0, docs/graph.md "Large samples"):
// the same CDR bytes, but the type declares itself bounded, so Fast DDS keeps
// the writer's history in shared memory and a reader of another participant on
// this host reads the sample from there (one copy in, one copy out; no RTPS
// fragments through a transport). Readers that cannot share (Cyclone DDS,
// another host, a reader without the bound) still get it through SHM/UDP. Fast
// DDS 2.9 requires of the type only is_bounded() plus a PREALLOCATED history
// and no key; loans (loan_sample) would need is_plain(), i.e. a fixed-size C
// layout instead of CDR, which the seam (CDR bytes) and Cyclone interop rule out:
// Fast DDS 2.9.1 sends a loaned sample to every reader that cannot share at the
// type's whole fixed size and never calls serialize() for it, so the topic's CDR
// cannot go on the wire at its length (tests/integration/fastdds_loans_test.cc,
// deploy/large-samples.md "Zero-copy (loans)").
#include <vacgrasp/runtime/transport.hpp>

#include "transport_detail.hpp"  // runtime/src

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/core/LoanableSequence.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>

namespace vacgrasp {
namespace {

namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

constexpr std::uint32_t kShmSegmentBytes = 32u * 1024u * 1024u;
constexpr std::uint32_t kSocketBufferBytes = 4u * 1024u * 1024u;
constexpr std::uint32_t kInitialPeersRange = 32;  // participant ids probed per initial peer

// A sample as bytes: what the generic type serializes from and into.
using Bytes = std::vector<std::uint8_t>;

// Initial payload size of an unbounded topic; the writer's and reader's pools
// grow on demand (PREALLOCATED_WITH_REALLOC), so larger samples still fit.
constexpr std::uint32_t kUnboundedInitialPayloadBytes = 64 * 1024;

// KEEP_ALL is bounded (max_samples) so that a stalled peer cannot exhaust memory.
constexpr std::int32_t kKeepAllMaxSamples = 5000;

// A sample as a reader takes it: its bytes copied out of the reader's history
// (view_only false), or only pointed at (view_only true: a loaned sample, valid
// until its loan is returned; a discarded one, not valid at all).
struct ReaderSample {
  bool view_only = true;
  Bytes bytes;
  const std::uint8_t* view = nullptr;
  std::uint32_t view_bytes = 0;
};

class RawBytesType : public dds::TopicDataType {
 public:
  explicit RawBytesType(const std::string& type_name) {
    setName(type_name.c_str());
    m_typeSize = kUnboundedInitialPayloadBytes;
    m_isGetKeyDefined = false;
  }
  // One type object serves every topic of its type name in a participant
  // (Fast DDS registers types by name), but the bound is per topic. Fast DDS
  // 2.9.1 reads m_typeSize and is_bounded() only while it creates an endpoint
  // (DataWriterImpl's constructor and enable(), DataReaderHistory's
  // constructor, DataReaderImpl::enable()), so the transport sets them here,
  // under its lock, just before each create_datawriter/create_datareader.
  void prepare_endpoint(std::uint32_t max_sample_bytes) {
    bounded_ = max_sample_bytes > 0;
    m_typeSize = bounded_ ? max_sample_bytes : kUnboundedInitialPayloadBytes;
  }
  bool is_bounded() const override { return bounded_; }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const Bytes& bytes = *static_cast<const Bytes*>(data);
    if (bytes.size() < 4) return false;
    // Only payloads of unbounded topics grow here: a bounded topic's writer
    // refused samples above its preallocated size before writing (check_bound).
    if (payload->max_size < bytes.size()) payload->reserve(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    payload->encapsulation = bytes[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  // Readers take into a ReaderSample (writers serialize from Bytes): copied,
  // or, for a loan or a discarded sample, only pointed at.
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    ReaderSample& sample = *static_cast<ReaderSample*>(data);
    if (sample.view_only) {
      sample.view = payload->data;
      sample.view_bytes = payload->length;
    } else {
      sample.bytes.assign(payload->data, payload->data + payload->length);
    }
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data]() { return static_cast<std::uint32_t>(static_cast<const Bytes*>(data)->size()); };
  }
  // Only Fast DDS's loans create data (SampleLoanManager): views.
  void* createData() override { return new ReaderSample(); }
  void deleteData(void* data) override { delete static_cast<ReaderSample*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }

 private:
  bool bounded_ = false;
};

// The policies writers and readers share, from the graph's QoS.
template <class EndpointQos>
void apply_qos(EndpointQos& qos, const QosSpec& q) {
  qos.reliability().kind = q.reliable ? dds::RELIABLE_RELIABILITY_QOS : dds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind = q.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = q.keep_all ? dds::KEEP_ALL_HISTORY_QOS : dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = q.depth;
  if (q.max_sample_bytes > 0) {
    // Bounded: every payload is max_sample_bytes, preallocated (data sharing's
    // condition); the writer's ones live in a shared-memory segment in /dev/shm.
    qos.endpoint().history_memory_policy = rtps::PREALLOCATED_MEMORY_MODE;
    qos.data_sharing().on("");
  } else {
    // Samples grow beyond the initial payload size (clouds): reallocate on demand.
    qos.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
    qos.data_sharing().off();
  }
  // Unkeyed topics: one instance. KEEP_ALL is bounded so a stalled peer cannot exhaust memory.
  qos.resource_limits().max_samples = q.keep_all ? kKeepAllMaxSamples : std::max(q.depth, 1) + 1;
  qos.resource_limits().max_instances = 1;
  qos.resource_limits().max_samples_per_instance = qos.resource_limits().max_samples;
  qos.resource_limits().allocated_samples = std::min(qos.resource_limits().max_samples, 4);
}

dds::DataWriterQos writer_qos(dds::Publisher* publisher, const QosSpec& q) {
  dds::DataWriterQos qos = publisher->get_default_datawriter_qos();
  apply_qos(qos, q);
  // Synchronous publishing measured better than asynchronous for 5 MB clouds.
  qos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
  // A late-joining Cyclone DDS reader ignores the first heartbeat it gets and
  // waits for the next periodic one: 3 s with Fast DDS's default period (seen
  // in 4 of 8 runs, tests/runtime CrossVendor.TransientLocal*). 200 ms bounds
  // that wait at a negligible cost in control traffic.
  qos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 200'000'000u);
  if (q.max_sample_bytes > 0) {
    // A data-sharing reader reads the sample in the writer's pool; once the
    // writer reuses that payload, a reader that has not taken it yet loses it.
    // The pool is depth + extra_samples payloads (Fast DDS 2.9 PoolConfig): an
    // extra depth + 1 lets a reader lag 2 x depth + 1 samples, not depth + 1
    // (measured: 7 of 300 1280x720 clouds lost at depth 4 under a CPU hog).
    qos.resource_limits().extra_samples = q.depth + 1;
  }
  return qos;
}

dds::DataReaderQos reader_qos(dds::Subscriber* subscriber, const QosSpec& q) {
  dds::DataReaderQos qos = subscriber->get_default_datareader_qos();
  apply_qos(qos, q);
  return qos;
}

// A pull reader's history (KEEP_LAST, whatever the topic's history: the
// consumer's queue decides what is kept, and counts what it drops) holds the
// samples that wait for the consumer, counted ones: its queue plus the one
// being taken; and beside them, as a create_reader() reader's history does,
// up to the topic's depth of samples not counted yet (received after a lost
// one and waiting for its repair, or made available but not yet counted by
// the listener). Fast DDS's KEEP_LAST replaces the oldest sample when full,
// silently: were the history only queue + 1 long, a burst (a repair, a late
// joiner's history) would replace waiting samples that the queue has counted
// as kept. Room for the two loans of a take and a discard beside it.
dds::DataReaderQos pull_reader_qos(dds::Subscriber* subscriber, const QosSpec& q, std::size_t queue_capacity) {
  dds::DataReaderQos qos = reader_qos(subscriber, q);
  const std::int32_t not_yet_counted = q.keep_all ? kKeepAllMaxSamples : std::max(q.depth, 1);
  const auto kept = static_cast<std::int32_t>(std::min(queue_capacity, kMaxPullQueueCapacity) + 1) + not_yet_counted;
  qos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = kept;
  qos.resource_limits().max_samples = kept + 2;
  qos.resource_limits().max_samples_per_instance = kept + 2;
  qos.resource_limits().allocated_samples = std::min(kept + 2, 4);
  return qos;
}

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

class FastDdsTransport;

class FastDdsWriter : public TransportWriter, public dds::DataWriterListener {
 public:
  FastDdsWriter(std::string topic, std::string type_name, std::uint32_t max_sample_bytes)
      : topic_(std::move(topic)), type_name_(std::move(type_name)), max_sample_bytes_(max_sample_bytes) {}
  void write(const std::vector<std::uint8_t>& cdr) override {
    check_bound(cdr);
    // DataWriter::write takes a non-const pointer but only reads through it.
    if (!writer_->write(const_cast<std::vector<std::uint8_t>*>(&cdr))) {
      throw std::runtime_error("DDS write failed on topic '" + topic_ + "' (" + std::to_string(cdr.size()) +
                               " bytes)");
    }
  }
  void write_at(const std::vector<std::uint8_t>& cdr, std::int64_t source_time_ns) override {
    check_bound(cdr);
    eprosima::fastrtps::Time_t stamp(static_cast<std::int32_t>(source_time_ns / 1000000000),
                                     static_cast<std::uint32_t>(source_time_ns % 1000000000));
    if (writer_->write_w_timestamp(const_cast<std::vector<std::uint8_t>*>(&cdr), dds::HANDLE_NIL, stamp) !=
        ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("DDS write failed on topic '" + topic_ + "' (" + std::to_string(cdr.size()) +
                               " bytes, source timestamp " + std::to_string(source_time_ns) + " ns)");
    }
  }
  const std::string& topic() const override { return topic_; }
  const std::string& type_name() const override { return type_name_; }
  int matched_readers() const override { return matched_.load(); }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus& status) override {
    matched_.store(status.current_count);
  }

  // The payloads of a bounded topic are preallocated at max_sample_bytes: a
  // larger sample cannot be sent. Say so (Fast DDS would only return an error).
  void check_bound(const std::vector<std::uint8_t>& cdr) const {
    if (max_sample_bytes_ > 0 && cdr.size() > max_sample_bytes_) {
      throw std::runtime_error("topic '" + topic_ + "': a sample of " + std::to_string(cdr.size()) +
                               " bytes exceeds the topic's qos.max_sample_bytes " + std::to_string(max_sample_bytes_) +
                               " (the data-sharing bound): raise max_sample_bytes in the graph's topics entry");
    }
  }

  std::string topic_;
  std::string type_name_;
  std::uint32_t max_sample_bytes_;
  dds::DataWriter* writer_ = nullptr;
  std::function<void()> release;  // deletes the DDS entities
  std::atomic<int> matched_{0};
  ~FastDdsWriter() override {
    if (release) release();
  }
};

// What every reader shares: the matched count, the warnings, and turning the
// bytes of a taken sample into a RawSample.
class FastDdsReaderBase : public TransportReader, public dds::DataReaderListener {
 public:
  FastDdsReaderBase(std::string topic, std::string type_name)
      : topic_(std::move(topic)), type_name_(std::move(type_name)) {}
  int matched_writers() const override { return matched_.load(); }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus& status) override {
    matched_.store(status.current_count);
  }
  // Listened to on bounded topics only: a sample larger than the reader's
  // preallocated payloads (from a writer without the bound) or overwritten in
  // the writer's shared memory before this reader took it never arrives.
  void on_sample_lost(dds::DataReader*, const dds::SampleLostStatus& status) override {
    if (!warned_lost_.exchange(true)) {
      std::fprintf(stderr,
                   "WARN  [fastdds] topic '%s': %d sample(s) lost (larger than qos.max_sample_bytes, or overwritten "
                   "in the writer's shared memory before this reader took them); further losses are not reported\n",
                   topic_.c_str(), status.total_count);
    }
  }
  std::string topic_;
  std::string type_name_;
  std::function<void()> release;  // deletes the DDS entities

 protected:
  // Each derived destructor calls this first: no callback may run into its dying members.
  void detach() {
    if (release) release();
    release = nullptr;
  }

  // The sample of `bytes`, or nullopt for one that is not a sample of the topic.
  std::optional<RawSample> make_sample(Bytes&& bytes, const dds::SampleInfo& info) {
    const std::size_t size = bytes.size();
    // Every CDR sample starts with its 4-byte encapsulation header. Under
    // loss with large samples from a Cyclone DDS writer, Fast DDS 2.9 was
    // seen to hand over an empty sample after a GAP (1-2 per 200-frame
    // run): not a sample of this topic, so it is dropped here rather than
    // reaching recorders and printers, with one warning per reader.
    if (size < 4) {
      if (!warned_short_.exchange(true)) {
        std::fprintf(stderr,
                     "WARN  [fastdds] topic '%s': dropped a %zu-byte sample (shorter than a CDR header); "
                     "further ones on this reader are dropped without a message\n",
                     topic_.c_str(), size);
      }
      return std::nullopt;
    }
    RawSample sample;
    sample.topic = topic_;
    sample.type_name = type_name_;
    sample.cdr = std::move(bytes);
    sample.source_time_ns = info.source_timestamp.to_ns();
    sample.receive_time_ns = now_ns();
    return sample;
  }

 private:
  std::atomic<int> matched_{0};
  std::atomic<bool> warned_short_{false};  // a sample shorter than a CDR header was dropped
  std::atomic<bool> warned_lost_{false};   // Fast DDS reported a lost sample
};

// create_reader(): each sample is taken (copied) in the DDS callback and handed over.
class FastDdsReader : public FastDdsReaderBase {
 public:
  FastDdsReader(std::string topic, std::string type_name, SampleHandler handler)
      : FastDdsReaderBase(std::move(topic), std::move(type_name)), handler_(std::move(handler)) {}
  ~FastDdsReader() override { detach(); }
  void on_data_available(dds::DataReader* reader) override {
    dds::SampleInfo info;
    for (;;) {
      ReaderSample taken;
      taken.view_only = false;
      if (reader->take_next_sample(&taken, &info) != ReturnCode_t::RETCODE_OK) break;
      if (!info.valid_data) continue;
      if (auto sample = make_sample(std::move(taken.bytes), info)) handler_(std::move(*sample));
    }
  }

 private:
  SampleHandler handler_;
};

// create_pull_reader(): the DDS callback only gives notice; the consumer takes
// the sample on its own thread (take_next). Fast DDS delivers a sample of a
// writer of this process on the writer's thread, inside write(): copying the
// sample there (3.7 MB per camera frame and reader) put every reader's copy,
// the viewers' ones included, on the camera's thread at the camera's priority.
// The reader's history (KEEP_LAST, see pull_reader_qos) holds the samples that
// wait; a notice the consumer's queue drops discards the oldest waiting sample
// uncopied, so the consumer sees exactly what its queue kept.
//
// Notices and waiting samples stay one to one whatever Fast DDS's callback
// pattern: Fast DDS 2.9 calls on_data_available once per *range* of samples
// that became available together, not once per sample (StatefulReader::
// NotifyChanges: a lost sample repaired after later ones arrived, a late
// joiner's history); one notice per call left the rest of such a range in the
// history for good, in order and uncounted (RecordPlayCli.Records*: 13 of 20).
// So the listener counts the samples that are new since its last call and
// marks them read in one step under the reader's lock (get_unread_count(true)),
// gives one notice per sample counted, and the consumer and the discard take
// only samples so marked (READ_SAMPLE_STATE): never one that has no notice.
class FastDdsPullReader : public FastDdsReaderBase {
 public:
  FastDdsPullReader(std::string topic, std::string type_name, SampleNotice on_notice)
      : FastDdsReaderBase(std::move(topic), std::move(type_name)), on_notice_(std::move(on_notice)) {}
  ~FastDdsPullReader() override { detach(); }
  // One call for one or several new samples, possibly before
  // create_datareader has returned (transient-local history): it keeps the
  // entity it is given.
  void on_data_available(dds::DataReader* reader) override {
    reader_.store(reader);
    for (std::uint64_t arrived = reader->get_unread_count(true); arrived > 0; --arrived) {
      if (on_notice_(*this)) discard_oldest(reader);
    }
  }
  // The oldest counted sample, one per notice; nullopt for one that is no
  // sample of the topic (not valid data, shorter than a CDR header): its
  // notice is used up, the next notice takes the next sample.
  std::optional<RawSample> take_next() override {
    dds::DataReader* reader = reader_.load();
    if (reader == nullptr) return std::nullopt;
    // A loan: the reader's lock is held only to take a reference on the
    // payload (shared with the writer in this process), not for the copy,
    // so a consumer at idle priority never holds up the writer's delivery.
    dds::LoanableSequence<ReaderSample> data;
    dds::SampleInfoSeq infos;
    if (!take_oldest_counted(reader, data, infos)) return std::nullopt;
    std::optional<RawSample> sample;
    if (infos[0].valid_data) sample = make_sample(Bytes(data[0].view, data[0].view + data[0].view_bytes), infos[0]);
    reader->return_loan(data, infos);
    return sample;
  }

 private:
  // Loans the oldest sample the listener has counted (marked read).
  static bool take_oldest_counted(dds::DataReader* reader, dds::LoanableSequence<ReaderSample>& data,
                                  dds::SampleInfoSeq& infos) {
    return reader->take(data, infos, 1, dds::READ_SAMPLE_STATE, dds::ANY_VIEW_STATE, dds::ANY_INSTANCE_STATE) ==
           ReturnCode_t::RETCODE_OK;
  }
  static void discard_oldest(dds::DataReader* reader) {
    dds::LoanableSequence<ReaderSample> data;  // a loan of views: nothing is copied
    dds::SampleInfoSeq infos;
    if (take_oldest_counted(reader, data, infos)) reader->return_loan(data, infos);
  }

  SampleNotice on_notice_;
  std::atomic<dds::DataReader*> reader_{nullptr};
};

class DiscoveryListener : public dds::DomainParticipantListener {
 public:
  void on_publisher_discovery(dds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    update(info.info.topicName().to_string(), info.info.typeName().to_string(), info.info.guid(),
           info.status == rtps::WriterDiscoveryInfo::DISCOVERED_WRITER, true,
           info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER);
  }
  void on_subscriber_discovery(dds::DomainParticipant*, rtps::ReaderDiscoveryInfo&& info) override {
    update(info.info.topicName().to_string(), info.info.typeName().to_string(), info.info.guid(),
           info.status == rtps::ReaderDiscoveryInfo::DISCOVERED_READER, false,
           info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER);
  }
  std::vector<DiscoveredTopic> topics() const {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<DiscoveredEndpoint> endpoints;
    for (const auto& [guid, e] : endpoints_) endpoints.push_back({e.topic, e.type_name, e.is_writer});
    return count_by_topic(endpoints);
  }
 private:
  struct Endpoint {
    std::string topic;
    std::string type_name;
    bool is_writer;
  };
  void update(const std::string& topic, const std::string& type_name, const rtps::GUID_t& guid, bool discovered,
              bool is_writer, bool removed) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::ostringstream key;
    key << guid;
    if (removed) {
      endpoints_.erase(key.str());
    } else if (discovered) {
      endpoints_[key.str()] = Endpoint{topic, type_name, is_writer};
    }
  }
  mutable std::mutex mutex_;
  std::map<std::string, Endpoint> endpoints_;
};

// The DDS-Security builtin plugins, configured through participant properties
// (the names are fixed by the DDS-Security 1.1 spec and Fast DDS). All six
// files are needed: with only the plugin names Fast DDS returns a null participant.
void add_security_properties(const SecurityConfig& security, dds::DomainParticipantQos& qos) {
  auto& props = qos.properties().properties();
  const auto add = [&props](const std::string& name, const std::string& value) { props.emplace_back(name, value); };
  const auto uri = [](const std::string& path) { return "file://" + path; };  // Fast DDS accepts only file:// (then the absolute path)
  add("dds.sec.auth.plugin", "builtin.PKI-DH");
  add("dds.sec.auth.builtin.PKI-DH.identity_ca", uri(security.identity_ca));
  add("dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(security.identity_certificate));
  add("dds.sec.auth.builtin.PKI-DH.private_key", uri(security.private_key));
  add("dds.sec.access.plugin", "builtin.Access-Permissions");
  add("dds.sec.access.builtin.Access-Permissions.permissions_ca", uri(security.permissions_ca));
  add("dds.sec.access.builtin.Access-Permissions.governance", uri(security.governance));
  add("dds.sec.access.builtin.Access-Permissions.permissions", uri(security.permissions));
  add("dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC");
}

class FastDdsTransport : public Transport {
 public:
  explicit FastDdsTransport(const TransportConfig& config) {
    auto* factory = dds::DomainParticipantFactory::get_instance();
    factory->load_profiles();
    dds::DomainParticipantQos qos = factory->get_default_participant_qos();
    qos.name(config.participant_name);
    qos.transport().use_builtin_transports = false;
    if (config.shared_memory) {
      auto shm = std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>();
      shm->segment_size(kShmSegmentBytes);
      qos.transport().user_transports.push_back(shm);
    }
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->sendBufferSize = kSocketBufferBytes;
    udp->receiveBufferSize = kSocketBufferBytes;
    for (const auto& address : config.interfaces) udp->interfaceWhiteList.push_back(address);
    // An initial peer given as an address alone is probed on the discovery
    // ports of participant ids 0..maxInitialPeersRange-1 (default 4). With
    // more vacgrasp processes on one host (--only splits, tools, tests) two
    // participants with ids >= 4 never found each other: measured with the
    // fifth participant of one test process. Probe 32 ids.
    udp->maxInitialPeersRange = kInitialPeersRange;
    qos.transport().user_transports.push_back(udp);
    qos.transport().send_socket_buffer_size = kSocketBufferBytes;
    qos.transport().listen_socket_buffer_size = kSocketBufferBytes;
    for (const auto& peer : config.initial_peers) {
      rtps::Locator_t locator;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(locator, peer);
      locator.kind = LOCATOR_KIND_UDPv4;
      qos.wire_protocol().builtin.initialPeersList.push_back(locator);
    }
    if (config.security) add_security_properties(*config.security, qos);
    secure_ = config.security.has_value();
    participant_ = factory->create_participant(config.domain_id, qos, &discovery_, dds::StatusMask::none());
    if (participant_ == nullptr && config.security) {
      // Fast DDS only logs why (bad certificate, signature, subject not in
      // the permissions...) and returns null: name the files to look at.
      const SecurityConfig& s = *config.security;
      throw std::runtime_error(
          "Fast DDS: cannot create a participant on domain " + std::to_string(config.domain_id) +
          ": Fast DDS refused the security configuration (check the certificates, governance and permissions files: "
          "identity_ca " + s.identity_ca + ", identity_certificate " + s.identity_certificate + ", private_key " +
          s.private_key + ", permissions_ca " + s.permissions_ca + ", governance " + s.governance + ", permissions " +
          s.permissions + ")");
    }
    if (participant_ == nullptr) {
      throw std::runtime_error("Fast DDS: cannot create a participant on domain " + std::to_string(config.domain_id));
    }
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(dds::SUBSCRIBER_QOS_DEFAULT);
    if (publisher_ == nullptr || subscriber_ == nullptr) {
      throw std::runtime_error("Fast DDS: cannot create publisher/subscriber");
    }
  }

  ~FastDdsTransport() override {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }

  std::unique_ptr<TransportWriter> create_writer(const std::string& topic_name, const std::string& type_name,
                                                 const QosSpec& q) override {
    std::lock_guard<std::mutex> lock(mutex_);
    check_bounded_allowed(topic_name, q);
    dds::Topic* topic = acquire_topic(topic_name, type_name);
    auto writer = std::make_unique<FastDdsWriter>(topic_name, type_name, q.max_sample_bytes);
    types_.at(type_name)->prepare_endpoint(q.max_sample_bytes);
    writer->writer_ = publisher_->create_datawriter(topic, writer_qos(publisher_, q), writer.get(),
                                                    dds::StatusMask::publication_matched());
    if (writer->writer_ == nullptr) {
      release_topic(topic_name);
      throw std::runtime_error("Fast DDS: cannot create a writer on topic '" + topic_name + "'" + bound_hint(q));
    }
    writer->release = [this, w = writer->writer_, topic_name]() {
      std::lock_guard<std::mutex> l(mutex_);
      publisher_->delete_datawriter(w);
      release_topic(topic_name);
    };
    return writer;
  }

  std::unique_ptr<TransportReader> create_reader(const std::string& topic_name, const std::string& type_name,
                                                 const QosSpec& q, SampleHandler on_sample) override {
    auto reader = std::make_unique<FastDdsReader>(topic_name, type_name, std::move(on_sample));
    attach_reader(*reader, q, [this, &q] { return reader_qos(subscriber_, q); });
    return reader;
  }

  std::unique_ptr<TransportReader> create_pull_reader(const std::string& topic_name, const std::string& type_name,
                                                      const QosSpec& q, std::size_t queue_capacity,
                                                      SampleNotice on_notice) override {
    // A data-sharing sample lives in the writer's shared pool: one that waited
    // for its consumer could be overwritten there (docs/graph.md "Large
    // samples"), so bounded topics keep the take in the callback.
    if (q.max_sample_bytes > 0) {
      return Transport::create_pull_reader(topic_name, type_name, q, queue_capacity, std::move(on_notice));
    }
    auto reader = std::make_unique<FastDdsPullReader>(topic_name, type_name, std::move(on_notice));
    attach_reader(*reader, q, [this, &q, queue_capacity] { return pull_reader_qos(subscriber_, q, queue_capacity); });
    return reader;
  }

  std::vector<DiscoveredTopic> discovered_topics() const override { return discovery_.topics(); }

 private:
  struct TopicEntry {
    dds::Topic* topic;
    int users;
  };

  // Creates the DDS reader of `reader` (its listener) with the QoS `make_qos` returns.
  void attach_reader(FastDdsReaderBase& reader, const QosSpec& q, const std::function<dds::DataReaderQos()>& make_qos) {
    std::lock_guard<std::mutex> lock(mutex_);
    check_bounded_allowed(reader.topic_, q);
    const std::string topic_name = reader.topic_;
    dds::Topic* topic = acquire_topic(topic_name, reader.type_name_);
    types_.at(reader.type_name_)->prepare_endpoint(q.max_sample_bytes);
    dds::StatusMask mask = dds::StatusMask::data_available() << dds::StatusMask::subscription_matched();
    if (q.max_sample_bytes > 0) mask << dds::StatusMask::sample_lost();
    dds::DataReader* r = subscriber_->create_datareader(topic, make_qos(), &reader, mask);
    if (r == nullptr) {
      release_topic(topic_name);
      throw std::runtime_error("Fast DDS: cannot create a reader on topic '" + topic_name + "'" + bound_hint(q));
    }
    reader.release = [this, r, topic_name]() {
      std::lock_guard<std::mutex> l(mutex_);
      // Detach the listener first: no callback may run into a dying reader.
      r->set_listener(nullptr);
      subscriber_->delete_datareader(r);
      release_topic(topic_name);
    };
  }

  dds::Topic* acquire_topic(const std::string& topic_name, const std::string& type_name) {
    auto it = topics_.find(topic_name);
    if (it != topics_.end()) {
      if (it->second.topic->get_type_name() != type_name) {
        throw std::runtime_error("topic '" + topic_name + "' is already used with type " +
                                 it->second.topic->get_type_name() + ", not " + type_name);
      }
      it->second.users++;
      return it->second.topic;
    }
    if (participant_->find_type(type_name).empty()) {
      auto* raw = new RawBytesType(type_name);  // owned by the TypeSupport, then by the participant
      dds::TypeSupport type(raw);
      type->auto_fill_type_information(false);
      type->auto_fill_type_object(false);
      if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
        throw std::runtime_error("Fast DDS: cannot register type " + type_name);
      }
      types_[type_name] = raw;
    }
    dds::Topic* topic = participant_->create_topic(topic_name, type_name, dds::TOPIC_QOS_DEFAULT);
    if (topic == nullptr) throw std::runtime_error("Fast DDS: cannot create topic '" + topic_name + "'");
    topics_[topic_name] = TopicEntry{topic, 1};
    return topic;
  }

  void release_topic(const std::string& topic_name) {
    auto it = topics_.find(topic_name);
    if (it == topics_.end()) return;
    if (--it->second.users == 0) {
      participant_->delete_topic(it->second.topic);
      topics_.erase(it);
    }
  }

  // Data sharing is unencrypted shared memory: Fast DDS refuses it on
  // protected endpoints, so a bound under security is refused here too (the
  // graph loader says so first, at the key).
  void check_bounded_allowed(const std::string& topic_name, const QosSpec& q) const {
    if (q.max_sample_bytes > 0 && secure_) {
      throw std::runtime_error("topic '" + topic_name + "': qos.max_sample_bytes (data sharing) cannot be combined "
                               "with dds.security (Fast DDS would move the samples through shared memory, unencrypted)");
    }
    if (q.max_sample_bytes > 0 && q.keep_all) {
      throw std::runtime_error("topic '" + topic_name + "': qos.max_sample_bytes needs history keep_last");
    }
  }
  static std::string bound_hint(const QosSpec& q) {
    if (q.max_sample_bytes == 0) return "";
    const std::uint64_t pool = data_sharing_pool_bytes(q);
    return " with data sharing (max_sample_bytes " + std::to_string(q.max_sample_bytes) + ", depth " +
           std::to_string(q.depth) + ": " + std::to_string(pool) +
           " bytes of shared memory in /dev/shm; check its free space)";
  }

  DiscoveryListener discovery_;
  bool secure_ = false;
  // The registered types, by name (the participant owns them).
  std::map<std::string, RawBytesType*> types_;
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::mutex mutex_;
  std::map<std::string, TopicEntry> topics_;
};

}  // namespace

std::unique_ptr<Transport> make_fastdds_transport(const TransportConfig& config) {
  return std::make_unique<FastDdsTransport>(config);
}

}  // namespace vacgrasp
