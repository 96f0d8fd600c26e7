// A Fast DDS pull reader (Transport::create_pull_reader) gives one notice per
// sample even when Fast DDS makes several samples available in one
// on_data_available call. Fast DDS 2.9 does that for a range of samples that
// becomes available at once (StatefulReader::NotifyChanges): here a lost DATA
// whose later samples arrived before its repair. The writer is a plain Fast
// DDS participant on Fast DDS's test UDP transport, which drops the first send
// of one sample (the repair goes through), so the range is there on every run,
// not only when loopback happens to lose a packet (RecordPlayCli.Records*
// lost 6-8 of 20 samples in 1 run of 2 that way). Intra-process delivery is
// off for the test: it would bypass the transport. Loopback, DDS domain 230.
#include <gtest/gtest.h>

#include "test_support.hpp"

#include <vacgrasp/runtime/transport.hpp>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/test_UDPv4TransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace {

using vacgrasp::testing::tagged_cdr_sample;
using vacgrasp::testing::wait_until;

using namespace vacgrasp;
namespace dds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

constexpr int kDomain = 230;
const char* const kType = "vg::PointCloud";

// Raw CDR bytes as the vacgrasp transport puts them on the wire (the
// encapsulation header is the sample's first 4 bytes).
class BytesType : public dds::TopicDataType {
 public:
  BytesType() {
    setName(kType);
    m_typeSize = 64 * 1024;
    m_isGetKeyDefined = false;
  }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<std::vector<std::uint8_t>*>(data);
    if (payload->max_size < bytes.size()) payload->reserve(static_cast<std::uint32_t>(bytes.size()));
    std::memcpy(payload->data, bytes.data(), bytes.size());
    payload->length = static_cast<std::uint32_t>(bytes.size());
    payload->encapsulation = bytes[1] == 0 ? CDR_BE : CDR_LE;
    return true;
  }
  bool deserialize(rtps::SerializedPayload_t*, void*) override { return false; }
  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    return [data] { return static_cast<std::uint32_t>(static_cast<std::vector<std::uint8_t>*>(data)->size()); };
  }
  void* createData() override { return new std::vector<std::uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<std::uint8_t>*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }
};

// Intra-process delivery off while it lives (it is process-wide).
class NoIntraProcess {
 public:
  NoIntraProcess() {
    dds::DomainParticipantFactory::get_instance()->load_profiles();
    saved_ = eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings();
    auto off = saved_;
    off.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_OFF;
    eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(off);
  }
  ~NoIntraProcess() { eprosima::fastrtps::xmlparser::XMLProfileManager::library_settings(saved_); }

 private:
  eprosima::fastrtps::LibrarySettingsAttributes saved_;
};

// A reliable writer whose transport drops the first send of the DATA of
// sequence number `lost_seq` (a repair of it goes through).
class LossyWriter {
 public:
  LossyWriter(const std::string& topic, const QosSpec& q, std::int32_t lost_seq) {
    auto transport = std::make_shared<eprosima::fastdds::rtps::test_UDPv4TransportDescriptor>();
    transport->interfaceWhiteList.push_back("127.0.0.1");
    // The filter sees a DATA submessage's body: extra flags and inline QoS
    // offset (4), reader id (4), writer id (4), then the sequence number
    // (high int32, low uint32), little endian on this host.
    transport->drop_data_messages_filter_ = [this, lost_seq](rtps::CDRMessage_t& msg) {
      if (msg.pos + 20 > msg.length) return false;
      std::int32_t high = 0;
      std::uint32_t low = 0;
      std::memcpy(&high, msg.buffer + msg.pos + 12, 4);
      std::memcpy(&low, msg.buffer + msg.pos + 16, 4);
      if (high != 0 || low != static_cast<std::uint32_t>(lost_seq)) return false;
      return !dropped_.exchange(true);
    };
    dds::DomainParticipantQos pqos;
    pqos.name("pull_reader_fastdds_test lossy writer");
    pqos.transport().use_builtin_transports = false;
    pqos.transport().user_transports.push_back(transport);
    rtps::Locator_t peer;
    rtps::IPLocator::setIPv4(peer, "127.0.0.1");
    pqos.wire_protocol().builtin.initialPeersList.push_back(peer);
    participant_ = dds::DomainParticipantFactory::get_instance()->create_participant(kDomain, pqos);
    if (participant_ == nullptr) throw std::runtime_error("cannot create the lossy writer's participant");
    dds::TypeSupport type(new BytesType());
    type.register_type(participant_);
    topic_ = participant_->create_topic(topic, kType, dds::TOPIC_QOS_DEFAULT);
    publisher_ = participant_->create_publisher(dds::PUBLISHER_QOS_DEFAULT);
    dds::DataWriterQos wqos = publisher_->get_default_datawriter_qos();
    wqos.reliability().kind = dds::RELIABLE_RELIABILITY_QOS;
    wqos.durability().kind = q.transient_local ? dds::TRANSIENT_LOCAL_DURABILITY_QOS : dds::VOLATILE_DURABILITY_QOS;
    wqos.history().kind = dds::KEEP_LAST_HISTORY_QOS;
    wqos.history().depth = q.depth;
    wqos.publish_mode().kind = dds::SYNCHRONOUS_PUBLISH_MODE;
    wqos.data_sharing().off();
    wqos.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000u);
    writer_ = publisher_->create_datawriter(topic_, wqos);
    if (writer_ == nullptr) throw std::runtime_error("cannot create the lossy writer");
  }
  ~LossyWriter() {
    participant_->delete_contained_entities();
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  int matched_readers() const {
    dds::PublicationMatchedStatus status;
    writer_->get_publication_matched_status(status);
    return status.current_count;
  }
  void write(std::vector<std::uint8_t> cdr) { ASSERT_TRUE(writer_->write(&cdr)); }
  bool dropped() const { return dropped_.load(); }

 private:
  std::atomic<bool> dropped_{false};
  dds::DomainParticipant* participant_ = nullptr;
  dds::Topic* topic_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::DataWriter* writer_ = nullptr;
};

TransportConfig loopback() {
  TransportConfig config;
  config.middleware = "fastdds";
  config.domain_id = kDomain;
  config.interfaces = {"127.0.0.1"};
  config.initial_peers = {"127.0.0.1"};
  config.participant_name = "pull_reader_fastdds_test";
  return config;
}

constexpr int kSamples = 10;

TEST(FastDdsPullReader, EverySampleOfARangeMadeAvailableAtOnceGetsItsNoticeAndIsTaken) {
  const NoIntraProcess no_intra_process;
  auto transport = make_transport(loopback());
  const std::string topic = "/pull/range";
  QosSpec q;  // reliable, volatile
  q.depth = 50;
  constexpr std::size_t kQueue = 50;  // the runtime's lane for this topic without a `queue:`

  // The consumer as the runtime's: one take_next() per notice, its queue
  // never full here (no notice dropped).
  std::atomic<int> notices{0};
  auto pull = transport->create_pull_reader(topic, kType, q, kQueue, [&](TransportReader&) {
    notices++;
    return false;
  });
  LossyWriter writer(topic, q, /*lost_seq=*/2);
  ASSERT_TRUE(wait_until([&] { return writer.matched_readers() == 1 && pull->matched_writers() == 1; }));
  for (int i = 0; i < kSamples; ++i) writer.write(tagged_cdr_sample(64, static_cast<std::uint8_t>(i)));

  std::vector<int> got;
  int taken = 0;
  const bool all = wait_until([&] {
    while (taken < notices.load()) {
      taken++;
      if (auto s = pull->take_next()) got.push_back(s->cdr[4]);
    }
    return got.size() >= static_cast<std::size_t>(kSamples);
  });
  EXPECT_TRUE(writer.dropped()) << "the transport dropped no DATA: the test did not make a range";
  ASSERT_TRUE(all) << "got " << got.size() << " of " << kSamples << " samples for " << notices.load()
                   << " notices: the rest wait in the reader's history without a notice";
  for (int i = 0; i < kSamples; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], i);
  EXPECT_EQ(notices.load(), kSamples) << "one notice per sample";
  EXPECT_FALSE(pull->take_next().has_value()) << "a sample beyond those noticed";
}

// The same range into a short queue that nobody empties meanwhile: the queue
// drops (and counts) all but its newest samples, and exactly those wait in
// the reader (none replaced by the range in a too short history, none left
// over without a notice).
TEST(FastDdsPullReader, ARangeIntoAFullQueueDropsAndCountsAllButTheNewestSamples) {
  const NoIntraProcess no_intra_process;
  auto transport = make_transport(loopback());
  const std::string topic = "/pull/range_queue";
  QosSpec q;
  q.depth = 50;
  constexpr std::size_t kQueue = 3;  // a `latest` queue of depth 3, as the runtime's lane
  std::mutex m;
  std::size_t pending = 0, dropped = 0;
  auto pull = transport->create_pull_reader(topic, kType, q, kQueue, [&](TransportReader&) {
    std::lock_guard<std::mutex> lock(m);
    if (pending == kQueue) {
      dropped++;
      return true;
    }
    pending++;
    return false;
  });
  LossyWriter writer(topic, q, /*lost_seq=*/2);
  ASSERT_TRUE(wait_until([&] { return writer.matched_readers() == 1 && pull->matched_writers() == 1; }));
  for (int i = 0; i < kSamples; ++i) writer.write(tagged_cdr_sample(64, static_cast<std::uint8_t>(i)));
  const bool all = wait_until([&] {
    std::lock_guard<std::mutex> lock(m);
    return pending + dropped == static_cast<std::size_t>(kSamples);
  });
  EXPECT_TRUE(writer.dropped()) << "the transport dropped no DATA: the test did not make a range";
  {
    std::lock_guard<std::mutex> lock(m);
    ASSERT_TRUE(all) << pending << " waiting + " << dropped << " dropped of " << kSamples << " samples";
    EXPECT_EQ(dropped, static_cast<std::size_t>(kSamples) - kQueue);
  }
  for (int expected = kSamples - static_cast<int>(kQueue); expected < kSamples; ++expected) {
    const auto s = pull->take_next();
    ASSERT_TRUE(s.has_value()) << "sample " << expected;
    EXPECT_EQ(s->cdr[4], expected);
  }
  EXPECT_FALSE(pull->take_next().has_value()) << "a sample beyond those the queue kept";
}

}  // namespace
