// Cyclone DDS implementation of the transport seam. The only file of the
// project that includes Cyclone DDS headers.
//
// Samples cross the seam as CDR bytes (encapsulation header included), so this
// file gives Cyclone one "raw" sertype/serdata pair that carries those bytes
// untouched, registered under the topic type's own name ("vg::PointCloud"):
// no generated code, one implementation for every topic type, and a recorder
// sees exactly the bytes that were on the wire. The sertype announces no type
// information and XCDR1 only, which is what Fast DDS 2.9 (Fast CDR 1.0) speaks,
// so these endpoints match Fast DDS endpoints and Cyclone's typed ones alike.
#include <vacgrasp/runtime/transport.hpp>

#include <dds/dds.h>
#include <dds/ddsi/ddsi_serdata.h>
#include <dds/ddsi/ddsi_sertype.h>
#include <dds/ddsi/q_radmin.h>

#include "transport_detail.hpp"  // runtime/src

#include <algorithm>
#include <atomic>
#include <chrono>
#include <functional>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <optional>
#include <map>
#include <mutex>
#include <sstream>
#include <stdexcept>

namespace vacgrasp {
namespace {

using Bytes = std::vector<std::uint8_t>;

// ---------------------------------------------------------------------------
// Raw serdata: a sample as its serialized bytes.

// Cyclone may read up to the next multiple of 4 past a sample's size (the
// padding of the DATA submessage): the buffer always holds those zero bytes.
std::size_t aligned4(std::size_t n) { return (n + 3) & ~std::size_t{3}; }

struct RawSerdata : ddsi_serdata {
  Bytes bytes;            // aligned4(size) bytes, the tail zero-filled
  std::size_t size = 0;   // the sample's serialized size, encapsulation header included
};

const ddsi_serdata_ops& raw_serdata_ops();

RawSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind, std::size_t size) {
  auto* d = new RawSerdata();
  ddsi_serdata_init(d, type, kind);
  // Keyless topics: one instance, so every sample hashes alike.
  d->hash = type != nullptr ? type->serdata_basehash : 0;
  if (kind == SDK_DATA) {
    d->bytes.resize(aligned4(size));  // value-initialized: the padding is zero
    d->size = size;
  } else {
    // The key of a keyless type (unregister/dispose messages of a deleted
    // writer): an encapsulation header and nothing else, as Cyclone's own
    // serdata has it.
    d->bytes = {0x00, 0x01, 0x00, 0x00};  // CDR little endian, no options
    d->size = 4;
  }
  return d;
}

// RTPS carries payloads in multiples of 4 bytes. A writer that follows XTypes
// 1.3 (7.6.3.1.2) says how many of the last bytes are padding in the two low
// bits of the encapsulation options (Cyclone's own serdata reads them); Fast DDS
// 2.9 does not set them, so its odd-sized samples arrive with up to 3 zero
// bytes appended.
void trim_declared_padding(RawSerdata& d) {
  const std::size_t padding = d.bytes[3] & 3u;
  if (d.size >= 4 + padding) d.size -= padding;
}

const RawSerdata& raw(const ddsi_serdata* d) { return *static_cast<const RawSerdata*>(d); }

extern "C" {

static bool raw_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }  // keyless: one instance

static std::uint32_t raw_get_size(const ddsi_serdata* d) { return static_cast<std::uint32_t>(raw(d).size); }

static ddsi_serdata* raw_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain,
                                  std::size_t size) {
  if (kind != SDK_DATA) return new_serdata(type, kind, 0);
  RawSerdata* d = new_serdata(type, kind, size);
  // Fragments arrive as a chain of byte ranges [min, maxp1) that may overlap:
  // copy only what each one adds.
  std::uint32_t off = 0;
  for (const nn_rdata* frag = fragchain; frag != nullptr; frag = frag->nextfrag) {
    if (frag->maxp1 > off && frag->min <= off) {
      const auto* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
      const std::uint32_t end = std::min<std::uint32_t>(frag->maxp1, static_cast<std::uint32_t>(size));
      if (end > off) std::memcpy(d->bytes.data() + off, payload + (off - frag->min), end - off);
      off = std::max(off, end);
    }
  }
  if (off < size || size < 4) {  // a hole or no encapsulation header: not a sample
    ddsi_serdata_unref(d);
    return nullptr;
  }
  trim_declared_padding(*d);
  return d;
}

static ddsi_serdata* raw_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                                      const ddsrt_iovec_t* iov, std::size_t size) {
  if (kind != SDK_DATA) return new_serdata(type, kind, 0);
  RawSerdata* d = new_serdata(type, kind, size);
  std::size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const std::size_t n = std::min<std::size_t>(iov[i].iov_len, size - off);
    std::memcpy(d->bytes.data() + off, iov[i].iov_base, n);
    off += n;
  }
  trim_declared_padding(*d);
  return d;
}

static ddsi_serdata* raw_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) {
  return new_serdata(type, SDK_KEY, 0);
}

// An "application sample" of this type is a ddsi_sertype_cdr_data_t {size, bytes}.
// The transport itself only uses dds_writecdr/dds_takecdr; these keep dds_write
// and dds_take well defined for anyone holding the entity.
static ddsi_serdata* raw_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  if (kind != SDK_DATA) return new_serdata(type, kind, 0);
  const auto* s = static_cast<const ddsi_sertype_cdr_data_t*>(sample);
  RawSerdata* d = new_serdata(type, kind, s->sz);
  if (s->sz > 0) std::memcpy(d->bytes.data(), s->data, s->sz);
  return d;
}

static void raw_to_ser(const ddsi_serdata* d, std::size_t off, std::size_t sz, void* buf) {
  std::memcpy(buf, raw(d).bytes.data() + off, sz);
}

static ddsi_serdata* raw_to_ser_ref(const ddsi_serdata* d, std::size_t off, std::size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<std::uint8_t*>(raw(d).bytes.data() + off);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

static void raw_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

static bool raw_to_sample(const ddsi_serdata* d, void* sample, void** bufptr, void*) {
  if (bufptr != nullptr) return false;  // caller-provided buffers are not supported
  auto* s = static_cast<ddsi_sertype_cdr_data_t*>(sample);
  const RawSerdata& r = raw(d);
  dds_free(s->data);
  s->data = static_cast<std::uint8_t*>(dds_alloc(std::max<std::size_t>(r.size, 1)));
  s->sz = static_cast<std::uint32_t>(r.size);
  if (r.size > 0) std::memcpy(s->data, r.bytes.data(), r.size);
  return true;
}

static ddsi_serdata* raw_to_untyped(const ddsi_serdata* d) {
  RawSerdata* u = new_serdata(d->type, SDK_KEY, 0);
  u->type = nullptr;  // untyped by definition; only eqkey/free/untyped_to_sample may touch it
  u->hash = d->hash;
  return u;
}

static bool raw_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) { return true; }

static void raw_free(ddsi_serdata* d) { delete static_cast<RawSerdata*>(d); }

static std::size_t raw_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, std::size_t size) {
  return static_cast<std::size_t>(std::snprintf(buf, size, "(%zu bytes of CDR)", raw(d).size));
}

static void raw_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) {
  std::memset(buf->value, 0, sizeof buf->value);  // keyless
}

// --- sertype ---------------------------------------------------------------

static void raw_sertype_free(ddsi_sertype* type) {
  ddsi_sertype_fini(type);
  delete type;
}

static void raw_zero_samples(const ddsi_sertype*, void* samples, std::size_t count) {
  std::memset(samples, 0, count * sizeof(ddsi_sertype_cdr_data_t));
}

static void raw_realloc_samples(void** ptrs, const ddsi_sertype*, void* old, std::size_t old_count,
                                std::size_t count) {
  constexpr std::size_t kSampleBytes = sizeof(ddsi_sertype_cdr_data_t);
  auto* array = static_cast<char*>(old_count == count ? old : dds_realloc(old, count * kSampleBytes));
  if (count > old_count) std::memset(array + old_count * kSampleBytes, 0, (count - old_count) * kSampleBytes);
  for (std::size_t i = 0; i < count; ++i) ptrs[i] = array + i * kSampleBytes;
}

static void raw_free_samples(const ddsi_sertype*, void** ptrs, std::size_t count, dds_free_op_t op) {
  if (count == 0) return;
  if (op & DDS_FREE_CONTENTS_BIT) {
    for (std::size_t i = 0; i < count; ++i) {
      auto* s = static_cast<ddsi_sertype_cdr_data_t*>(ptrs[i]);
      dds_free(s->data);
      s->data = nullptr;
      s->sz = 0;
    }
  }
  if (op & DDS_FREE_ALL_BIT) dds_free(ptrs[0]);
}

// Two raw sertypes with the same name are the same type.
static bool raw_sertype_equal(const ddsi_sertype*, const ddsi_sertype*) { return true; }
static std::uint32_t raw_sertype_hash(const ddsi_sertype*) { return 0; }

static std::size_t raw_serialized_size(const ddsi_sertype*, const void* sample) {
  return static_cast<const ddsi_sertype_cdr_data_t*>(sample)->sz;
}

static bool raw_serialize_into(const ddsi_sertype*, const void* sample, void* dst, std::size_t dst_size) {
  const auto* s = static_cast<const ddsi_sertype_cdr_data_t*>(sample);
  if (dst_size < s->sz) return false;
  std::memcpy(dst, s->data, s->sz);
  return true;
}

}  // extern "C"

const ddsi_serdata_ops& raw_serdata_ops() {
  static const ddsi_serdata_ops ops = [] {
    ddsi_serdata_ops o{};
    o.eqkey = raw_eqkey;
    o.get_size = raw_get_size;
    o.from_ser = raw_from_ser;
    o.from_ser_iov = raw_from_ser_iov;
    o.from_keyhash = raw_from_keyhash;
    o.from_sample = raw_from_sample;
    o.to_ser = raw_to_ser;
    o.to_ser_ref = raw_to_ser_ref;
    o.to_ser_unref = raw_to_ser_unref;
    o.to_sample = raw_to_sample;
    o.to_untyped = raw_to_untyped;
    o.untyped_to_sample = raw_untyped_to_sample;
    o.free = raw_free;
    o.print = raw_print;
    o.get_keyhash = raw_get_keyhash;
    return o;  // no iceoryx hooks: Cyclone's shared memory is not used
  }();
  return ops;
}

const ddsi_sertype_ops& raw_sertype_ops() {
  static const ddsi_sertype_ops ops = [] {
    ddsi_sertype_ops o{};
    o.version = ddsi_sertype_v0;
    o.free = raw_sertype_free;
    o.zero_samples = raw_zero_samples;
    o.realloc_samples = raw_realloc_samples;
    o.free_samples = raw_free_samples;
    o.equal = raw_sertype_equal;
    o.hash = raw_sertype_hash;
    o.get_serialized_size = raw_serialized_size;
    o.serialize_into = raw_serialize_into;
    return o;  // no type_id/type_map/type_info: endpoints announce no type information
  }();
  return ops;
}

ddsi_sertype* new_raw_sertype(const std::string& type_name) {
  auto* type = new ddsi_sertype();
  ddsi_sertype_init_flags(type, type_name.c_str(), &raw_sertype_ops(), &raw_serdata_ops(),
                          DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY);
  type->allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return type;
}

// ---------------------------------------------------------------------------
// Configuration

bool is_loopback(const std::string& address) { return address.rfind("127.", 0) == 0; }

// Settings measured for 640x480 clouds (../shared/DDS-NOTES.md, large data):
// 64 kB datagrams, 4 MiB socket buffers (accepting less if the kernel caps it),
// a 32 MiB writer history cache before a reliable writer blocks.
std::string cyclone_config_xml(const TransportConfig& config) {
  std::ostringstream x;
  x << "<CycloneDDS><Domain id=\"any\"><General>";
  if (!config.interfaces.empty()) {
    x << "<Interfaces>";
    for (const auto& address : config.interfaces) x << "<NetworkInterface address=\"" << address << "\"/>";
    x << "</Interfaces>";
  }
  // `lo` has no multicast: discovery goes to the unicast peers instead.
  const bool loopback_only = !config.interfaces.empty() &&
                             std::all_of(config.interfaces.begin(), config.interfaces.end(), is_loopback);
  if (loopback_only) x << "<AllowMulticast>false</AllowMulticast>";
  x << "<MaxMessageSize>65000B</MaxMessageSize><FragmentSize>62000B</FragmentSize></General>";
  // ParticipantIndex auto gives each participant a well-known unicast port that
  // peers (and Fast DDS's initial peers) probe.
  x << "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>";
  if (!config.initial_peers.empty()) {
    x << "<Peers>";
    for (const auto& peer : config.initial_peers) x << "<Peer address=\"" << peer << "\"/>";
    x << "</Peers>";
  }
  x << "</Discovery><Internal>"
       "<SocketReceiveBufferSize max=\"4MiB\"/><SocketSendBufferSize max=\"4MiB\"/>"
       "<Watermarks><WhcHigh>32MiB</WhcHigh></Watermarks>"
       "</Internal></Domain></CycloneDDS>";
  // An integrator's own settings (tracing, tuning) come last and win: Cyclone
  // reads a comma-separated list of files and XML fragments in order.
  if (const char* extra = std::getenv("VACGRASP_CYCLONEDDS_CONFIG")) {
    if (*extra != '\0') x << "," << extra;
  }
  return x.str();
}

// Cyclone has one domain object per domain id per process, created with its
// configuration; a second transport on the same id in the same process (tests,
// benchmarks) shares it. This registry is process-wide because Cyclone's
// domains are.
class DomainRegistry {
 public:
  static DomainRegistry& instance() {
    static DomainRegistry registry;
    return registry;
  }
  void acquire(int domain_id, const std::string& config_xml) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it != domains_.end()) {
      if (it->second.config_xml != config_xml) {
        throw std::runtime_error("Cyclone DDS: domain " + std::to_string(domain_id) +
                                 " is already in use in this process with other network settings");
      }
      it->second.users++;
      return;
    }
    const dds_entity_t domain = dds_create_domain(static_cast<dds_domainid_t>(domain_id), config_xml.c_str());
    if (domain < 0) {
      throw std::runtime_error("Cyclone DDS: cannot create domain " + std::to_string(domain_id) + ": " +
                               dds_strretcode(domain));
    }
    domains_[domain_id] = Entry{domain, 1, config_xml};
  }
  void release(int domain_id) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = domains_.find(domain_id);
    if (it == domains_.end() || --it->second.users > 0) return;
    dds_delete(it->second.handle);
    domains_.erase(it);
  }

 private:
  struct Entry {
    dds_entity_t handle;
    int users;
    std::string config_xml;
  };
  std::mutex mutex_;
  std::map<int, Entry> domains_;
};

// QoS from the graph. The representation is pinned to XCDR1: Fast CDR 1.0
// speaks nothing else, and endpoints of differing representations never match.
struct Qos {
  explicit Qos(const QosSpec& q) : qos(dds_create_qos()) {
    dds_qset_reliability(qos, q.reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT, DDS_MSECS(500));
    dds_qset_durability(qos, q.transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
    dds_qset_history(qos, q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, std::max(q.depth, 1));
    // KEEP_ALL is bounded, as in the Fast DDS transport, so a stalled peer cannot exhaust memory.
    if (q.keep_all) dds_qset_resource_limits(qos, 5000, DDS_LENGTH_UNLIMITED, 5000);
    // Cyclone keeps a transient-local writer's samples for late joiners by the durability
    // service's history, not the writer's (its default is keep_last 1): without this a late
    // reader of a depth-50 topic got 1 of 20 samples, where Fast DDS gives all 20.
    if (q.transient_local)
      dds_qset_durability_service(qos, 0, q.keep_all ? DDS_HISTORY_KEEP_ALL : DDS_HISTORY_KEEP_LAST, std::max(q.depth, 1),
                                  q.keep_all ? 5000 : DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED,
                                  q.keep_all ? 5000 : DDS_LENGTH_UNLIMITED);
    const dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
    dds_qset_data_representation(qos, 1, &xcdr1);
  }
  ~Qos() { dds_delete_qos(qos); }
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;
  dds_qos_t* qos;
};

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A topic entity with its sertype; one per endpoint (Cyclone shares the topic
// definition between entities of the same name).
struct TopicHandle {
  dds_entity_t topic = 0;
  const ddsi_sertype* sertype = nullptr;
};

TopicHandle create_topic(dds_entity_t participant, const std::string& name, const std::string& type_name) {
  ddsi_sertype* sertype = new_raw_sertype(type_name);
  const dds_entity_t topic = dds_create_topic_sertype(participant, name.c_str(), &sertype, nullptr, nullptr, nullptr);
  if (topic < 0) {
    ddsi_sertype_free(sertype);  // ownership passes to Cyclone only on success
    if (topic == DDS_RETCODE_PRECONDITION_NOT_MET) {
      throw std::runtime_error("Cyclone DDS: topic '" + name + "' is already used with another type than " +
                               type_name);
    }
    throw std::runtime_error("Cyclone DDS: cannot create topic '" + name + "' (" + type_name +
                             "): " + dds_strretcode(topic) +
                             " (topic names may use letters, digits, '_' and '/')");
  }
  return TopicHandle{topic, sertype};
}

class CycloneWriter : public TransportWriter {
 public:
  CycloneWriter(std::string topic, std::string type_name, TopicHandle t, dds_entity_t writer,
                std::function<void()> release)
      : topic_(std::move(topic)),
        type_name_(std::move(type_name)),
        topic_handle_(t),
        writer_(writer),
        release_(std::move(release)) {}
  ~CycloneWriter() override {
    dds_delete(writer_);
    dds_delete(topic_handle_.topic);
    release_();
  }
  void write(const std::vector<std::uint8_t>& cdr) override { write_serdata(cdr, std::nullopt); }
  void write_at(const std::vector<std::uint8_t>& cdr, std::int64_t source_time_ns) override {
    write_serdata(cdr, source_time_ns);
  }
  void write_serdata(const std::vector<std::uint8_t>& cdr, std::optional<std::int64_t> source_time_ns) {
    if (cdr.size() < 4) {
      throw std::runtime_error("DDS write on topic '" + topic_ + "': " + std::to_string(cdr.size()) +
                               " bytes is not a CDR sample (no encapsulation header)");
    }
    RawSerdata* d = new_serdata(topic_handle_.sertype, SDK_DATA, cdr.size());
    std::memcpy(d->bytes.data(), cdr.data(), cdr.size());
    dds_return_t rc;
    if (source_time_ns) {
      // dds_forwardcdr keeps the serdata's timestamp (dds_writecdr overwrites it with now).
      d->statusinfo = 0;
      d->timestamp.v = *source_time_ns;
      rc = dds_forwardcdr(writer_, d);  // takes the reference
    } else {
      rc = dds_writecdr(writer_, d);  // takes the reference
    }
    if (rc < 0) {
      throw std::runtime_error("DDS write failed on topic '" + topic_ + "' (" + std::to_string(cdr.size()) +
                               " bytes): " + dds_strretcode(rc));
    }
  }
  const std::string& topic() const override { return topic_; }
  const std::string& type_name() const override { return type_name_; }
  int matched_readers() const override {
    dds_publication_matched_status_t status{};
    if (dds_get_publication_matched_status(writer_, &status) < 0) return 0;
    return static_cast<int>(status.current_count);
  }

 private:
  std::string topic_;
  std::string type_name_;
  TopicHandle topic_handle_;
  dds_entity_t writer_;
  std::function<void()> release_;  // gives the topic name back to the transport
};

// create_reader(): each sample is handed over in the listener. create_pull_reader()
// (a SampleNotice instead of a handler): the listener only takes a reference on
// the sample (dds_takecdr copies nothing) and gives notice; take_next() copies it
// on the consumer's thread. Cyclone DDS runs the listener of a reader of this
// process on the writer's thread, inside dds_writecdr (local delivery), where
// the copy of every reader would otherwise land.
class CycloneReader : public TransportReader {
 public:
  CycloneReader(std::string topic, std::string type_name, SampleHandler handler, std::function<void()> release)
      : topic_(std::move(topic)),
        type_name_(std::move(type_name)),
        handler_(std::move(handler)),
        release_(std::move(release)) {}
  CycloneReader(std::string topic, std::string type_name, SampleNotice on_notice, std::function<void()> release)
      : topic_(std::move(topic)),
        type_name_(std::move(type_name)),
        on_notice_(std::move(on_notice)),
        release_(std::move(release)) {}
  ~CycloneReader() override {
    // dds_delete waits for a listener callback in progress: none runs afterwards.
    if (reader_ > 0) dds_delete(reader_);
    if (topic_handle_.topic > 0) dds_delete(topic_handle_.topic);
    for (auto& w : waiting_) ddsi_serdata_unref(w.data);
    release_();
  }
  void start(dds_entity_t participant, const QosSpec& q) {
    topic_handle_ = create_topic(participant, topic_, type_name_);
    Qos qos(q);
    dds_listener_t* listener = dds_create_listener(this);
    dds_lset_data_available(listener, &CycloneReader::on_data_available);
    reader_ = dds_create_reader(participant, topic_handle_.topic, qos.qos, listener);
    dds_delete_listener(listener);
    if (reader_ < 0) {
      const dds_return_t rc = reader_;
      reader_ = 0;
      throw std::runtime_error("Cyclone DDS: cannot create a reader on topic '" + topic_ + "': " +
                               dds_strretcode(rc));
    }
  }
  int matched_writers() const override {
    dds_subscription_matched_status_t status{};
    if (dds_get_subscription_matched_status(reader_, &status) < 0) return 0;
    return static_cast<int>(status.current_count);
  }
  std::optional<RawSample> take_next() override {
    Waiting w{};
    {
      std::lock_guard<std::mutex> lock(waiting_mutex_);
      if (waiting_.empty()) return std::nullopt;
      w = waiting_.front();
      waiting_.pop_front();
    }
    RawSample sample = to_sample(w.data, w.source_time_ns);
    ddsi_serdata_unref(w.data);
    return sample;
  }

 private:
  struct Waiting {
    ddsi_serdata* data;  // our reference
    std::int64_t source_time_ns;
  };

  // Runs on a Cyclone thread, possibly before dds_create_reader has returned
  // (transient-local history): it uses the entity it is given.
  static void on_data_available(dds_entity_t reader, void* arg) {
    auto* self = static_cast<CycloneReader*>(arg);
    for (;;) {
      ddsi_serdata* d = nullptr;
      dds_sample_info_t info;
      if (dds_takecdr(reader, &d, 1, &info, DDS_ANY_STATE) <= 0) break;
      if (!info.valid_data) {
        ddsi_serdata_unref(d);
      } else if (self->on_notice_) {
        self->give_notice(d, info.source_timestamp);  // keeps the reference
      } else {
        self->handler_(self->to_sample(d, info.source_timestamp));
        ddsi_serdata_unref(d);
      }
    }
  }

  void give_notice(ddsi_serdata* d, std::int64_t source_time_ns) {
    {
      std::lock_guard<std::mutex> lock(waiting_mutex_);
      waiting_.push_back(Waiting{d, source_time_ns});
    }
    if (on_notice_(*this)) {  // the consumer's queue dropped its oldest notice: drop the oldest sample
      ddsi_serdata* dropped = nullptr;
      {
        std::lock_guard<std::mutex> lock(waiting_mutex_);
        if (!waiting_.empty()) {
          dropped = waiting_.front().data;
          waiting_.pop_front();
        }
      }
      if (dropped != nullptr) ddsi_serdata_unref(dropped);
    }
  }

  RawSample to_sample(ddsi_serdata* d, std::int64_t source_time_ns) {
    RawSample sample;
    sample.topic = topic_;
    sample.type_name = type_name_;
    const std::uint32_t size = ddsi_serdata_size(d);
    if (d->ops == &raw_serdata_ops() && ddsrt_atomic_ld32(&d->refc) == 1) {
      // Ours and nobody else's (one reader, remote writer): take the buffer, no copy.
      auto* r = static_cast<RawSerdata*>(d);
      sample.cdr = std::move(r->bytes);
      sample.cdr.resize(size);
      r->size = 0;
    } else {
      sample.cdr.resize(size);
      ddsi_serdata_to_ser(d, 0, size, sample.cdr.data());
    }
    sample.source_time_ns = source_time_ns;
    sample.receive_time_ns = now_ns();
    return sample;
  }

  std::string topic_;
  std::string type_name_;
  SampleHandler handler_;   // create_reader()
  SampleNotice on_notice_;  // create_pull_reader()
  std::mutex waiting_mutex_;
  std::deque<Waiting> waiting_;  // pull: taken from Cyclone, not yet by the consumer
  TopicHandle topic_handle_;
  dds_entity_t reader_ = 0;
  std::function<void()> release_;
};

class CycloneTransport : public Transport {
 public:
  explicit CycloneTransport(const TransportConfig& config) : domain_id_(config.domain_id) {
    DomainRegistry::instance().acquire(domain_id_, cyclone_config_xml(config));
    dds_qos_t* qos = dds_create_qos();
    dds_qset_entity_name(qos, config.participant_name.c_str());
    participant_ = dds_create_participant(static_cast<dds_domainid_t>(domain_id_), qos, nullptr);
    dds_delete_qos(qos);
    if (participant_ < 0) {
      const dds_return_t rc = participant_;
      DomainRegistry::instance().release(domain_id_);
      throw std::runtime_error("Cyclone DDS: cannot create a participant on domain " + std::to_string(domain_id_) +
                               ": " + dds_strretcode(rc));
    }
    publications_ = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
    subscriptions_ = dds_create_reader(participant_, DDS_BUILTIN_TOPIC_DCPSSUBSCRIPTION, nullptr, nullptr);
    if (publications_ < 0 || subscriptions_ < 0) {
      dds_delete(participant_);
      DomainRegistry::instance().release(domain_id_);
      throw std::runtime_error("Cyclone DDS: cannot read the discovery (builtin) topics");
    }
  }

  ~CycloneTransport() override {
    dds_delete(participant_);  // and everything in it
    DomainRegistry::instance().release(domain_id_);
  }

  std::unique_ptr<TransportWriter> create_writer(const std::string& topic_name, const std::string& type_name,
                                                 const QosSpec& q) override {
    TopicUse use(*this, topic_name, type_name);
    const TopicHandle topic = create_topic(participant_, topic_name, type_name);
    Qos qos(q);
    const dds_entity_t writer = dds_create_writer(participant_, topic.topic, qos.qos, nullptr);
    if (writer < 0) {
      dds_delete(topic.topic);
      throw std::runtime_error("Cyclone DDS: cannot create a writer on topic '" + topic_name + "': " +
                               dds_strretcode(writer));
    }
    return std::make_unique<CycloneWriter>(topic_name, type_name, topic, writer, use.keep());
  }

  std::unique_ptr<TransportReader> create_reader(const std::string& topic_name, const std::string& type_name,
                                                 const QosSpec& q, SampleHandler on_sample) override {
    TopicUse use(*this, topic_name, type_name);
    auto reader = std::make_unique<CycloneReader>(topic_name, type_name, std::move(on_sample), use.keep());
    reader->start(participant_, q);  // on failure the reader's destructor gives the name back
    return reader;
  }

  // Cyclone's history is the topic's; the samples wait as references here
  // (as many as the consumer's queue keeps, it drops the rest through the notice).
  std::unique_ptr<TransportReader> create_pull_reader(const std::string& topic_name, const std::string& type_name,
                                                      const QosSpec& q, std::size_t queue_capacity,
                                                      SampleNotice on_notice) override {
    (void)queue_capacity;
    TopicUse use(*this, topic_name, type_name);
    auto reader = std::make_unique<CycloneReader>(topic_name, type_name, std::move(on_notice), use.keep());
    reader->start(participant_, q);
    return reader;
  }

  std::vector<DiscoveredTopic> discovered_topics() const override {
    std::lock_guard<std::mutex> lock(mutex_);
    update(publications_, true);
    update(subscriptions_, false);
    std::vector<DiscoveredEndpoint> endpoints;
    for (const auto& [handle, e] : endpoints_) endpoints.push_back(e);
    return count_by_topic(endpoints);
  }

 private:

  // Drains a builtin-topic reader into `endpoints_` (keyed by instance handle:
  // a disposed endpoint's sample carries no data, only its handle).
  void update(dds_entity_t builtin_reader, bool is_writer) const {
    constexpr std::size_t kBatch = 32;
    for (;;) {
      void* samples[kBatch] = {};
      dds_sample_info_t infos[kBatch];
      const dds_return_t n = dds_take(builtin_reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
        if (infos[i].instance_state != DDS_IST_ALIVE) {
          endpoints_.erase(infos[i].instance_handle);
        } else if (infos[i].valid_data) {
          endpoints_[infos[i].instance_handle] = DiscoveredEndpoint{e->topic_name, e->type_name, is_writer};
        }
      }
      dds_return_loan(builtin_reader, samples, n);
      if (static_cast<std::size_t>(n) < kBatch) break;
    }
  }

  // Cyclone 0.10 lets one topic name carry several types; the runtime wants one
  // type per topic, as Fast DDS enforces, so a wiring mistake is reported.
  class TopicUse {
   public:
    TopicUse(CycloneTransport& t, const std::string& topic, const std::string& type_name) : t_(t), topic_(topic) {
      std::lock_guard<std::mutex> lock(t_.mutex_);
      auto it = t_.topic_types_.find(topic);
      if (it != t_.topic_types_.end() && it->second.first != type_name) {
        throw std::runtime_error("topic '" + topic + "' is already used with type " + it->second.first + ", not " +
                                 type_name);
      }
      auto& entry = t_.topic_types_[topic];
      entry.first = type_name;
      entry.second++;
    }
    ~TopicUse() {
      if (!kept_) release(t_, topic_);
    }
    // The endpoint now owns the use: returns what gives it back.
    std::function<void()> keep() {
      kept_ = true;
      return [t = &t_, topic = topic_] { release(*t, topic); };
    }

   private:
    static void release(CycloneTransport& t, const std::string& topic) {
      std::lock_guard<std::mutex> lock(t.mutex_);
      auto it = t.topic_types_.find(topic);
      if (it != t.topic_types_.end() && --it->second.second == 0) t.topic_types_.erase(it);
    }
    CycloneTransport& t_;
    std::string topic_;
    bool kept_ = false;
  };

  int domain_id_;
  dds_entity_t participant_ = 0;
  dds_entity_t publications_ = 0;
  dds_entity_t subscriptions_ = 0;
  mutable std::mutex mutex_;
  mutable std::map<dds_instance_handle_t, DiscoveredEndpoint> endpoints_;
  std::map<std::string, std::pair<std::string, int>> topic_types_;  // topic -> type name, endpoints using it
};

}  // namespace

std::unique_ptr<Transport> make_cyclonedds_transport(const TransportConfig& config) {
  return std::make_unique<CycloneTransport>(config);
}

}  // namespace vacgrasp
