// Fast DDS discovery with many participants on one host: an initial peer given
// as an address alone is probed on the discovery ports of a range of
// participant ids. With Fast DDS's default range (4) the fifth and sixth
// participants of a host never discovered each other (seen first with the
// gripper simulator's in-process tests); the transport widens the range.
// Real participants, loopback only, private domain 186.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include <vacgrasp/runtime/transport.hpp>

using namespace vacgrasp;

namespace {

TEST(FastDdsDiscovery, SixthAndSeventhParticipantOnOneHostFindEachOverLoopback) {
  TransportConfig config;
  config.middleware = "fastdds";
  config.domain_id = 186;
  config.interfaces = {"127.0.0.1"};
  config.initial_peers = {"127.0.0.1"};
  config.shared_memory = false;  // discovery and data over UDP, as between hosts
  std::vector<std::unique_ptr<Transport>> others;
  for (int i = 0; i < 5; ++i) {
    config.participant_name = "bystander-" + std::to_string(i);
    others.push_back(make_transport(config));
  }
  config.participant_name = "writer-side";
  auto writer_side = make_transport(config);
  config.participant_name = "reader-side";
  auto reader_side = make_transport(config);
  QosSpec qos;
  std::atomic<int> received{0};
  auto reader = reader_side->create_reader("/discovery/probe", "vg::VacuumStatus", qos,
                                           [&](RawSample&&) { received.fetch_add(1); });
  auto writer = writer_side->create_writer("/discovery/probe", "vg::VacuumStatus", qos);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (writer->matched_readers() == 0 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_GT(writer->matched_readers(), 0) << "participants 6 and 7 of this host did not discover each other in 10 s";
  const std::vector<std::uint8_t> cdr = {0, 1, 0, 0, 1, 2, 3, 4};
  while (received.load() == 0 && std::chrono::steady_clock::now() < deadline) {
    writer->write(cdr);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_GT(received.load(), 0);
  EXPECT_GT(reader->matched_writers(), 0);
}

}  // namespace
