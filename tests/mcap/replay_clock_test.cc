// Done-when of the graph clock: a run of synthetic camera -> perception ->
// grasp_solver_lp is recorded, then its camera topic is replayed into
// perception -> grasp_solver_lp under `clock: replay` at rate 1, at rate 2 and
// in lockstep. Every replayed stamp is the recording's time of the cloud it
// derives from, so the three replays stamp identically. Real Fast DDS,
// loopback, domains 44-49.
//
// Why not "equal to the original run's ObjectEstimate stamps": the original
// perception stamped its answer with the system time after computing it
// (tens of ms after the cloud); that instant is not in the recording as
// anything a replay could follow. What the recording does hold exactly is the
// time of each cloud (its log time), and that is what the replay clock
// follows (docs/recording.md "Replaying with the recording's time").
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <fstream>

#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/runtime.hpp>

#include "test_support.hpp"

using namespace vacgrasp::mcap;

namespace {

constexpr int kFrames = 3;

std::string dds_header(int domain) {
  return "dds: {domain_id: " + std::to_string(domain) + ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n";
}

std::string topic(const std::string& name, const std::string& type) {
  return "  - {name: " + name + ", type: " + type +
         ", qos: {reliability: reliable, durability: transient_local, history: keep_all}}\n";
}

const std::string kPipeline =
    "  - {id: perception, plugin: perception, params: {object_estimator: {cell_file: " VACGRASP_SOURCE_DIR
    "/config/cells/default.yaml}}, inputs: {cloud: /camera/cloud}, outputs: {objects: /perception/objects}}\n"
    "  - {id: solver, plugin: grasp_solver_lp, params: {gripper_file: " VACGRASP_SOURCE_DIR
    "/config/grippers/paper_two_cup.yaml}, inputs: {objects: /perception/objects}, outputs: {grasps: /grasp/command}}\n";

void run_graph(const std::string& yaml, std::uint64_t max_samples) {
  vacgrasp::Runtime rt(vacgrasp::load_graph_text(yaml, "test.yaml"), vacgrasp::RuntimeOptions{});
  rt.start();
  std::atomic<bool> interrupted{false};
  vacgrasp::RunLimits limits;
  limits.duration_s = 120;
  limits.max_samples = max_samples;  // samples that reached the recorder
  rt.run(limits, interrupted);
  rt.stop();
}

std::int64_t ns(const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); }

struct Stamps {
  std::vector<std::int64_t> objects, objects_source, grasps, grasps_source;
  std::vector<std::int64_t> objects_publish_time, objects_log_time;
};

Stamps read_stamps(const std::string& file) {
  Stamps s;
  Reader reader(file);
  auto it = reader.messages();
  Message m;
  while (it.next(m)) {
    const std::string& t = reader.channels().at(m.channel_id).topic;
    if (t == "/perception/objects") {
      vg::ObjectEstimate e;
      vacgrasp::deserialize_message(m.data, e);
      s.objects.push_back(ns(e.header().stamp()));
      s.objects_source.push_back(ns(e.header().source_stamp()));
      s.objects_publish_time.push_back(static_cast<std::int64_t>(m.publish_time_ns));
      s.objects_log_time.push_back(static_cast<std::int64_t>(m.log_time_ns));
    } else if (t == "/grasp/command") {
      vg::GraspCommand g;
      vacgrasp::deserialize_message(m.data, g);
      s.grasps.push_back(ns(g.header().stamp()));
      s.grasps_source.push_back(ns(g.header().source_stamp()));
    }
  }
  return s;
}

// The replay graph: player (publishing /clock) -> perception -> solver ->
// recorder, the whole process under clock: replay.
std::string replay_graph(int domain, const std::string& in, const std::string& out, const std::string& mode) {
  return dds_header(domain) + "clock: replay\n" + "topics:\n" + topic("/camera/cloud", "PointCloud") +
         topic("/perception/objects", "ObjectEstimate") + topic("/grasp/command", "GraspCommand") +
         "components:\n"
         "  - {id: play, plugin: player, params: {file: " + in + ", topics: [/camera/cloud], publish_clock: true,"
         " shutdown_when_done: false, " + mode + "}}\n" + kPipeline +
         "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0},"
         " inputs: {topics: [/perception/objects, /grasp/command]}}\n";
}

// The original run, on the system clock, recorded whole (cloud, estimates,
// commands) into `original`.
void record_original_run(int domain, const std::string& original) {
  run_graph(dds_header(domain) + "topics:\n" + topic("/camera/cloud", "PointCloud") +
                topic("/perception/objects", "ObjectEstimate") + topic("/grasp/command", "GraspCommand") +
                "components:\n"
                "  - {id: cam, plugin: synthetic_sensor, params: {scene_file: " VACGRASP_SOURCE_DIR
                "/config/scenes/demo_three_objects.yaml, max_frames: " + std::to_string(kFrames) +
                ", rate_hz: 4}, outputs: {cloud: /camera/cloud}}\n" + kPipeline +
                "  - {id: rec, plugin: recorder, params: {output: " + original + ", stats_period_s: 0},"
                " inputs: {topics: [/camera/cloud, /perception/objects, /grasp/command]}}\n",
            3 * kFrames);
}

// The recorded time (log time) and header stamp of each cloud.
void read_clouds(const std::string& original, std::vector<std::int64_t>& log_time, std::vector<std::int64_t>& stamp) {
  Reader reader(original);
  ReadOptions only;
  only.topics = {"/camera/cloud"};
  auto it = reader.messages(only);
  Message m;
  while (it.next(m)) {
    vg::PointCloud c;
    vacgrasp::deserialize_message(m.data, c);
    log_time.push_back(static_cast<std::int64_t>(m.log_time_ns));
    stamp.push_back(ns(c.header().stamp()));
  }
}

TEST(ReplayedGraph, ReplayedStampsAreTheRecordingsTimeOfTheirCloudAtAnyRateAndInLockstep) {
  vgtest::TempDir dir;
  // 1. The original run, on the system clock, recorded whole.
  const std::string original = dir.file("original.mcap");
  record_original_run(44, original);
  std::vector<std::int64_t> cloud_log_time, cloud_stamp;
  read_clouds(original, cloud_log_time, cloud_stamp);
  ASSERT_EQ(cloud_log_time.size(), static_cast<std::size_t>(kFrames));
  const Stamps orig = read_stamps(original);
  ASSERT_EQ(orig.objects.size(), static_cast<std::size_t>(kFrames));
  ASSERT_EQ(orig.grasps.size(), static_cast<std::size_t>(kFrames));

  // 2. The camera topic replayed under clock: replay, three ways.
  const std::vector<std::pair<std::string, std::string>> modes = {
      {"rate 1", "rate: 1.0"},
      {"rate 2", "rate: 2.0"},
      {"lockstep", "lockstep_reply_topic: /grasp/command, lockstep_reply_type: GraspCommand, lockstep_timeout_s: 30"}};
  std::vector<Stamps> replays;
  int domain = 45;
  for (const auto& [name, mode] : modes) {
    const std::string out = dir.file("replay_" + std::to_string(domain) + ".mcap");
    run_graph(replay_graph(domain++, original, out, mode), 2 * kFrames);
    replays.push_back(read_stamps(out));
    const Stamps& r = replays.back();
    ASSERT_EQ(r.objects.size(), static_cast<std::size_t>(kFrames)) << name;
    ASSERT_EQ(r.grasps.size(), static_cast<std::size_t>(kFrames)) << name;
    for (int i = 0; i < kFrames; ++i) {
      // Every stamp is the recording's time of the cloud it derives from.
      EXPECT_EQ(r.objects[i], cloud_log_time[i]) << name << ", estimate " << i;
      EXPECT_EQ(r.grasps[i], cloud_log_time[i]) << name << ", command " << i;
      // What the original carried through is carried through again.
      EXPECT_EQ(r.objects_source[i], cloud_stamp[i]) << name << ", estimate " << i;
      EXPECT_EQ(r.objects_source[i], orig.objects_source[i]) << name << ", estimate " << i;
      EXPECT_EQ(r.grasps_source[i], orig.grasps_source[i]) << name << ", command " << i;
      // The DDS source timestamp (MCAP publish_time) is the replay time too;
      // the log time stays the receive time, i.e. now, after the recording.
      EXPECT_EQ(r.objects_publish_time[i], cloud_log_time[i]) << name << ", estimate " << i;
      EXPECT_GT(r.objects_log_time[i], cloud_log_time.back()) << name << ", estimate " << i;
    }
  }
  // 3. Identical stamps whatever the rate, and in lockstep.
  for (std::size_t k = 1; k < replays.size(); ++k) {
    EXPECT_EQ(replays[k].objects, replays[0].objects) << modes[k].first << " vs " << modes[0].first;
    EXPECT_EQ(replays[k].grasps, replays[0].grasps) << modes[k].first << " vs " << modes[0].first;
  }
  // The original perception stamped after computing: later than its cloud's
  // recorded time is not guaranteed (log time is the recorder's receive time),
  // but it is never before the cloud's own stamp.
  for (int i = 0; i < kFrames; ++i) EXPECT_GE(orig.objects[i], cloud_stamp[i]) << "original estimate " << i;
}

// The same across processes: `vacgrasp play --clock --rate 2` in one process,
// perception -> solver -> recorder under clock: replay in this one. The
// samples cross the process boundary with their source timestamps (and /clock
// with them), and the stamps are still the recording's time of each cloud.
TEST(ReplayedGraph, PlayClockInAnotherProcessGivesTheSameStamps) {
  vgtest::TempDir dir;
  const std::string original = dir.file("original.mcap");
  record_original_run(48, original);
  std::vector<std::int64_t> cloud_log_time, cloud_stamp;
  read_clouds(original, cloud_log_time, cloud_stamp);
  ASSERT_EQ(cloud_log_time.size(), static_cast<std::size_t>(kFrames));

  const std::string out = dir.file("replay.mcap"), graph = dir.file("replay.yaml");
  // The played topic volatile: the player's writer takes its QoS from this graph (--graph).
  std::ofstream(graph) << dds_header(49) + "clock: replay\n" + "topics:\n" +
                              "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, history: keep_all}}\n" +
                              topic("/perception/objects", "ObjectEstimate") + topic("/grasp/command", "GraspCommand") +
                              "components:\n" + kPipeline +
                              "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0},"
                              " inputs: {topics: [/perception/objects, /grasp/command]}}\n";
  vacgrasp::Runtime rt(vacgrasp::load_graph_file(graph), vacgrasp::RuntimeOptions{});
  rt.start();
  const std::string log = dir.file("play.log");
  const pid_t player = fork();
  ASSERT_GE(player, 0);
  if (player == 0) {
    const std::string cmd = std::string("exec ") + VACGRASP_EXE + " play " + original +
                            " --topics /camera/cloud --rate 2 --clock --wait-for-readers 20 --loopback --graph " + graph + " > " +
                            log + " 2>&1";
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  std::atomic<bool> interrupted{false};
  vacgrasp::RunLimits limits;
  limits.duration_s = 120;
  limits.max_samples = 2 * kFrames;
  rt.run(limits, interrupted);
  rt.stop();
  int status = 0;
  waitpid(player, &status, 0);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << vgtest::read_text(log);

  const Stamps r = read_stamps(out);
  ASSERT_EQ(r.objects.size(), static_cast<std::size_t>(kFrames)) << vgtest::read_text(log);
  ASSERT_EQ(r.grasps.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    EXPECT_EQ(r.objects[i], cloud_log_time[i]) << "estimate " << i;
    EXPECT_EQ(r.grasps[i], cloud_log_time[i]) << "command " << i;
    EXPECT_EQ(r.objects_source[i], cloud_stamp[i]) << "estimate " << i;
  }
}

}  // namespace
