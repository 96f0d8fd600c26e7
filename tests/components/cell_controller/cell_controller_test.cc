// cell_controller on the test harness: its ports carry the pick cycle's
// events and actions (the cycle itself: tests/libs/cell), its own trigger
// source stops the process after max_jobs. The whole loop with the real
// components: tests/integration/cell_closed_loop_test.cc.
#include <gtest/gtest.h>

#include <vacgrasp/testing/harness.hpp>

using vacgrasp::testing::ComponentHarness;

namespace {

std::int64_t ns(const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); }

vg::Time at(std::int64_t n) { return vacgrasp::Context::to_time(n); }

std::vector<vg::CellState> states(const std::vector<vg::CellStatus>& s) {
  std::vector<vg::CellState> out;
  for (const auto& x : s) out.push_back(x.state());
  return out;
}

}  // namespace

TEST(CellControllerComponent, ItsPortsCarryAWholePickFromTriggerToRelease) {
  ComponentHarness h("cell_controller", "{status_period_s: 0, lift_time_s: 0.2, gripper_file: " +
                                            std::string(VACGRASP_SOURCE_DIR) + "/config/grippers/paper_two_cup.yaml}");
  h.start();
  vg::CellTrigger trigger;
  trigger.request_id(77);
  h.push("trigger", trigger);
  ASSERT_EQ(h.outputs<vg::CellTrigger>("camera_trigger").size(), 1u);
  EXPECT_EQ(h.outputs<vg::CellStatus>("status").back().state(), vg::CELL_WAIT_FRAME);

  h.advance(0.1);
  vg::PointCloud cloud;
  const std::int64_t frame = h.now_ns();
  cloud.header().stamp(at(frame));
  h.push("cloud", cloud);
  EXPECT_EQ(h.outputs<vg::CellStatus>("status").back().state(), vg::CELL_WAIT_PLAN);
  EXPECT_EQ(ns(h.outputs<vg::CellStatus>("status").back().header().source_stamp()), frame);

  // A second trigger now is rejected, with its request id.
  trigger.request_id(78);
  h.push("trigger", trigger);
  EXPECT_EQ(h.outputs<vg::CellStatus>("status").back().code(), vg::CELL_CODE_TRIGGER_REJECTED);
  EXPECT_EQ(h.outputs<vg::CellStatus>("status").back().request_id(), 78u);

  vg::ObjectEstimate estimate;
  estimate.header().source_stamp(at(frame));
  estimate.table_found(true);
  estimate.objects().resize(1);
  h.push("objects", estimate);
  vg::GraspCommand grasps;
  grasps.header().source_stamp(at(frame));
  grasps.header().seq(5);
  vg::Grasp g;
  g.feasible(true);
  g.has_vacuum_level(true);
  g.vacuum_level().name("I");
  g.vacuum_level().pressure_bar(0.6);
  g.vacuum_level().force_n(4.0);
  grasps.grasps().push_back(g);
  h.push("grasps", grasps);
  auto commands = h.outputs<vg::GripperCommand>("gripper_command");
  ASSERT_EQ(commands.size(), 1u);
  EXPECT_EQ(commands[0].action(), vg::GRIPPER_GRIP);
  EXPECT_EQ(commands[0].level_name(), "I");

  vg::VacuumStatus status;
  status.state(vg::GRIPPER_HOLDING);
  status.part_present(true);
  status.seal_ok({true, true});
  h.advance(0.1);
  status.header().stamp(at(h.now_ns()));
  h.push("gripper_status", status);
  h.advance(0.05);
  status.header().stamp(at(h.now_ns()));
  h.push("gripper_status", status);
  h.advance(0.3);  // lift_time_s passes: the tick releases
  status.state(vg::GRIPPER_RELEASED);
  status.part_present(false);
  status.header().stamp(at(h.now_ns()));
  h.push("gripper_status", status);
  commands = h.outputs<vg::GripperCommand>("gripper_command");
  ASSERT_EQ(commands.size(), 3u);
  EXPECT_EQ(commands[1].action(), vg::GRIPPER_LIFT);
  EXPECT_EQ(commands[2].action(), vg::GRIPPER_RELEASE);
  const auto all = h.outputs<vg::CellStatus>("status");
  EXPECT_EQ(all.back().state(), vg::CELL_DONE);
  EXPECT_EQ(all.back().grasp_seq(), 5u);
  EXPECT_EQ(all.back().request_id(), 77u);
  EXPECT_NE(h.log_text().find("sealed, held, placed"), std::string::npos) << h.log_text();
}

TEST(CellControllerComponent, ItsOwnTriggerSourceStopsTheProcessAfterMaxJobs) {
  ComponentHarness h("cell_controller", "{trigger_period_s: 1, max_jobs: 1, frame_timeout_s: 0.5, status_period_s: 0}");
  h.start();
  h.advance(2.0);  // a trigger at start, no camera: CAMERA_SILENT after 0.5 s; no second job
  const auto s = h.outputs<vg::CellStatus>("status");
  ASSERT_FALSE(s.empty());
  EXPECT_EQ(s.back().state(), vg::CELL_FAILED);
  EXPECT_EQ(s.back().code(), vg::CELL_CODE_CAMERA_SILENT);
  ASSERT_TRUE(h.shutdown_requested().has_value());
  EXPECT_NE(h.shutdown_requested()->find("1 job(s) done"), std::string::npos);
  EXPECT_EQ(states(s), (std::vector<vg::CellState>{vg::CELL_WAIT_FRAME, vg::CELL_FAILED}));
}

TEST(CellControllerComponent, AnOutOfRangeParameterIsAConfigurationError) {
  EXPECT_THROW(ComponentHarness("cell_controller", "{max_attempts: 0}"), vacgrasp::ConfigError);
  EXPECT_THROW(ComponentHarness("cell_controller", "{mode: dance}"), vacgrasp::ConfigError);
}
