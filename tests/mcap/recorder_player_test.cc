// RecorderCore and PlayerCore without DDS: selection, lossless writing,
// counts, split, snapshot, QoS metadata; playback timing, rate, remap,
// offset, loop and lockstep.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include <vacgrasp/recording/player.hpp>
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/recording/recorder.hpp>

#include "test_support.hpp"

using namespace vacgrasp::mcap;

namespace {

// The recorder component's gripper-fault trigger (components/recorder): the
// library itself knows no message type.
const SnapshotTrigger kGripperFault{"vg::VacuumStatus", "state", "GRIPPER_FAULT", "fault_code", "VacuumStatus fault"};
bool fault_fired(RecorderCore& rec) { return rec.take_snapshot_trigger() == kGripperFault.reason; }

std::string schema_for(const std::string& type) {
  if (type == "vg::PointCloud") return vgtest::schema_text("PointCloud.idl");
  if (type == "vg::VacuumStatus") return vgtest::schema_text("VacuumStatus.idl");
  throw std::runtime_error("unknown type " + type);
}

TEST(RecorderCore, SelectsByNameAllAndExclude) {
  RecorderOptions o;
  o.topics = {"/a", "/b"};
  EXPECT_TRUE(o.selects("/a"));
  EXPECT_FALSE(o.selects("/c"));
  o.all = true;
  o.exclude = "^/debug/";
  EXPECT_TRUE(o.selects("/c"));
  EXPECT_FALSE(o.selects("/debug/x"));
  o.exclude = "([";
  try {
    o.validate();
    FAIL();
  } catch (const McapError& e) {
    EXPECT_NE(std::string(e.what()).find("exclude: invalid regex"), std::string::npos) << e.what();
  }
  RecorderOptions none;
  EXPECT_THROW(none.validate(), McapError);
}

TEST(RecorderCore, WritesExactBytesQosAttachmentsAndCountsGapsAsLost) {
  vgtest::TempDir dir;
  RecorderOptions o;
  o.output = dir.file("rec.mcap");
  o.all = true;
  o.exclude = "ignored";
  std::vector<std::vector<std::uint8_t>> sent;
  {
    RecorderCore rec(o, schema_for);
    rec.add_attachment("graph.yaml", "application/yaml", "nodes: []\n");
    rec.add_topic("/camera/cloud", "vg::PointCloud", "reliability=reliable durability=volatile history=keep_all");
    for (std::uint64_t seq : {0, 1, 2, 5, 6}) {  // 3 and 4 never arrived
      sent.push_back(vgtest::point_cloud_cdr(seq, 10));
      EXPECT_TRUE(rec.on_sample("/camera/cloud", "vg::PointCloud", sent.back().data(), sent.back().size(),
                                1'000'000'000 + seq * 1000, 7));
    }
    const auto ignored = vgtest::vacuum_status_cdr(0, 0, 0);
    EXPECT_FALSE(rec.on_sample("/ignored", "vg::VacuumStatus", ignored.data(), ignored.size(), 1, 1));
    rec.close();
    const auto counts = rec.counts();
    ASSERT_EQ(counts.size(), 1u);
    EXPECT_EQ(counts[0].received, 5u);
    EXPECT_EQ(counts[0].written, 5u);
    EXPECT_EQ(counts[0].lost, 2u);
    EXPECT_NE(rec.counts_text().find("/camera/cloud (vg::PointCloud): received 5, written 5, lost 2"), std::string::npos);
  }
  Reader reader(o.output);
  ASSERT_EQ(reader.channels().size(), 1u);
  const Channel& c = reader.channels().begin()->second;
  EXPECT_EQ(c.topic, "/camera/cloud");
  EXPECT_EQ(c.metadata.at("qos.reliability"), "reliable");
  EXPECT_EQ(c.metadata.at("qos.history"), "keep_all");
  EXPECT_EQ(reader.schema_of(c)->name, "vg::PointCloud");
  EXPECT_EQ(reader.schema_of(c)->encoding, "omgidl");
  ASSERT_EQ(reader.attachment_indexes().size(), 1u);
  auto it = reader.messages();
  Message m;
  std::size_t n = 0;
  while (it.next(m)) {
    EXPECT_EQ(m.data, sent[n]) << "the recorder must not alter a byte";
    EXPECT_EQ(m.publish_time_ns, 7u);
    ++n;
  }
  EXPECT_EQ(n, sent.size());
}

TEST(RecorderCore, SnapshotKeepsOnlyTheLastSecondsAndTriggersOnFault) {
  vgtest::TempDir dir;
  RecorderOptions o;
  o.output = dir.file("snap.mcap");
  o.topics = {"/gripper/status", "/camera/cloud"};
  o.snapshot_s = 2.0;
  o.snapshot_triggers = {kGripperFault};
  RecorderCore rec(o, schema_for);
  EXPECT_TRUE(rec.files().empty());
  for (int i = 0; i < 100; ++i) {  // 10 s at 10 Hz, no fault
    const auto c = vgtest::point_cloud_cdr(i, 5);
    rec.on_sample("/camera/cloud", "vg::PointCloud", c.data(), c.size(), 1'000'000'000ll + i * 100'000'000ll, 0);
    const auto s = vgtest::vacuum_status_cdr(i, 2, -0.5);
    rec.on_sample("/gripper/status", "vg::VacuumStatus", s.data(), s.size(), 1'000'000'000ll + i * 100'000'000ll + 1, 0);
  }
  EXPECT_FALSE(fault_fired(rec));
  const auto fault = vgtest::vacuum_status_cdr(100, 4, -0.1);  // GRIPPER_FAULT
  rec.on_sample("/gripper/status", "vg::VacuumStatus", fault.data(), fault.size(), 1'000'000'000ll + 100 * 100'000'000ll, 0);
  ASSERT_TRUE(fault_fired(rec));
  const std::string file = rec.trigger_snapshot("VacuumStatus fault");
  ASSERT_FALSE(file.empty());
  EXPECT_NE(file.find("snap_snapshot_"), std::string::npos) << file;
  Reader reader(file);
  ASSERT_TRUE(reader.statistics());
  const auto& st = *reader.statistics();
  EXPECT_LE(st.message_end_time - st.message_start_time, 2'000'000'000ull);
  EXPECT_GE(st.message_count, 38u);  // ~2 s of two 10 Hz topics
  EXPECT_LE(st.message_count, 43u);
  EXPECT_EQ(st.message_end_time, 1'000'000'000ull + 100 * 100'000'000ull);
  bool has_reason = false;
  for (const auto& ai : reader.attachment_indexes()) has_reason |= ai.name == "snapshot_reason.txt";
  EXPECT_TRUE(has_reason);
  // A fault code alone also triggers.
  const auto coded = vgtest::vacuum_status_cdr(101, 2, -0.5, 17);
  rec.on_sample("/gripper/status", "vg::VacuumStatus", coded.data(), coded.size(), 11'000'000'000ll, 0);
  EXPECT_TRUE(fault_fired(rec));
}

TEST(RecorderCore, SplitBySizeWritesEverySampleOnce) {
  vgtest::TempDir dir;
  RecorderOptions o;
  o.output = dir.file("split.mcap");
  o.topics = {"/camera/cloud"};
  o.split.max_file_bytes = 30'000;
  RecorderCore rec(o, schema_for);
  for (int i = 0; i < 100; ++i) {
    const auto c = vgtest::point_cloud_cdr(i, 100);
    rec.on_sample("/camera/cloud", "vg::PointCloud", c.data(), c.size(), 1'000'000'000ll + i * 1000, 0);
  }
  rec.close();
  ASSERT_GT(rec.files().size(), 3u);
  std::uint64_t total = 0;
  for (const auto& f : rec.files()) total += Reader(f).statistics()->message_count;
  EXPECT_EQ(total, 100u);
  EXPECT_EQ(rec.counts()[0].written, 100u);
}

std::string write_recording(const std::string& path, int count, std::uint64_t period_ns) {
  Writer w(path);
  const auto s = w.add_schema("vg::VacuumStatus", "omgidl", vgtest::schema_text("VacuumStatus.idl"));
  const auto a = w.add_channel(s, "/gripper/status", "cdr");
  const auto b = w.add_channel(s, "/other", "cdr");
  for (int i = 0; i < count; ++i) {
    const auto d = vgtest::vacuum_status_cdr(i, 1, -0.5);
    w.write_message(i % 2 ? b : a, i, 5'000'000'000ull + i * period_ns, 0, d.data(), d.size());
  }
  return path;
}

TEST(PlayerCore, FollowsRecordedTimingScaledByRate) {
  vgtest::TempDir dir;
  PlayerOptions o;
  o.files = {write_recording(dir.file("p.mcap"), 40, 10'000'000)};  // 10 ms apart, 0.39 s
  o.rate = 2.0;
  PlayerCore player(o);
  EXPECT_NEAR(player.duration_s(), 0.39, 1e-9);
  std::vector<std::chrono::steady_clock::time_point> times;
  const PlayResult r = player.run([&](const PlayedTopic&, const Message&) { times.push_back(std::chrono::steady_clock::now()); },
                                  [](double) { return true; }, [] { return false; });
  ASSERT_EQ(r.published, 40u);
  const double elapsed = std::chrono::duration<double>(times.back() - times.front()).count();
  EXPECT_NEAR(elapsed, 0.195, 0.03);
  std::vector<std::int64_t> errors = r.timing_error_ns;
  std::sort(errors.begin(), errors.end());
  // The < 1 ms target is measured by bench/mcap (vacgrasp_mcap_play_bench); here
  // the suite runs in parallel on a shared 2-core machine, so only gross lateness fails.
  EXPECT_LT(errors[errors.size() / 2], 5'000'000) << "median timing error (ns)";
}

TEST(PlayerCore, TopicsRemapOffsetAndLoop) {
  vgtest::TempDir dir;
  PlayerOptions o;
  o.files = {write_recording(dir.file("p.mcap"), 20, 1'000'000)};
  o.topics = {"/gripper/status"};
  o.remap = {PlayerOptions::parse_remap("/gripper/status:=/replay/status")};
  o.start_offset_s = 0.010;  // skip the first 10 ms = messages 0..9
  o.as_fast_as_possible = true;
  o.loop = true;
  o.max_loops = 2;
  PlayerCore player(o);
  ASSERT_EQ(player.topics().size(), 1u);
  EXPECT_EQ(player.topics()[0].topic, "/replay/status");
  EXPECT_EQ(player.topics()[0].type_name, "vg::VacuumStatus");
  std::vector<std::uint32_t> sequences;
  const PlayResult r = player.run(
      [&](const PlayedTopic& t, const Message& m) {
        EXPECT_EQ(t.topic, "/replay/status");
        sequences.push_back(m.sequence);
      },
      [](double) { return true; }, [] { return false; });
  EXPECT_EQ(r.loops, 2u);
  // even sequences >= 10, twice
  const std::vector<std::uint32_t> once = {10, 12, 14, 16, 18};
  std::vector<std::uint32_t> expected = once;
  expected.insert(expected.end(), once.begin(), once.end());
  EXPECT_EQ(sequences, expected);
  EXPECT_THROW(PlayerOptions::parse_remap("nonsense"), McapError);
  PlayerOptions bad = o;
  bad.topics = {"/nope"};
  EXPECT_THROW(PlayerCore{bad}, McapError);
  bad = o;
  bad.rate = 0;
  EXPECT_THROW(PlayerCore{bad}, McapError);
}

TEST(PlayerCore, LockstepReleasesTheNextMessageOnlyAfterTheReply) {
  vgtest::TempDir dir;
  PlayerOptions o;
  o.files = {write_recording(dir.file("p.mcap"), 10, 1'000'000'000)};  // 1 s apart: lockstep ignores timing
  o.lockstep_reply_topic = "/reply";
  o.lockstep_timeout_s = 0.5;
  PlayerCore player(o);
  int outstanding = 0, published = 0, waits = 0;
  const auto t0 = std::chrono::steady_clock::now();
  const PlayResult r = player.run(
      [&](const PlayedTopic&, const Message&) {
        EXPECT_EQ(outstanding, 0) << "message released before the previous one was answered";
        ++outstanding;
        ++published;
      },
      [&](double) {
        ++waits;
        outstanding = 0;
        return waits != 4;  // the 4th is not answered in time: a timeout, playback goes on
      },
      [] { return false; });
  EXPECT_EQ(published, 10);
  EXPECT_EQ(r.lockstep_timeouts, 1u);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
}

TEST(RecorderCore, SnapshotTriggersAreTheCallersTheLibraryKnowsNoMessageType) {
  vgtest::TempDir dir;
  RecorderOptions o;
  o.output = dir.file("generic.mcap");
  o.topics = {"/gripper/status"};
  o.snapshot_s = 5.0;
  {
    RecorderCore none(o, schema_for);  // no trigger given: a FAULT is recorded, nothing fires
    const auto fault = vgtest::vacuum_status_cdr(0, 4, -0.1, 4);
    none.on_sample("/gripper/status", "vg::VacuumStatus", fault.data(), fault.size(), 1'000'000'000, 0);
    EXPECT_EQ(none.take_snapshot_trigger(), "");
  }
  o.snapshot_triggers = {{"vg::VacuumStatus", "", "", "fault_code", "a fault code"}};  // the code alone
  RecorderCore rec(o, schema_for);
  std::int64_t t_ns = 1'000'000'000;
  auto feed = [&](std::uint64_t seq, std::uint32_t state, std::uint32_t code) {
    const auto s = vgtest::vacuum_status_cdr(seq, state, -0.1, code);
    rec.on_sample("/gripper/status", "vg::VacuumStatus", s.data(), s.size(), t_ns += 50'000'000, 0);
  };
  feed(0, 4, 0);  // state FAULT without a code: this trigger does not watch the state
  EXPECT_EQ(rec.take_snapshot_trigger(), "");
  feed(1, 4, 9);
  EXPECT_EQ(rec.take_snapshot_trigger(), "a fault code");
  feed(2, 4, 9);  // held
  EXPECT_EQ(rec.take_snapshot_trigger(), "");
}

}  // namespace

TEST(RecorderCore, HeldFaultTriggersOnceAndANewFaultAgain) {
  vgtest::TempDir dir;
  RecorderOptions o;
  o.output = dir.file("held.mcap");
  o.topics = {"/gripper/status"};
  o.snapshot_s = 5.0;
  o.snapshot_triggers = {kGripperFault};
  RecorderCore rec(o, schema_for);
  std::int64_t t_ns = 1'000'000'000;
  auto feed = [&](std::uint64_t seq, std::uint32_t state, std::uint32_t code) {
    const auto s = vgtest::vacuum_status_cdr(seq, state, -0.1, code);
    rec.on_sample("/gripper/status", "vg::VacuumStatus", s.data(), s.size(), t_ns += 50'000'000, 0);
  };
  feed(0, 1, 0);  // EVACUATING
  EXPECT_FALSE(fault_fired(rec));
  feed(1, 4, 4);  // FAULT, evacuation timeout: the fault begins
  EXPECT_TRUE(fault_fired(rec));
  for (std::uint64_t i = 2; i < 40; ++i) feed(i, 4, 4);  // the same FAULT, published periodically
  EXPECT_FALSE(fault_fired(rec)) << "a held fault is one event";
  feed(40, 4, 1);  // another fault code: a new fault
  EXPECT_TRUE(fault_fired(rec));
  feed(41, 1, 0);  // reset by a new command
  feed(42, 4, 1);  // and faulted again
  EXPECT_TRUE(fault_fired(rec));
}
