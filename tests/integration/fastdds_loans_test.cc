// Fast DDS 2.9 (Debian 12) loans, the facts that keep them out of the runtime's
// transport (deploy/large-samples.md "Zero-copy (loans) and why the runtime
// does not use it"). The only test that includes Fast DDS headers: it checks
// Fast DDS itself, so that a newer Fast DDS that changes either fact fails here
// and the decision gets revisited. Real participants on loopback, the writer in
// another process (this program again, `--write-loans`, exec'ed). Private domain 229.
//
// - loan_sample() is refused for a type that is bounded but not plain (the
//   runtime's CDR-bytes type with qos.max_sample_bytes);
// - a loaned sample of a plain type reaches a reader that cannot share (UDP
//   only, no data sharing: a reader on another host, Cyclone DDS) with the
//   type's whole fixed size, whatever the writer put in it: write() of a loan
//   never calls serialize(), so the topic's CDR cannot be sent at its length.
#include <gtest/gtest.h>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;

constexpr int kDomain = 229;
constexpr const char* kTopic = "/loans/frame";
constexpr const char* kTypeName = "vgtest::Frame";
constexpr std::uint32_t kFrameBytes = 64 * 1024;  // the type's fixed sample size
constexpr std::uint32_t kFilledBytes = 100;       // what the writer puts in each loan
constexpr int kFrames = 20;

// A fixed-size sample of bytes; `plain` decides whether Fast DDS may loan it.
class FrameType : public fdds::TopicDataType {
 public:
  explicit FrameType(bool plain) : plain_(plain) {
    setName(kTypeName);
    m_typeSize = 4 + kFrameBytes;  // the representation header, then the sample
    m_isGetKeyDefined = false;
  }
  bool is_bounded() const override { return true; }
  bool is_plain() const override { return plain_; }
  bool serialize(void* data, rtps::SerializedPayload_t* payload) override {
    const auto& bytes = *static_cast<std::vector<std::uint8_t>*>(data);
    payload->data[0] = 0;
    payload->data[1] = CDR_LE;
    payload->data[2] = payload->data[3] = 0;
    std::memcpy(payload->data + 4, bytes.data(), bytes.size());
    payload->length = 4 + static_cast<std::uint32_t>(bytes.size());
    return true;
  }
  // Readers of this test take without loans: the sample is what arrived, and its size.
  bool deserialize(rtps::SerializedPayload_t* payload, void* data) override {
    static_cast<std::vector<std::uint8_t>*>(data)->assign(payload->data, payload->data + payload->length);
    return true;
  }
  std::function<std::uint32_t()> getSerializedSizeProvider(void*) override {
    return []() { return 4 + kFrameBytes; };
  }
  void* createData() override { return new std::vector<std::uint8_t>(); }
  void deleteData(void* data) override { delete static_cast<std::vector<std::uint8_t>*>(data); }
  bool getKey(void*, rtps::InstanceHandle_t*, bool) override { return false; }

 private:
  bool plain_;
};

// A loopback participant; without shared memory it can only get samples over UDP.
class Participant {
 public:
  explicit Participant(bool shared_memory) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
    qos.transport().use_builtin_transports = false;
    if (shared_memory) qos.transport().user_transports.push_back(
        std::make_shared<eprosima::fastdds::rtps::SharedMemTransportDescriptor>());
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    qos.transport().user_transports.push_back(udp);
    rtps::Locator_t peer;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(peer, "127.0.0.1");
    qos.wire_protocol().builtin.initialPeersList.push_back(peer);
    participant_ = factory->create_participant(kDomain, qos);
  }
  ~Participant() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;
  fdds::Topic* topic(bool plain) {
    fdds::TypeSupport type(new FrameType(plain));
    type->auto_fill_type_information(false);
    type->auto_fill_type_object(false);
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) return nullptr;
    return participant_->create_topic(kTopic, kTypeName, fdds::TOPIC_QOS_DEFAULT);
  }
  fdds::DomainParticipant* get() const { return participant_; }

 private:
  fdds::DomainParticipant* participant_ = nullptr;
};

// The runtime's writer QoS of a topic with qos.max_sample_bytes: data sharing, preallocated.
fdds::DataWriter* make_writer(Participant& p, bool plain) {
  fdds::Topic* topic = p.topic(plain);
  if (topic == nullptr) return nullptr;
  fdds::Publisher* pub = p.get()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  fdds::DataWriterQos qos = pub->get_default_datawriter_qos();
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 4;
  qos.endpoint().history_memory_policy = rtps::PREALLOCATED_MEMORY_MODE;
  qos.data_sharing().on("");
  return pub->create_datawriter(topic, qos);
}

// The writer process: waits for a reader, then writes kFrames loans holding kFilledBytes each.
int write_loans() {
  Participant p(true);
  fdds::DataWriter* writer = p.get() ? make_writer(p, true) : nullptr;
  if (writer == nullptr) return 1;
  fdds::PublicationMatchedStatus matched;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  do {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    writer->get_publication_matched_status(matched);
  } while (matched.current_count == 0 && std::chrono::steady_clock::now() < deadline);
  if (matched.current_count == 0) return 2;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (int i = 0; i < kFrames; ++i) {
    void* sample = nullptr;
    if (writer->loan_sample(sample) != ReturnCode_t::RETCODE_OK) return 3;
    std::memset(sample, 0xAB, kFilledBytes);
    if (!writer->write(sample)) return 4;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));  // let the reader acknowledge the last ones
  return 0;
}

TEST(FastDdsLoans, LoanSampleIsRefusedForABoundedTypeThatIsNotPlain) {
  Participant p(true);
  ASSERT_NE(p.get(), nullptr);
  fdds::DataWriter* writer = make_writer(p, false);
  ASSERT_NE(writer, nullptr);
  void* sample = nullptr;
  EXPECT_EQ(writer->loan_sample(sample), ReturnCode_t::RETCODE_ILLEGAL_OPERATION);
  EXPECT_EQ(sample, nullptr);
}

TEST(FastDdsLoans, LoanedPlainSampleReachesAReaderThatCannotShareAtTheTypesFixedSize) {
  Participant p(false);  // UDP only: no shared memory, no data sharing
  ASSERT_NE(p.get(), nullptr);
  fdds::Topic* topic = p.topic(false);
  ASSERT_NE(topic, nullptr);
  fdds::Subscriber* sub = p.get()->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  fdds::DataReaderQos qos = sub->get_default_datareader_qos();
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;
  qos.endpoint().history_memory_policy = rtps::PREALLOCATED_WITH_REALLOC_MEMORY_MODE;
  qos.data_sharing().off();
  fdds::DataReader* reader = sub->create_datareader(topic, qos);
  ASSERT_NE(reader, nullptr);

  const pid_t child = ::fork();
  if (child == 0) {
    ::execl("/proc/self/exe", "fastdds_loans_test", "--write-loans", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  std::vector<std::size_t> sizes;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (static_cast<int>(sizes.size()) < kFrames && std::chrono::steady_clock::now() < deadline) {
    if (!reader->wait_for_unread_message(eprosima::fastrtps::Duration_t(0, 100'000'000u))) continue;
    std::vector<std::uint8_t> bytes;
    fdds::SampleInfo info;
    while (reader->take_next_sample(&bytes, &info) == ReturnCode_t::RETCODE_OK) {
      if (!info.valid_data) continue;
      ASSERT_GE(bytes.size(), 4 + kFilledBytes);
      EXPECT_EQ(bytes[4], 0xAB);
      sizes.push_back(bytes.size());
    }
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "the loaning writer failed (1 setup, 2 no reader, 3 loan, 4 write)";
  ASSERT_EQ(sizes.size(), static_cast<std::size_t>(kFrames));
  for (std::size_t size : sizes) {
    // The whole fixed sample, not the 4 + 100 bytes the writer filled in.
    EXPECT_EQ(size, 4u + kFrameBytes);
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--write-loans") return write_loans();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
