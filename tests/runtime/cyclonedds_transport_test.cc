// The Cyclone DDS transport through the middleware seam, alone and against the
// Fast DDS transport (both directions), in one process (the two-process tests
// are cyclonedds_multiprocess_test.cc). Real DDS participants, loopback only,
// private domains 161-175 (one per test).
#include <gtest/gtest.h>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/graph.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include <condition_variable>
#include <mutex>

#include "inbox.hpp"
#include "test_support.hpp"

using namespace vacgrasp;
using namespace vacgrasp::testing;
using Clock = std::chrono::steady_clock;

namespace {

using vacgrasp::testing::Inbox;

TransportConfig loopback(const std::string& middleware, int domain_id) {
  TransportConfig c;
  c.middleware = middleware;
  c.domain_id = domain_id;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.participant_name = "test-" + middleware;
  return c;
}

bool wait_until(double timeout_s, const std::function<bool()>& done) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (Clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

// Discovery is not instantaneous, and across vendors the first samples after a
// match can still be lost (DDS-NOTES): a volatile writer repeats the same bytes
// until the reader has one.
bool write_until_received(TransportWriter& writer, Inbox& inbox, const std::vector<std::uint8_t>& cdr,
                          double timeout_s, double period_s = 0.05) {
  if (!wait_until(timeout_s, [&] { return writer.matched_readers() > 0; })) return false;
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (Clock::now() < end) {
    writer.write(cdr);
    if (inbox.wait_for(1, period_s)) return true;
  }
  return false;
}

std::vector<std::uint8_t> small_cloud_cdr(std::uint64_t seq) {
  vg::PointCloud m;
  m.header().seq(seq);
  m.header().frame_id("ccs");
  m.width(2);
  m.height(1);
  m.xyz({0.1f, 0.2f, 0.5f, -1.0f, 2.5f, 3.25f});
  m.rgb({1, 2, 3, 4, 5, 6});
  std::vector<std::uint8_t> cdr;
  serialize_message(m, cdr);
  return cdr;
}

// A full 640x480 frame with colour: 3.7 MB of points + 0.9 MB of rgb.
std::vector<std::uint8_t> full_frame_cdr() {
  vg::PointCloud m;
  m.header().frame_id("ccs");
  m.width(640);
  m.height(480);
  std::vector<float> xyz(3 * 640 * 480);
  for (std::size_t i = 0; i < xyz.size(); ++i) xyz[i] = static_cast<float>(i % 9973) * 1e-3f;
  std::vector<std::uint8_t> rgb(3 * 640 * 480);
  for (std::size_t i = 0; i < rgb.size(); ++i) rgb[i] = static_cast<std::uint8_t>(i * 7);
  m.xyz(std::move(xyz));
  m.rgb(std::move(rgb));
  std::vector<std::uint8_t> cdr;
  serialize_message(m, cdr);
  return cdr;
}

// Little-endian CDR header and 7 bytes: a length that is not a multiple of 4.
const std::vector<std::uint8_t> kOddSizedSample = {0, 1, 0, 0, 'o', 'd', 'd', 1, 2, 3, 4};
// RTPS sends payloads in multiples of 4 bytes and Fast DDS 2.9 does not declare
// its padding (XTypes encapsulation options): across vendors the sample arrives
// with zero bytes appended, which CDR decoders ignore.
const std::vector<std::uint8_t> kOddSizedSampleOnTheWire = {0, 1, 0, 0, 'o', 'd', 'd', 1, 2, 3, 4, 0};

void expect_one_way(const std::string& from, const std::string& to, int domain_id, const std::string& topic,
                    const std::vector<std::uint8_t>& cdr, const QosSpec& qos = {},
                    std::vector<std::uint8_t> expected = {}) {
  if (expected.empty()) expected = cdr;
  auto writer_side = make_transport(loopback(from, domain_id));
  auto reader_side = make_transport(loopback(to, domain_id));
  Inbox inbox;
  auto reader = reader_side->create_reader(topic, "vg::PointCloud", qos, inbox.handler());
  auto writer = writer_side->create_writer(topic, "vg::PointCloud", qos);
  ASSERT_TRUE(write_until_received(*writer, inbox, cdr, 10.0, cdr.size() > 100000 ? 0.2 : 0.05))
      << from << " -> " << to << ": nothing arrived (matched readers " << writer->matched_readers() << ")";
  const RawSample got = inbox.samples().front();
  EXPECT_EQ(got.topic, topic);
  EXPECT_EQ(got.type_name, "vg::PointCloud");
  ASSERT_EQ(got.cdr.size(), expected.size()) << from << " -> " << to;
  EXPECT_TRUE(got.cdr == expected) << from << " -> " << to << ": the bytes differ";
  EXPECT_GT(got.source_time_ns, 0);
  EXPECT_GE(reader->matched_writers(), 1);
}

TEST(CycloneDdsTransport, SampleArrivesByteIdentical) {
  const auto cdr = small_cloud_cdr(7);
  expect_one_way("cyclonedds", "cyclonedds", 161, "/cy/small", cdr);
  // And it still decodes as the cloud that was sent.
  vg::PointCloud m;
  deserialize_message(cdr, m);
  EXPECT_EQ(m.header().seq(), 7u);
}

TEST(CycloneDdsTransport, OddSizedSampleKeepsItsExactLengthInOneProcess) {
  expect_one_way("cyclonedds", "cyclonedds", 162, "/cy/odd", kOddSizedSample);
}

TEST(CycloneDdsTransport, TransientLocalLateJoinerGetsTheLastSample) {
  auto a = make_transport(loopback("cyclonedds", 163));
  auto b = make_transport(loopback("cyclonedds", 163));
  QosSpec qos;
  qos.transient_local = true;
  qos.depth = 1;
  auto writer = a->create_writer("/cy/latched", "vg::PointCloud", qos);
  for (std::uint64_t seq = 0; seq < 3; ++seq) writer->write(small_cloud_cdr(seq));
  Inbox inbox;  // joins after every write
  auto reader = b->create_reader("/cy/latched", "vg::PointCloud", qos, inbox.handler());
  ASSERT_TRUE(inbox.wait_for(1, 10.0)) << "the late joiner got nothing";
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // would an older sample follow?
  const auto got = inbox.samples();
  ASSERT_EQ(got.size(), 1u) << "depth 1 keeps only the last sample";
  EXPECT_TRUE(got[0].cdr == small_cloud_cdr(2));
}

// The topic's depth, not 1: Cyclone keeps late joiners' samples by the durability service's
// history, which the transport sets from the topic's (domain 231).
TEST(CycloneDdsTransport, TransientLocalLateJoinerGetsEverySampleTheTopicsDepthKeeps) {
  auto a = make_transport(loopback("cyclonedds", 231));
  auto b = make_transport(loopback("cyclonedds", 231));
  QosSpec qos;
  qos.transient_local = true;
  qos.depth = 50;
  auto writer = a->create_writer("/cy/history", "vg::PointCloud", qos);
  for (std::uint64_t seq = 0; seq < 20; ++seq) writer->write(small_cloud_cdr(seq));
  Inbox inbox;  // joins after every write
  auto reader = b->create_reader("/cy/history", "vg::PointCloud", qos, inbox.handler());
  ASSERT_TRUE(inbox.wait_for(20, 10.0)) << "the late joiner got " << inbox.samples().size() << " of 20";
  const auto got = inbox.samples();
  ASSERT_EQ(got.size(), 20u);
  for (std::uint64_t seq = 0; seq < 20; ++seq) EXPECT_TRUE(got[seq].cdr == small_cloud_cdr(seq)) << "sample " << seq;
}

TEST(CycloneDdsTransport, FullSizeColourFrameArrivesIntact) {
  const auto cdr = full_frame_cdr();
  ASSERT_GT(cdr.size(), 4500000u);
  QosSpec qos;
  qos.depth = 2;
  expect_one_way("cyclonedds", "cyclonedds", 164, "/cy/frame", cdr, qos);
}

TEST(CycloneDdsTransport, DiscoveredTopicsCountWritersAndReadersWithTheirType) {
  auto a = make_transport(loopback("cyclonedds", 165));
  auto b = make_transport(loopback("cyclonedds", 165));
  auto writer = a->create_writer("/cy/seen", "vg::GraspCommand", {});
  Inbox inbox;
  auto reader = b->create_reader("/cy/seen", "vg::GraspCommand", {}, inbox.handler());
  DiscoveredTopic seen;
  ASSERT_TRUE(wait_until(10.0, [&] {
    for (const auto& t : a->discovered_topics()) {
      if (t.name == "/cy/seen") seen = t;
    }
    return seen.writers == 1 && seen.readers == 1;
  })) << "writers " << seen.writers << ", readers " << seen.readers;
  EXPECT_EQ(seen.type_name, "vg::GraspCommand");
  reader.reset();
  EXPECT_TRUE(wait_until(10.0, [&] {
    for (const auto& t : a->discovered_topics()) {
      if (t.name == "/cy/seen") return t.readers == 0;
    }
    return true;
  })) << "a deleted reader is still listed";
}

TEST(CycloneDdsTransport, TwoTopicsOfOneNameButDifferentTypesAreRefused) {
  auto a = make_transport(loopback("cyclonedds", 166));
  auto writer = a->create_writer("/cy/typed", "vg::PointCloud", {});
  try {
    a->create_writer("/cy/typed", "vg::GraspCommand", {});
    FAIL() << "a second type on one topic was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/cy/typed"), std::string::npos) << e.what();
  }
}

TEST(CrossVendor, FastDdsWriterReachesCycloneReaderByteIdentical) {
  expect_one_way("fastdds", "cyclonedds", 167, "/x/fast_to_cyclone", small_cloud_cdr(11));
  expect_one_way("fastdds", "cyclonedds", 167, "/x/fast_to_cyclone_odd", kOddSizedSample, {},
                 kOddSizedSampleOnTheWire);
}

TEST(CrossVendor, CycloneWriterReachesFastDdsReaderByteIdentical) {
  expect_one_way("cyclonedds", "fastdds", 168, "/x/cyclone_to_fast", small_cloud_cdr(12));
  expect_one_way("cyclonedds", "fastdds", 168, "/x/cyclone_to_fast_odd", kOddSizedSample, {},
                 kOddSizedSampleOnTheWire);
}

TEST(CrossVendor, FullSizeFramesCrossBothWaysIntact) {
  const auto cdr = full_frame_cdr();
  QosSpec qos;
  qos.depth = 2;
  expect_one_way("fastdds", "cyclonedds", 169, "/x/frame_f2c", cdr, qos);
  expect_one_way("cyclonedds", "fastdds", 170, "/x/frame_c2f", cdr, qos);
}

TEST(CrossVendor, TransientLocalCommandReachesALateCycloneReader) {
  auto fast = make_transport(loopback("fastdds", 171));
  QosSpec qos;
  qos.transient_local = true;
  qos.depth = 1;
  auto writer = fast->create_writer("/x/latched", "vg::PointCloud", qos);
  writer->write(small_cloud_cdr(41));
  auto cyclone = make_transport(loopback("cyclonedds", 171));
  Inbox inbox;
  auto reader = cyclone->create_reader("/x/latched", "vg::PointCloud", qos, inbox.handler());
  ASSERT_TRUE(inbox.wait_for(1, 10.0)) << "the Cyclone late joiner got nothing from Fast DDS";
  EXPECT_TRUE(inbox.samples().front().cdr == small_cloud_cdr(41));
}

TEST(Middleware, UnknownNameIsRefusedListingTheAvailableOnes) {
  TransportConfig c = loopback("opendds", 172);
  try {
    make_transport(c);
    FAIL() << "an unknown middleware was accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'opendds'"), std::string::npos) << what;
    EXPECT_NE(what.find("fastdds, cyclonedds"), std::string::npos) << what;
  }
  // The graph file says the same before anything starts.
  try {
    load_graph_text("dds: {middleware: opendds}\ncomponents: []\n", "g.yaml");
    FAIL() << "a graph with an unknown middleware was accepted";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("opendds"), std::string::npos) << what;
    EXPECT_NE(what.find("cyclonedds"), std::string::npos) << what;
  }
}

}  // namespace
