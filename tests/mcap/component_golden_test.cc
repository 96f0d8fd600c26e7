// Component-wise test as a graph, the way users test one component alone:
// a recording made by the test from the synthetic camera, replayed in lockstep
// into the grasp solver, its output recorded and compared with `bag diff`
// against a golden run.
#include <gtest/gtest.h>

#include <atomic>
#include <sstream>

#include "commands.hpp"  // tools/vacgrasp: the verbs, in-process
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/runtime.hpp>

#include "test_support.hpp"

using namespace vacgrasp::mcap;

namespace {

std::string dds_header(int domain) {
  return "dds: {domain_id: " + std::to_string(domain) + ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n";
}

void run_graph(const std::string& yaml, double max_s, std::uint64_t max_samples = 0) {
  vacgrasp::Runtime rt(vacgrasp::load_graph_text(yaml, "test.yaml"), vacgrasp::RuntimeOptions{});
  rt.start();
  std::atomic<bool> interrupted{false};
  vacgrasp::RunLimits limits;
  limits.duration_s = max_s;
  limits.max_samples = max_samples;
  rt.run(limits, interrupted);
  rt.stop();
}

// Records `frames` frames of the synthetic demo scene into `out`: the cloud,
// and with `with_truth` the ground-truth ObjectEstimate too. transient_local +
// keep_all: a recorder that discovers a writer late still gets every sample.
void record_synthetic_scene(int domain, const std::string& out, int frames, bool with_truth) {
  auto topic = [&](const std::string& name, const std::string& type) {
    return "  - {name: " + name + ", type: " + type +
           ", qos: {reliability: reliable, durability: transient_local, history: keep_all}}\n";
  };
  const std::string outputs = with_truth ? "{cloud: /camera/cloud, truth: /truth/objects}" : "{cloud: /camera/cloud}";
  const std::string recorded = with_truth ? "[/camera/cloud, /truth/objects]" : "[/camera/cloud]";
  run_graph(dds_header(domain) + "topics:\n" + topic("/camera/cloud", "PointCloud") +
                (with_truth ? topic("/truth/objects", "ObjectEstimate") : "") +
                "components:\n"
                "  - {id: cam, plugin: synthetic_sensor, params: {scene_file: " VACGRASP_SOURCE_DIR
                "/config/scenes/demo_three_objects.yaml, max_frames: " + std::to_string(frames) + ", rate_hz: 4},"
                " outputs: " + outputs + "}\n"
                "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0},"
                " inputs: {topics: " + recorded + "}}\n",
            60, static_cast<std::uint64_t>(with_truth ? 2 * frames : frames));
}

// One component under test between a lockstep player and a recorder: the
// player replays `played` from `in` (optionally remapped), waits for each
// reply on `reply`, and the recorder writes the replies to `out`.
struct LockstepRun {
  std::string played_topic, played_type, remap, reply_topic, reply_type, component;
};
std::string lockstep_graph(int domain, const std::string& in, const std::string& out, const LockstepRun& r) {
  const std::string played_as = r.remap.empty() ? r.played_topic : r.remap.substr(r.remap.find(":=") + 2);
  return dds_header(domain) +
         "topics:\n"
         "  - {name: " + played_as + ", type: " + r.played_type + ", qos: {reliability: reliable, history: keep_all}}\n"
         "  - {name: " + r.reply_topic + ", type: " + r.reply_type +
         ", qos: {reliability: reliable, durability: transient_local, history: keep_all}}\n"
         "components:\n"
         "  - {id: play, plugin: player, params: {file: " + in + ", topics: [" + r.played_topic + "]," +
         (r.remap.empty() ? "" : " remap: ['" + r.remap + "'],") +
         " lockstep_reply_topic: " + r.reply_topic + ", lockstep_reply_type: " + r.reply_type +
         ", lockstep_timeout_s: 20}}\n" + r.component +
         "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0}, inputs: {topics: [" +
         r.reply_topic + "]}}\n";
}

std::string solver_graph(int domain, const std::string& in, const std::string& out) {
  return lockstep_graph(domain, in, out,
                        {"/truth/objects", "ObjectEstimate", "/truth/objects:=/perception/objects", "/grasp/command",
                         "GraspCommand",
                         "  - {id: solver, plugin: grasp_solver_lp, params: {gripper_file: " VACGRASP_SOURCE_DIR
                         "/config/grippers/paper_two_cup.yaml},"
                         " inputs: {objects: /perception/objects}, outputs: {grasps: /grasp/command}}\n"});
}

TEST(ComponentGolden, GraspSolverReplayedFromASyntheticRecordingMatchesItsGoldenRun) {
  vgtest::TempDir dir;
  const std::string scene = dir.file("scene.mcap");
  const int frames = 3;
  // 1. Record the synthetic camera (cloud + ground-truth objects).
  record_synthetic_scene(221, scene, frames, true);
  {
    Reader reader(scene);
    ASSERT_EQ(reader.statistics()->message_count, 2u * frames);
  }
  // 2. Golden run and a second run of the solver alone, in lockstep.
  const std::string golden = dir.file("golden.mcap"), again = dir.file("again.mcap");
  run_graph(solver_graph(222, scene, golden), 60);
  run_graph(solver_graph(223, scene, again), 60);
  Reader reader(golden);
  ASSERT_EQ(reader.statistics()->message_count, static_cast<std::uint64_t>(frames)) << "one answer per replayed estimate";
  auto it = reader.messages();
  Message m;
  ASSERT_TRUE(it.next(m));
  vg::GraspCommand command;
  vacgrasp::deserialize_message(m.data, command);
  EXPECT_EQ(command.grasps().size(), 3u) << "one grasp per object of the demo scene";

  // 3. bag diff: identical up to timing fields.
  std::ostringstream out, err;
  const int rc = vacgrasp::cli::bag_command({"diff", golden, again, "--tolerance", "1e-9", "--ignore", "header.stamp,grasps.solve_ms"},
                                 out, err);
  EXPECT_EQ(rc, 0) << out.str() << err.str();
  EXPECT_NE(out.str().find("/grasp/command (vg::GraspCommand): 3 vs 3 messages, 0 differ -> same"), std::string::npos)
      << out.str();
  // And the diff does notice a change: compare with timing fields included.
  std::ostringstream out2, err2;
  EXPECT_EQ(vacgrasp::cli::bag_command({"diff", golden, again, "--ignore", "header.stamp"}, out2, err2), 1) << out2.str();
  EXPECT_NE(out2.str().find("solve_ms"), std::string::npos) << out2.str();
}

// The same for perception: recorded synthetic clouds replayed in lockstep into
// the perception component, its ObjectEstimates recorded and diffed.
std::string perception_graph(int domain, const std::string& in, const std::string& out) {
  return lockstep_graph(domain, in, out,
                        {"/camera/cloud", "PointCloud", "", "/perception/objects", "ObjectEstimate",
                         "  - {id: perception, plugin: perception, params: {object_estimator: {cell_file: " VACGRASP_SOURCE_DIR
                         "/config/cells/default.yaml}}, inputs: {cloud: /camera/cloud}, outputs: {objects: /perception/objects}}\n"});
}

TEST(ComponentGolden, PerceptionReplayedFromASyntheticRecordingMatchesItsGoldenRun) {
  vgtest::TempDir dir;
  const std::string scene = dir.file("scene.mcap");
  const int frames = 3;
  record_synthetic_scene(224, scene, frames, false);
  {
    Reader reader(scene);
    ASSERT_EQ(reader.statistics()->message_count, static_cast<std::uint64_t>(frames));
  }
  const std::string golden = dir.file("golden.mcap"), again = dir.file("again.mcap");
  run_graph(perception_graph(225, scene, golden), 60);
  run_graph(perception_graph(226, scene, again), 60);
  Reader reader(golden);
  ASSERT_EQ(reader.statistics()->message_count, static_cast<std::uint64_t>(frames)) << "one estimate per replayed cloud";
  auto it = reader.messages();
  Message m;
  while (it.next(m)) {
    vg::ObjectEstimate estimate;
    vacgrasp::deserialize_message(m.data, estimate);
    EXPECT_TRUE(estimate.table_found()) << estimate.status();
    EXPECT_EQ(estimate.objects().size(), 3u) << "the demo scene has three objects";
  }
  std::ostringstream out, err;
  const int rc = vacgrasp::cli::bag_command(
      {"diff", golden, again, "--tolerance", "1e-9", "--ignore", "header.stamp,header.source_stamp,perception_ms"}, out,
      err);
  EXPECT_EQ(rc, 0) << out.str() << err.str();
  EXPECT_NE(out.str().find("/perception/objects (vg::ObjectEstimate): 3 vs 3 messages, 0 differ -> same"),
            std::string::npos)
      << out.str();
}

}  // namespace
