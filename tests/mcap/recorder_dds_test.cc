// The recorder and player components in a real graph (Fast DDS, loopback,
// private domains): lossless recording with QoS and schemas, and
// player -> component under test -> recorder in lockstep and timed modes.
#include <gtest/gtest.h>

#include <set>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <sstream>

#include "commands.hpp"  // tools/vacgrasp: the verbs, in-process
#include <vacgrasp/cdr/cdr.hpp>
#include "record_play.hpp"
#include <vacgrasp/cdr/idl.hpp>
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/writer.hpp>
#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/runtime.hpp>

#include "test_support.hpp"

using namespace vacgrasp::mcap;
namespace cdr = vacgrasp::cdr;
namespace idl = vacgrasp::idl;

namespace {

std::string dds_header(int domain) {
  return "dds: {domain_id: " + std::to_string(domain) +
         ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
         "plugin_path: [" VACGRASP_TEST_PLUGIN_DIR "]\n";
}

std::string run_graph(const std::string& yaml, double max_s, std::uint64_t max_samples = 0) {
  vacgrasp::Runtime rt(vacgrasp::load_graph_text(yaml, "test.yaml"), vacgrasp::RuntimeOptions{});
  rt.start();
  std::atomic<bool> interrupted{false};
  vacgrasp::RunLimits limits;
  limits.duration_s = max_s;
  limits.max_samples = max_samples;
  const std::string why = rt.run(limits, interrupted);
  rt.stop();
  return why;
}

std::vector<std::uint64_t> header_seqs(const std::string& path, const std::string& topic) {
  Reader reader(path);
  const Channel* channel = nullptr;
  for (const auto& [id, c] : reader.channels())
    if (c.topic == topic) channel = &c;
  if (!channel) return {};
  const auto defs = idl::Definitions::parse(reader.schema_of(*channel)->data);
  const idl::StructDef* root = defs.find_struct(reader.schema_of(*channel)->name);
  std::vector<std::uint64_t> out;
  ReadOptions ro;
  ro.topics = {topic};
  auto it = reader.messages(ro);
  Message m;
  while (it.next(m)) out.push_back(static_cast<std::uint64_t>(*cdr::read_number(*root, m.data.data(), m.data.size(), "header.seq")));
  return out;
}

TEST(RecorderComponent, RecordsEverySampleWithSchemaQosAndAttachment) {
  vgtest::TempDir dir;
  const std::string out = dir.file("rec.mcap");
  const std::string graph_file = dir.file("cell.yaml");
  std::ofstream(graph_file) << "# attached cell config\n";
  const int count = 300;
  const std::string yaml = dds_header(211) +
                           "topics:\n"
                           "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, durability: volatile, history: keep_all}}\n"
                           "components:\n"
                           "  - {id: src, plugin: test_source, params: {count: " + std::to_string(count) + ", rate_hz: 300}, outputs: {out: /camera/cloud}}\n"
                           "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0, attachments: [" + graph_file + "]},"
                           " inputs: {topics: [/camera/cloud]}}\n";
  run_graph(yaml, 15, count);
  Reader reader(out);
  ASSERT_TRUE(reader.has_summary());
  ASSERT_EQ(reader.channels().size(), 1u);
  const Channel& c = reader.channels().begin()->second;
  EXPECT_EQ(c.topic, "/camera/cloud");
  EXPECT_EQ(c.message_encoding, "cdr");
  EXPECT_EQ(c.metadata.at("qos.reliability"), "reliable");
  EXPECT_EQ(c.metadata.at("qos.history"), "keep_all");
  EXPECT_EQ(reader.schema_of(c)->name, "vg::PointCloud");
  EXPECT_EQ(reader.schema_of(c)->data, vacgrasp::message_schema_idl("vg::PointCloud"));
  // The listed file, and the graph the recorder ran in (attach_graph, default on).
  ASSERT_EQ(reader.attachment_indexes().size(), 2u);
  std::set<std::string> names;
  for (const auto& a : reader.attachment_indexes()) names.insert(a.name);
  EXPECT_EQ(names, (std::set<std::string>{"cell.yaml", "graph.yaml"}));
  const auto seqs = header_seqs(out, "/camera/cloud");
  ASSERT_EQ(seqs.size(), static_cast<std::size_t>(count)) << "every published sample must be recorded";
  for (int i = 0; i < count; ++i) EXPECT_EQ(seqs[i], static_cast<std::uint64_t>(i));
  // The bytes decode with the generated codec: nothing was re-serialised wrongly.
  auto it = reader.messages();
  Message m;
  ASSERT_TRUE(it.next(m));
  vg::PointCloud cloud;
  vacgrasp::deserialize_message(m.data, cloud);
  EXPECT_EQ(cloud.xyz().size(), 3u);
  EXPECT_FLOAT_EQ(cloud.xyz()[2], 0.5f);
}

// A recording of `count` clouds `period_ms` apart on `topic`.
std::vector<std::vector<std::uint8_t>> make_input(const std::string& path, const std::string& topic, int count, int period_ms) {
  Writer w(path);
  const auto s = w.add_schema("vg::PointCloud", "omgidl", vacgrasp::message_schema_idl("vg::PointCloud"));
  const auto c = w.add_channel(s, topic, "cdr", {{"qos.reliability", "reliable"}});
  std::vector<std::vector<std::uint8_t>> sent;
  for (int i = 0; i < count; ++i) {
    vg::PointCloud cloud;
    cloud.header().seq(static_cast<std::uint64_t>(i));
    cloud.width(2);
    cloud.height(1);
    cloud.xyz({0.1f * i, 0.2f, 0.3f, 0.4f, 0.5f, 0.6f});
    sent.emplace_back();
    vacgrasp::serialize_message(cloud, sent.back());
    const std::uint64_t t = 2'000'000'000ull + static_cast<std::uint64_t>(i) * period_ms * 1'000'000ull;
    w.write_message(c, i, t, t, sent.back().data(), sent.back().size());
  }
  return sent;
}

TEST(PlayerComponent, LockstepThroughAComponentUnderTestIsCompleteAndInOrder) {
  vgtest::TempDir dir;
  const std::string in = dir.file("in.mcap"), out = dir.file("out.mcap");
  const auto sent = make_input(in, "/in", 40, 1000);  // 1 s apart: lockstep must not wait for that
  const std::string yaml = dds_header(212) +
                           "topics:\n"
                           "  - {name: /in, type: PointCloud, qos: {reliability: reliable, history: keep_all}}\n"
                           // transient_local: a recorder that matches the relay late still gets everything
                           "  - {name: /out, type: PointCloud, qos: {reliability: reliable, durability: transient_local, history: keep_all}}\n"
                           "components:\n"
                           "  - {id: play, plugin: player, params: {file: " + in + ", lockstep_reply_topic: /out, lockstep_reply_type: PointCloud, lockstep_timeout_s: 5}}\n"
                           "  - {id: relay, plugin: test_relay, inputs: {in: /in}, outputs: {out: /out}}\n"
                           "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0}, inputs: {topics: [/out]}}\n";
  const auto t0 = std::chrono::steady_clock::now();
  run_graph(yaml, 30);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 20.0);
  const auto seqs = header_seqs(out, "/out");
  ASSERT_EQ(seqs.size(), sent.size());
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], i);
  Reader reader(out);
  auto it = reader.messages();
  Message m;
  std::size_t i = 0;
  while (it.next(m)) EXPECT_EQ(m.data, sent[i++]) << "the relay forwards the message unchanged";
}

TEST(PlayerComponent, TimedPlaybackKeepsTheRecordedIntervals) {
  vgtest::TempDir dir;
  const std::string in = dir.file("in.mcap"), out = dir.file("out.mcap");
  make_input(in, "/camera/cloud", 60, 20);
  const std::string yaml = dds_header(213) +
                           "topics:\n"
                           "  - {name: /replayed, type: PointCloud, qos: {reliability: reliable, history: keep_all}}\n"
                           "components:\n"
                           "  - {id: play, plugin: player, params: " + vacgrasp::cli::to_flow_yaml(vacgrasp::cli::play_params_from_args({in, "--remap", "/camera/cloud:=/replayed"})) + "}\n"
                           "  - {id: rec, plugin: recorder, params: " + vacgrasp::cli::to_flow_yaml(vacgrasp::cli::record_params_from_args({"-o", out, "/replayed", "--stats-period-s", "0"})) +
                           ", inputs: {topics: [/replayed]}}\n";
  run_graph(yaml, 30);
  Reader reader(out);
  auto it = reader.messages();
  Message m;
  std::vector<std::uint64_t> times;
  while (it.next(m)) times.push_back(m.log_time_ns);
  ASSERT_EQ(times.size(), 60u);
  std::vector<double> errors_ms;
  for (std::size_t i = 1; i < times.size(); ++i) errors_ms.push_back(std::fabs((times[i] - times[i - 1]) / 1e6 - 20.0));
  std::sort(errors_ms.begin(), errors_ms.end());
  // Loose on purpose: this runs through DDS on a shared 2-core machine while
  // the rest of the suite builds and runs; bench/mcap measures the real numbers.
  EXPECT_LT(errors_ms[errors_ms.size() / 2], 5.0) << "median interval error (ms)";
  const double total_s = (times.back() - times.front()) / 1e9;
  EXPECT_NEAR(total_s, 59 * 0.020, 0.15);
}

// The short version of the benchmark: 640x480 clouds at 30 Hz, every one
// written (counted on both sides).
TEST(RecorderComponent, FullResolutionCloudsAt30HzAreAllRecorded) {
  vgtest::TempDir dir;
  const std::string out = dir.file("vga.mcap"), count_file = dir.file("sent.txt");
  const int frames = 90;  // 3 s
  const std::string yaml = dds_header(217) +
                           "topics:\n"
                           "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, history: keep_all}}\n"
                           "components:\n"
                           "  - {id: src, plugin: bench_cloud_source, params: {frames: " + std::to_string(frames) +
                           ", rate_hz: 30, count_file: " + count_file + "}, outputs: {out: /camera/cloud}}\n"
                           "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0}, inputs: {topics: [/camera/cloud]}}\n";
  run_graph(yaml, 30, frames);
  std::uint64_t sent = 0;
  std::ifstream(count_file) >> sent;
  EXPECT_EQ(sent, static_cast<std::uint64_t>(frames));
  const auto seqs = header_seqs(out, "/camera/cloud");
  ASSERT_EQ(seqs.size(), sent);
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], i);
  Reader reader(out);
  auto it = reader.messages();
  Message m;
  ASSERT_TRUE(it.next(m));
  EXPECT_GT(m.data.size(), 640u * 480u * 12u);
}

TEST(RecorderComponent, AllTopicsMinusExcludedAreFoundByDiscovery) {
  vgtest::TempDir dir;
  const std::string out = dir.file("all.mcap");
  // No health topic: this test counts the topics `all` finds (recording the
  // health topic under `all: true` is intended; docs/graph.md "Health topic").
  const std::string yaml = dds_header(215) +
                           "health: {enabled: false}\n"
                           "components:\n"
                           "  - {id: a, plugin: test_source, params: {count: 30, rate_hz: 30, wait_for_readers_s: 10}, outputs: {out: /camera/cloud}}\n"
                           "  - {id: b, plugin: test_source, params: {count: 30, rate_hz: 30, wait_for_readers_s: 1}, outputs: {out: /debug/cloud}}\n"
                           "  - {id: rec, plugin: recorder, params: " +
                           vacgrasp::cli::to_flow_yaml(vacgrasp::cli::record_params_from_args({"--all", "--exclude", "^/debug/", "-o", out, "--stats-period-s", "0"})) + "}\n";
  run_graph(yaml, 8);  // dynamic subscriptions do not count as sink samples: run a fixed time
  Reader reader(out);
  ASSERT_EQ(reader.channels().size(), 1u);
  EXPECT_EQ(reader.channels().begin()->second.topic, "/camera/cloud");
  const auto seqs = header_seqs(out, "/camera/cloud");
  ASSERT_EQ(seqs.size(), 30u);
  EXPECT_EQ(seqs.front(), 0u);
}

TEST(RecorderComponent, SnapshotOnSigusr1WritesTheLastSeconds) {
  vgtest::TempDir dir;
  const std::string out = dir.file("snap.mcap");
  const std::string yaml = dds_header(216) +
                           "topics:\n"
                           "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, history: keep_all}}\n"
                           "components:\n"
                           "  - {id: src, plugin: test_source, params: {count: 100000, rate_hz: 100}, outputs: {out: /camera/cloud}}\n"
                           "  - {id: rec, plugin: recorder, params: {output: " + out + ", snapshot_s: 0.5, stats_period_s: 0},"
                           " inputs: {topics: [/camera/cloud]}}\n";
  vacgrasp::Runtime rt(vacgrasp::load_graph_text(yaml, "test.yaml"), vacgrasp::RuntimeOptions{});
  rt.start();
  std::this_thread::sleep_for(std::chrono::milliseconds(3000));
  EXPECT_TRUE(std::filesystem::is_fifo(out + ".ctl"));
  // The CLI call: `vacgrasp bag snapshot OUTPUT.mcap` writes to the recorder's control FIFO OUTPUT.mcap.ctl.
  std::ostringstream cli_out, cli_err;
  ASSERT_EQ(vacgrasp::cli::bag_command({"snapshot", out}, cli_out, cli_err), 0) << cli_err.str();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  rt.stop();
  EXPECT_FALSE(std::filesystem::exists(out)) << "snapshot mode writes no continuous file";
  std::vector<std::string> snapshots;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(out).parent_path()))
    if (e.path().filename().string().rfind("snap_snapshot_", 0) == 0) snapshots.push_back(e.path().string());
  ASSERT_EQ(snapshots.size(), 1u);
  Reader reader(snapshots[0]);
  const auto& st = *reader.statistics();
  EXPECT_LE(st.message_end_time - st.message_start_time, 500'000'000ull);
  // ~50 at 100 Hz on an idle machine; on a loaded one the source's timer runs
  // late (25 seen at a load average of 22), so the count only says the window
  // is not empty: what makes it "the last half second" is the span above and
  // the consecutive, late sequence numbers below.
  EXPECT_GE(st.message_count, 2u);
  EXPECT_LE(st.message_count, 70u);  // a late timer may catch up in a burst
  const auto seqs = header_seqs(snapshots[0], "/camera/cloud");
  for (std::size_t i = 1; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], seqs[i - 1] + 1);
  EXPECT_GT(seqs.front(), 50u) << "only the last half second, not the start";
}

TEST(RecorderComponent, KillMinus9LeavesAFileThatRecoversToTheLastSecond) {
  vgtest::TempDir dir;
  const std::string out = dir.file("killed.mcap");
  const std::string graph = dir.file("graph.yaml");
  std::ofstream(graph) << dds_header(214) +
                              "topics:\n"
                              "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, history: keep_all}}\n"
                              "components:\n"
                              "  - {id: src, plugin: test_source, params: {count: 100000, rate_hz: 100}, outputs: {out: /camera/cloud}}\n"
                              "  - {id: rec, plugin: recorder, params: {output: " + out + ", flush_interval_ms: 200, stats_period_s: 0},"
                              " inputs: {topics: [/camera/cloud]}}\n";
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string log = dir.file("run.log");
    const std::string cmd = std::string("exec ") + VACGRASP_EXE + " run " + graph + " > " + log + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  // Start-up (plugins, DDS discovery) is slow when the machine is busy: wait
  // until the recorder has flushed data, then let it record a while longer.
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < give_up &&
         !(std::filesystem::exists(out) && std::filesystem::file_size(out) > 8000))
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  const auto kill_time = static_cast<std::uint64_t>(
      std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  ASSERT_EQ(kill(child, SIGKILL), 0);
  waitpid(child, nullptr, 0);

  std::string info_out, info_err;
  ASSERT_TRUE(std::filesystem::exists(out)) << vgtest::read_text(dir.file("run.log"));
  const RecoverReport report = recover_file(out, dir.file("recovered.mcap"));
  EXPECT_FALSE(report.input_was_clean);
  ASSERT_GT(report.messages, 20u) << vgtest::read_text(dir.file("run.log"));
  const auto seqs = header_seqs(dir.file("recovered.mcap"), "/camera/cloud");
  ASSERT_EQ(seqs.size(), report.messages);
  for (std::size_t i = 0; i < seqs.size(); ++i) ASSERT_EQ(seqs[i], i) << "recovered messages must be gap-free";
  Reader reader(dir.file("recovered.mcap"));
  EXPECT_GE(reader.statistics()->message_end_time + 1'000'000'000ull, kill_time) << "more than 1 s lost";
}

}  // namespace
