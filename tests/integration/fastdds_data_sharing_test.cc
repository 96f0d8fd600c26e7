// Fast DDS data sharing for bounded topics (qos.max_sample_bytes, docs/graph.md
// "Large samples") between two real processes on loopback: the writer is this
// program again (`--write ...`, exec'ed), the readers are real Fast DDS and
// Cyclone DDS participants of the test process. Private domains 159, 160, 227.
//
// Proof that data sharing carried the clouds: each test process runs in its own
// network namespace (when root; else the proof test is skipped), so the
// loopback byte counter of /proc/net/dev counts only this test's traffic:
// clouds through a transport put at least their size on it, clouds through
// data sharing only RTPS control messages.
#include <gtest/gtest.h>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "../runtime/inbox.hpp"

#include <net/if.h>
#include <sched.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>

using namespace vacgrasp;
using Clock = std::chrono::steady_clock;

namespace {

using vacgrasp::testing::Inbox;

bool g_private_network = false;  // set by main: this process has its own network namespace
std::string g_self;              // this program, for the writer process

constexpr const char* kTopic = "/ds/cloud";

// A 640x480 frame with colour (4.6 MB of CDR), different for every seq.
std::vector<std::uint8_t> frame_cdr(std::uint64_t seq) {
  vg::PointCloud m;
  m.header().seq(seq);
  m.header().frame_id("ccs");
  m.width(640);
  m.height(480);
  std::vector<float> xyz(3 * 640 * 480);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = static_cast<float>((i + seq) % 9973) * 1e-3f;
  std::vector<std::uint8_t> rgb(3 * 640 * 480);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 7 + seq);
  m.xyz(std::move(xyz));
  m.rgb(std::move(rgb));
  std::vector<std::uint8_t> cdr;
  serialize_message(m, cdr);
  return cdr;
}

const std::size_t kFrameBytes = frame_cdr(0).size();
// The bound of the test topic: the frame plus some room (a cell would round up too).
const std::uint32_t kBound = static_cast<std::uint32_t>(kFrameBytes + 4096);

TransportConfig loopback(const std::string& middleware, int domain_id, bool shared_memory = true) {
  TransportConfig c;
  c.middleware = middleware;
  c.domain_id = domain_id;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.shared_memory = shared_memory;
  c.participant_name = "ds-test-" + middleware;
  return c;
}

QosSpec cloud_qos(std::uint32_t max_sample_bytes) {
  QosSpec q;
  q.depth = 5;
  q.max_sample_bytes = max_sample_bytes;
  return q;
}

// The writer process: waits for `readers` matched readers, then writes
// `count` frames (seq first_seq...) at 10 Hz and stays a second for the last ones.
int write_frames(int domain, std::uint32_t bound, bool shared_memory, int readers, int count, int first_seq) {
  auto transport = make_transport(loopback("fastdds", domain, shared_memory));
  auto writer = transport->create_writer(kTopic, "vg::PointCloud", cloud_qos(bound));
  const auto give_up = Clock::now() + std::chrono::seconds(30);
  while (writer->matched_readers() < readers) {
    if (Clock::now() > give_up) {
      std::fprintf(stderr, "writer: %d of %d readers matched after 30 s\n", writer->matched_readers(), readers);
      return 3;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // first samples after a match (DDS-NOTES)
  for (int i = 0; i < count; ++i) {
    writer->write(frame_cdr(static_cast<std::uint64_t>(first_seq + i)));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  return 0;
}

// Runs the writer process to its end; its exit status.
int run_writer(int domain, std::uint32_t bound, bool shared_memory, int readers, int count, int first_seq) {
  const pid_t child = ::fork();
  if (child == 0) {
    const std::string args[] = {std::to_string(domain), std::to_string(bound), shared_memory ? "1" : "0",
                                std::to_string(readers), std::to_string(count), std::to_string(first_seq)};
    ::execl(g_self.c_str(), g_self.c_str(), "--write", args[0].c_str(), args[1].c_str(), args[2].c_str(),
            args[3].c_str(), args[4].c_str(), args[5].c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Bytes received on `lo` so far (the namespace's own counter).
std::uint64_t loopback_bytes() {
  std::ifstream in("/proc/net/dev");
  std::string line;
  while (std::getline(in, line)) {
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    name.erase(0, name.find_first_not_of(' '));
    if (name != "lo") continue;
    std::istringstream fields(line.substr(colon + 1));
    std::uint64_t bytes = 0;
    fields >> bytes;
    return bytes;
  }
  return 0;
}

// The seq of a received frame, after checking its bytes are the frame's: a
// Cyclone reader may get up to 3 zero bytes of RTPS padding appended
// (tests/runtime CrossVendor: Fast DDS 2.9 does not declare its padding).
std::uint64_t check_frame(const std::vector<std::uint8_t>& cdr) {
  vg::PointCloud m;
  deserialize_message(cdr, m);
  const std::vector<std::uint8_t> expected = frame_cdr(m.header().seq());
  EXPECT_GE(cdr.size(), expected.size());
  EXPECT_LE(cdr.size(), expected.size() + 3);
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), cdr.begin())) << "seq " << m.header().seq();
  return m.header().seq();
}

std::vector<std::uint64_t> seqs_of(const std::vector<vacgrasp::RawSample>& samples) {
  std::vector<std::uint64_t> out;
  for (const auto& s : samples) out.push_back(check_frame(s.cdr));
  return out;
}

std::vector<std::uint64_t> range(std::uint64_t first, int count) {
  std::vector<std::uint64_t> out;
  for (int i = 0; i < count; ++i) out.push_back(first + static_cast<std::uint64_t>(i));
  return out;
}

TEST(FastDdsDataSharing, CloudsCrossProcessesThroughSharedMemoryNotTheNetworkAndAcrossAWriterRestart) {
  if (!g_private_network) GTEST_SKIP() << "needs root for a private network namespace (loopback byte counter)";
  ASSERT_LT(kFrameBytes, kBound);
  constexpr int kCount = 10;
  // Control: unbounded, UDP only (no SHM transport): the clouds go over lo.
  {
    auto side = make_transport(loopback("fastdds", 159, false));
    Inbox inbox;
    auto reader = side->create_reader(kTopic, "vg::PointCloud", cloud_qos(0), inbox.handler());
    const std::uint64_t before = loopback_bytes();
    ASSERT_EQ(run_writer(159, 0, false, 1, kCount, 0), 0);
    const std::uint64_t moved = loopback_bytes() - before;
    EXPECT_TRUE(inbox.wait_for(1, 5.0));
    EXPECT_GE(moved, kFrameBytes) << "the counter does not see a cloud that crossed UDP loopback";
  }
  // Bounded, UDP only as the transport: data sharing carries the clouds.
  auto side = make_transport(loopback("fastdds", 159, false));
  Inbox inbox;
  auto reader = side->create_reader(kTopic, "vg::PointCloud", cloud_qos(kBound), inbox.handler());
  const std::uint64_t before = loopback_bytes();
  ASSERT_EQ(run_writer(159, kBound, false, 1, kCount, 0), 0);
  ASSERT_TRUE(inbox.wait_for(kCount, 10.0)) << inbox.samples().size() << " of " << kCount;
  const std::uint64_t moved = loopback_bytes() - before;
  EXPECT_LT(moved, kFrameBytes / 4) << kCount << " clouds of " << kFrameBytes << " bytes put " << moved
                                    << " bytes on lo: not data sharing";
  // A new writer process (new GUID, new segment) on the same topic: the reader gets it too.
  ASSERT_EQ(run_writer(159, kBound, false, 1, kCount, 100), 0);
  ASSERT_TRUE(inbox.wait_for(2 * kCount, 10.0)) << inbox.samples().size() << " of " << 2 * kCount;
  std::vector<std::uint64_t> expected = range(0, kCount);
  const auto second = range(100, kCount);
  expected.insert(expected.end(), second.begin(), second.end());
  EXPECT_EQ(seqs_of(inbox.samples()), expected);
  EXPECT_LT(loopback_bytes() - before, 2 * (kFrameBytes / 4));
}

TEST(FastDdsDataSharing, CycloneReaderOfTheBoundedTopicStillGetsTheClouds) {
  constexpr int kCount = 20;
  auto fast = make_transport(loopback("fastdds", 160));
  auto cyclone = make_transport(loopback("cyclonedds", 160));
  Inbox fast_inbox, cyclone_inbox;
  auto fast_reader = fast->create_reader(kTopic, "vg::PointCloud", cloud_qos(kBound), fast_inbox.handler());
  auto cyclone_reader = cyclone->create_reader(kTopic, "vg::PointCloud", cloud_qos(kBound), cyclone_inbox.handler());
  ASSERT_EQ(run_writer(160, kBound, true, 2, kCount, 0), 0);
  ASSERT_TRUE(fast_inbox.wait_for(kCount, 10.0)) << fast_inbox.samples().size() << " of " << kCount;
  EXPECT_EQ(seqs_of(fast_inbox.samples()), range(0, kCount));
  // Across vendors the first large samples after a match can be lost (DDS-NOTES): most, not all.
  ASSERT_TRUE(cyclone_inbox.wait_for(kCount / 2, 10.0)) << cyclone_inbox.samples().size() << " of " << kCount;
  const auto got = seqs_of(cyclone_inbox.samples());
  EXPECT_EQ(got.back(), static_cast<std::uint64_t>(kCount - 1));
}

TEST(FastDdsDataSharing, OversizedSampleIsRefusedNamingTheTopicAndBothSizes) {
  auto side = make_transport(loopback("fastdds", 227));
  auto writer = side->create_writer("/ds/small", "vg::PointCloud", cloud_qos(1000));
  writer->write(std::vector<std::uint8_t>(1000, 0));  // at the bound: fine
  try {
    writer->write(std::vector<std::uint8_t>(4000, 0));
    FAIL() << "a 4000-byte sample on a topic bounded at 1000 bytes was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("topic '/ds/small'"), std::string::npos) << what;
    EXPECT_NE(what.find("a sample of 4000 bytes exceeds"), std::string::npos) << what;
    EXPECT_NE(what.find("qos.max_sample_bytes 1000"), std::string::npos) << what;
  }
  writer->write(std::vector<std::uint8_t>(500, 0));  // the writer still works after the refusal
}

TEST(FastDdsDataSharing, BoundedAndUnboundedTopicsOfOneTypeShareAParticipant) {
  // Fast DDS registers a type once per participant: the bound must stay per topic.
  auto a = make_transport(loopback("fastdds", 227));
  auto b = make_transport(loopback("fastdds", 227));
  Inbox bounded_inbox, unbounded_inbox;
  auto bounded_reader = b->create_reader("/ds/bounded", "vg::PointCloud", cloud_qos(kBound), bounded_inbox.handler());
  auto unbounded_reader = b->create_reader("/ds/unbounded", "vg::PointCloud", cloud_qos(0), unbounded_inbox.handler());
  auto bounded = a->create_writer("/ds/bounded", "vg::PointCloud", cloud_qos(kBound));
  auto unbounded = a->create_writer("/ds/unbounded", "vg::PointCloud", cloud_qos(0));
  // Larger than the bounded topic's bound: the unbounded topic still takes it.
  std::vector<std::uint8_t> big = frame_cdr(7);
  big.resize(kBound + 100000, 0);
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while ((bounded->matched_readers() == 0 || unbounded->matched_readers() == 0) && Clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int i = 0; i < 50 && !(bounded_inbox.wait_for(1, 0.0) && unbounded_inbox.wait_for(1, 0.0)); ++i) {
    bounded->write(frame_cdr(3));
    unbounded->write(big);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  ASSERT_TRUE(bounded_inbox.wait_for(1, 1.0));
  ASSERT_TRUE(unbounded_inbox.wait_for(1, 1.0));
  EXPECT_EQ(check_frame(bounded_inbox.samples().front().cdr), 3u);
  EXPECT_TRUE(unbounded_inbox.samples().front().cdr == big);
  EXPECT_THROW(bounded->write(big), std::runtime_error);
}

// Root: a network namespace of this process alone, loopback up (ioctl: no `ip` needed).
bool enter_private_network() {
  if (::geteuid() != 0 || ::unshare(CLONE_NEWNET) != 0) return false;
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  ifreq ifr{};
  std::strncpy(ifr.ifr_name, "lo", IFNAMSIZ - 1);
  bool up = ::ioctl(fd, SIOCGIFFLAGS, &ifr) == 0;
  ifr.ifr_flags |= IFF_UP;
  up = up && ::ioctl(fd, SIOCSIFFLAGS, &ifr) == 0;
  ::close(fd);
  return up;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 8 && std::string(argv[1]) == "--write") {
    return write_frames(std::atoi(argv[2]), static_cast<std::uint32_t>(std::atoll(argv[3])), std::atoi(argv[4]) != 0,
                        std::atoi(argv[5]), std::atoi(argv[6]), std::atoi(argv[7]));
  }
  g_self = "/proc/self/exe";
  // Test listing (gtest_discover_tests) needs no namespace.
  bool listing = false;
  for (int i = 1; i < argc; ++i) listing = listing || std::string(argv[i]) == "--gtest_list_tests";
  if (!listing) g_private_network = enter_private_network();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
