// The pick cycle state machine (libs/cell): every transition, retries,
// timeouts, a silent camera, perception or gripper, triggers while busy, reset.
#include <gtest/gtest.h>

#include <vacgrasp/cell/pick_cycle.hpp>

#include <functional>
#include <string>
#include <vector>

namespace vc = vacgrasp::cell;

namespace {

constexpr std::int64_t kS = 1000000000;
constexpr std::int64_t kT0 = 1000 * kS;  // any epoch

vg::Time t(std::int64_t ns) {
  vg::Time out;
  out.sec(static_cast<std::int32_t>(ns / kS));
  out.nanosec(static_cast<std::uint32_t>(ns % kS));
  return out;
}
std::int64_t ns(const vg::Time& x) { return static_cast<std::int64_t>(x.sec()) * kS + x.nanosec(); }

vg::VacuumLevel level(const std::string& name, double bar, double force) {
  vg::VacuumLevel l;
  l.name(name);
  l.pressure_bar(bar);
  l.force_n(force);
  return l;
}

vc::CycleConfig config(int max_attempts = 3) {
  vc::CycleConfig c;
  c.max_attempts = max_attempts;
  c.status_period_s = 0;  // the periodic status has its own test
  c.vacuum_levels = {level("III", 1.4, 11), level("I", 0.6, 4), level("II", 0.8, 8)};  // any order
  return c;
}

vg::CellTrigger trigger(std::uint32_t request, vg::CellCommand command = vg::CELL_CMD_TRIGGER) {
  vg::CellTrigger tr;
  tr.command(command);
  tr.request_id(request);
  return tr;
}

vg::ObjectEstimate estimate(std::int64_t frame_ns, int objects, bool table = true, const std::string& status = "") {
  vg::ObjectEstimate e;
  e.header().source_stamp(t(frame_ns));
  e.table_found(table);
  e.status(status);
  for (int i = 0; i < objects; ++i) {
    vg::EstimatedObject o;
    o.id(static_cast<std::uint32_t>(i));
    e.objects().push_back(o);
  }
  return e;
}

vg::Grasp grasp(std::uint32_t object, std::uint32_t rank, bool feasible, const std::string& level_name = "I") {
  vg::Grasp g;
  g.object_id(object);
  g.rank(rank);
  g.feasible(feasible);
  g.reason(feasible ? "" : "no vacuum level is strong enough: F_v,min 12.3 N > 11 N");
  g.has_vacuum_level(feasible);
  if (level_name == "I") g.vacuum_level(level("I", 0.6, 4));
  if (level_name == "II") g.vacuum_level(level("II", 0.8, 8));
  if (level_name == "III") g.vacuum_level(level("III", 1.4, 11));
  g.tcp_in_rcs().position().x(0.5 + object);
  g.cup_centers_rcs()[0].x(0.48 + object);
  g.cup_centers_rcs()[1].x(0.52 + object);
  return g;
}

vg::GraspCommand grasps(std::int64_t frame_ns, std::vector<vg::Grasp> list, std::uint64_t seq = 7) {
  vg::GraspCommand c;
  c.header().source_stamp(t(frame_ns));
  c.header().seq(seq);
  c.grasps(std::move(list));
  return c;
}

vg::VacuumStatus gripper(std::int64_t stamp_ns, vg::GripperState state, bool part, std::uint32_t fault = 0,
                         const std::string& fault_text = "") {
  vg::VacuumStatus s;
  s.header().stamp(t(stamp_ns));
  s.state(state);
  s.part_present(part);
  s.seal_ok({part, part});
  s.cup_pressure_bar({part ? 0.6 : 0.1, part ? 0.6 : 0.1});
  s.fault_code(fault);
  s.fault_text(fault_text);
  return s;
}

std::vector<vg::CellState> states(const vc::Actions& a) {
  std::vector<vg::CellState> out;
  for (const auto& s : a.status) out.push_back(s.state());
  return out;
}

// Drives a cycle to GRASPING of its first candidate; returns the frame stamp.
struct Driver {
  vc::PickCycle cycle;
  std::int64_t now = kT0;
  explicit Driver(vc::CycleConfig c) : cycle(std::move(c)) {}
  vc::Actions at(std::int64_t dt_ns, const std::function<vc::Actions(std::int64_t)>& event) {
    now += dt_ns;
    return event(now);
  }
  std::int64_t to_grasping(std::vector<vg::Grasp> list, int objects = 2) {
    cycle.on_trigger(trigger(42), now);
    const std::int64_t frame = now + kS / 10;
    now = frame + kS / 100;
    cycle.on_frame(frame, now);
    cycle.on_estimate(estimate(frame, objects), now);
    cycle.on_grasps(grasps(frame, std::move(list)), now);
    return frame;
  }
};

}  // namespace

TEST(PickCycle, AFullPickPublishesEveryTransitionAndCommandsGripAndLiftAndRelease) {
  Driver d(config());
  vc::Actions a = d.cycle.on_trigger(trigger(42), d.now);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_WAIT_FRAME});
  EXPECT_EQ(a.status[0].job_id(), 1u);
  EXPECT_EQ(a.status[0].request_id(), 42u);
  ASSERT_EQ(a.camera.size(), 1u);  // for a triggered camera
  EXPECT_EQ(a.camera[0].request_id(), 42u);
  EXPECT_EQ(ns(a.camera[0].header().stamp()), d.now);

  // A frame stamped before (or at) the trigger is stale: never planned on.
  EXPECT_TRUE(d.cycle.on_frame(d.now - kS / 10, d.now + 1).empty());
  EXPECT_TRUE(d.cycle.on_frame(d.now, d.now + 1).empty());
  EXPECT_TRUE(d.cycle.on_estimate(estimate(d.now - kS / 10, 2), d.now + 1).empty());
  EXPECT_EQ(d.cycle.state(), vg::CELL_WAIT_FRAME);

  const std::int64_t frame = d.now + kS / 5;
  a = d.cycle.on_frame(frame, frame + 1000);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_WAIT_PLAN});
  EXPECT_EQ(ns(a.status[0].frame_stamp()), frame);
  EXPECT_EQ(ns(a.status[0].header().source_stamp()), frame);

  d.now = frame + kS / 2;
  EXPECT_TRUE(d.cycle.on_estimate(estimate(frame, 2), d.now).empty());  // grasps still missing
  a = d.cycle.on_grasps(grasps(frame, {grasp(1, 0, true, "II"), grasp(0, 1, false)}, 9), d.now);
  ASSERT_EQ(states(a), (std::vector<vg::CellState>{vg::CELL_PLANNED, vg::CELL_GRASPING}));
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_OK);
  EXPECT_EQ(a.status[0].object_count(), 2u);
  EXPECT_EQ(a.status[0].grasp_seq(), 9u);
  EXPECT_EQ(a.status[1].attempt(), 1u);
  EXPECT_EQ(a.status[1].object_id(), 1u);
  ASSERT_EQ(a.gripper.size(), 1u);
  const vg::GripperCommand& grip = a.gripper[0];
  EXPECT_EQ(grip.action(), vg::GRIPPER_GRIP);
  EXPECT_EQ(grip.job_id(), 1u);
  EXPECT_EQ(grip.attempt(), 1u);
  EXPECT_EQ(grip.object_id(), 1u);
  EXPECT_EQ(grip.level_name(), "II");
  EXPECT_DOUBLE_EQ(grip.pressure_bar(), 0.8);
  EXPECT_DOUBLE_EQ(grip.tcp_in_rcs().position().x(), 1.5);
  EXPECT_DOUBLE_EQ(grip.cup_centers_rcs()[1].x(), 1.52);

  d.now += kS / 10;
  EXPECT_TRUE(d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_EVACUATING, false), d.now).empty());
  d.now += kS / 10;
  a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_LIFTING});
  ASSERT_EQ(a.gripper.size(), 1u);
  EXPECT_EQ(a.gripper[0].action(), vg::GRIPPER_LIFT);
  EXPECT_DOUBLE_EQ(a.gripper[0].lift_acceleration_mps2(), 2.0);

  d.now += kS / 20;
  EXPECT_TRUE(d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now).empty());  // lift under way
  d.now += kS / 2;
  a = d.cycle.tick(d.now);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_PLACING});
  ASSERT_EQ(a.gripper.size(), 1u);
  EXPECT_EQ(a.gripper[0].action(), vg::GRIPPER_RELEASE);

  d.now += kS / 10;
  a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_RELEASED, false), d.now);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_DONE});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_OK);
  EXPECT_EQ(a.status[0].picks_ok(), 1u);
  EXPECT_EQ(a.status[0].picks_failed(), 0u);
  EXPECT_TRUE(a.gripper.empty());
  EXPECT_FALSE(d.cycle.busy());
  const auto attempts = d.cycle.take_attempts();
  ASSERT_EQ(attempts.size(), 1u);
  EXPECT_EQ(attempts[0].code, vg::CELL_CODE_OK);

  // Ready for the next job.
  a = d.cycle.on_trigger(trigger(43), d.now + 1);
  EXPECT_EQ(a.status[0].job_id(), 2u);
  EXPECT_EQ(a.status[0].attempt(), 0u);
  EXPECT_EQ(ns(a.status[0].frame_stamp()), 0);
}

TEST(PickCycle, ATriggerWhileBusyIsRejectedWithItsRequestIdAndTheJobGoesOn) {
  Driver d(config());
  d.cycle.on_trigger(trigger(5), d.now);
  const vc::Actions a = d.cycle.on_trigger(trigger(6), d.now + 1000);
  ASSERT_EQ(a.status.size(), 1u);
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_TRIGGER_REJECTED);
  EXPECT_EQ(a.status[0].request_id(), 6u);
  EXPECT_EQ(a.status[0].state(), vg::CELL_WAIT_FRAME);
  EXPECT_EQ(a.status[0].job_id(), 1u);
  EXPECT_TRUE(a.camera.empty());
  EXPECT_TRUE(a.gripper.empty());
  EXPECT_EQ(d.cycle.status().request_id(), 5u);
  EXPECT_EQ(d.cycle.status().code(), vg::CELL_CODE_OK);
  EXPECT_EQ(d.cycle.state(), vg::CELL_WAIT_FRAME);
}

TEST(PickCycle, AResetAbortsTheRunningJobAndVentsTheGripper) {
  Driver d(config());
  d.to_grasping({grasp(0, 0, true)});
  ASSERT_EQ(d.cycle.state(), vg::CELL_GRASPING);
  const vc::Actions a = d.cycle.on_trigger(trigger(99, vg::CELL_CMD_RESET), d.now + 1000);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_ABORTED);
  EXPECT_EQ(a.status[0].picks_failed(), 1u);
  ASSERT_EQ(a.gripper.size(), 1u);
  EXPECT_EQ(a.gripper[0].action(), vg::GRIPPER_RELEASE);
  // A reset when nothing runs goes to IDLE.
  const vc::Actions b = d.cycle.on_trigger(trigger(100, vg::CELL_CMD_RESET), d.now + 2000);
  ASSERT_EQ(states(b), std::vector<vg::CellState>{vg::CELL_IDLE});
  EXPECT_TRUE(b.gripper.empty());
}

TEST(PickCycle, VisionModeEndsRightAfterPlannedWithTheVisionCode) {
  struct Case {
    vg::ObjectEstimate est;
    std::vector<vg::Grasp> list;
    std::int32_t code;
    vg::CellState end;
  };
  const std::int64_t f = kT0 + kS;
  const std::vector<Case> cases = {
      {estimate(f, 1), {grasp(0, 0, true)}, vg::CELL_CODE_OK, vg::CELL_DONE},
      {estimate(f, 0), {}, vg::CELL_CODE_NO_OBJECT, vg::CELL_FAILED},
      {estimate(f, 1), {grasp(0, 0, false)}, vg::CELL_CODE_NO_FEASIBLE_GRASP, vg::CELL_FAILED},
      {estimate(f, 0, false, "no table plane found"), {}, vg::CELL_CODE_NO_TABLE, vg::CELL_FAILED},
  };
  for (const Case& c : cases) {
    vc::CycleConfig cfg = config();
    cfg.mode = vc::Mode::kVision;
    vc::PickCycle cycle(cfg);
    cycle.on_trigger(trigger(1), kT0);
    cycle.on_frame(f, f);
    cycle.on_estimate(c.est, f + 1);
    const vc::Actions a = cycle.on_grasps(grasps(f, c.list), f + 2);
    ASSERT_EQ(states(a), (std::vector<vg::CellState>{vg::CELL_PLANNED, c.end})) << c.code;
    EXPECT_EQ(a.status[0].code(), c.code);
    EXPECT_EQ(a.status[1].code(), c.code);
    EXPECT_TRUE(a.gripper.empty());  // vision only: the gripper is never commanded
    if (c.code == vg::CELL_CODE_NO_FEASIBLE_GRASP) {
      EXPECT_NE(a.status[0].text().find("strong enough"), std::string::npos) << a.status[0].text();
    }
  }
}

TEST(PickCycle, PickModeFailsAJobWithoutAFeasibleGraspWithCodeTwoAndItsReason) {
  Driver d(config());
  d.to_grasping({grasp(0, 0, false)}, 1);
  EXPECT_EQ(d.cycle.state(), vg::CELL_FAILED);
  EXPECT_EQ(d.cycle.status().code(), vg::CELL_CODE_NO_FEASIBLE_GRASP);
  EXPECT_NE(d.cycle.status().text().find("12.3 N"), std::string::npos);
}

TEST(PickCycle, ANoFeasibleGraspTextNamesEveryRefusedObjectInRankOrder) {
  Driver d(config());
  vg::Grasp heavy = grasp(7, 0, false);
  heavy.reason("needs 35 N per cup");
  vg::Grasp tilted = grasp(3, 1, false);
  tilted.reason("no seal on the measured surface");
  d.to_grasping({tilted, heavy}, 2);  // listed out of rank order on purpose
  EXPECT_EQ(d.cycle.status().code(), vg::CELL_CODE_NO_FEASIBLE_GRASP);
  const std::string text = d.cycle.status().text();
  const auto first = text.find("object 7: needs 35 N per cup");
  const auto second = text.find("object 3: no seal on the measured surface");
  ASSERT_NE(first, std::string::npos) << text;
  ASSERT_NE(second, std::string::npos) << text;
  EXPECT_LT(first, second) << text;
}

TEST(PickCycle, ACameraThatNeverSendsAFrameAfterTheTriggerEndsTheJobCameraSilent) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  EXPECT_TRUE(cycle.tick(kT0 + 2 * kS).empty());
  cycle.on_frame(kT0 - kS, kT0 + 2 * kS);  // stale: does not count
  const vc::Actions a = cycle.tick(kT0 + 3 * kS);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_CAMERA_SILENT);
}

TEST(PickCycle, NoEstimateOrAMalformedCloudEndsTheJobWithAPerceptionError) {
  {
    vc::PickCycle cycle(config());
    cycle.on_trigger(trigger(1), kT0);
    cycle.on_frame(kT0 + 1, kT0 + 1);
    EXPECT_TRUE(cycle.tick(kT0 + 9 * kS).empty());
    const vc::Actions a = cycle.tick(kT0 + 11 * kS);
    ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
    EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_PERCEPTION_ERROR);
    EXPECT_NE(a.status[0].text().find("ObjectEstimate"), std::string::npos);
  }
  {
    vc::PickCycle cycle(config());
    cycle.on_trigger(trigger(1), kT0);
    cycle.on_frame(kT0 + 1, kT0 + 1);
    cycle.on_estimate(estimate(kT0 + 1, 0, false, "malformed cloud: 5 floats for 2 x 2 points"), kT0 + 2);
    const vc::Actions a = cycle.on_grasps(grasps(kT0 + 1, {}), kT0 + 3);
    ASSERT_EQ(states(a).back(), vg::CELL_FAILED);
    EXPECT_EQ(a.status.back().code(), vg::CELL_CODE_PERCEPTION_ERROR);
  }
}

TEST(PickCycle, AnEstimateOfALaterFrameIsTakenWhenPerceptionSkippedTheJobsFrame) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  cycle.on_frame(kT0 + 100, kT0 + 100);
  cycle.on_estimate(estimate(kT0 + 300, 1), kT0 + 400);
  const vc::Actions a = cycle.on_grasps(grasps(kT0 + 300, {grasp(0, 0, true)}), kT0 + 500);
  ASSERT_FALSE(a.status.empty());
  EXPECT_EQ(a.status[0].state(), vg::CELL_PLANNED);
  EXPECT_EQ(ns(a.status[0].frame_stamp()), kT0 + 300);
}

// The solver gives up a frame when a newer estimate comes first (supersede, or its input queue
// `latest`): the job must plan on the newer frame's grasps, not wait plan_timeout_s for the skipped one.
TEST(PickCycle, GraspsOfALaterEstimateAreTakenWhenTheSolverSkippedTheFirstEstimate) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  cycle.on_frame(kT0 + 100, kT0 + 100);
  EXPECT_TRUE(states(cycle.on_estimate(estimate(kT0 + 100, 1), kT0 + 200)).empty());
  EXPECT_TRUE(states(cycle.on_estimate(estimate(kT0 + 300, 2), kT0 + 400)).empty());
  const vc::Actions a = cycle.on_grasps(grasps(kT0 + 300, {grasp(0, 0, true), grasp(1, 1, true)}), kT0 + 500);
  ASSERT_FALSE(a.status.empty());
  EXPECT_EQ(a.status[0].state(), vg::CELL_PLANNED);
  EXPECT_EQ(ns(a.status[0].frame_stamp()), kT0 + 300);
  EXPECT_EQ(a.status[0].object_count(), 2u);  // the later frame's estimate, not the first one's
}

// A solver slower than the camera answers each frame after several newer estimates have come:
// holding only the newest estimate would never match; the first answered frame is planned.
TEST(PickCycle, ASolverSlowerThanTheCameraIsMatchedToTheFrameItAnswered) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  cycle.on_frame(kT0 + 100, kT0 + 100);
  for (int frame = 1; frame <= 5; ++frame)
    EXPECT_TRUE(states(cycle.on_estimate(estimate(kT0 + frame * 100, frame), kT0 + frame * 100 + 10)).empty());
  const vc::Actions a = cycle.on_grasps(grasps(kT0 + 200, {grasp(0, 0, true)}), kT0 + 600);
  ASSERT_FALSE(a.status.empty());
  EXPECT_EQ(a.status[0].state(), vg::CELL_PLANNED);
  EXPECT_EQ(ns(a.status[0].frame_stamp()), kT0 + 200);
  EXPECT_EQ(a.status[0].object_count(), 2u);
  // The job's frame is fixed once planned: a later frame's grasps change nothing.
  EXPECT_TRUE(cycle.on_grasps(grasps(kT0 + 500, {grasp(0, 0, true)}), kT0 + 700).empty());
}

// Grasps may arrive before their estimate (two topics, no order between them).
TEST(PickCycle, GraspsArrivingBeforeTheirEstimateArePlannedWhenTheEstimateComes) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  cycle.on_frame(kT0 + 100, kT0 + 100);
  EXPECT_TRUE(cycle.on_grasps(grasps(kT0 + 100, {grasp(0, 0, true)}), kT0 + 200).empty());
  const vc::Actions a = cycle.on_estimate(estimate(kT0 + 100, 1), kT0 + 300);
  ASSERT_FALSE(a.status.empty());
  EXPECT_EQ(a.status[0].state(), vg::CELL_PLANNED);
}

TEST(PickCycle, AnEstimateWithoutAnyGraspsEndsThePlanTimeoutNamingTheMissingGraspCommand) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  cycle.on_estimate(estimate(kT0 + 100, 1), kT0 + 200);
  cycle.on_estimate(estimate(kT0 + 300, 1), kT0 + 400);
  const vc::Actions a = cycle.tick(kT0 + 11 * kS);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_PERCEPTION_ERROR);
  EXPECT_NE(a.status[0].text().find("no GraspCommand for any of the 2 frame(s)"), std::string::npos)
      << a.status[0].text();
}

TEST(PickCycle, AnEstimateWithoutACameraFrameSeenTakesItsFrame) {
  vc::PickCycle cycle(config());
  cycle.on_trigger(trigger(1), kT0);
  const vc::Actions a = cycle.on_estimate(estimate(kT0 + 200, 1), kT0 + 400);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_WAIT_PLAN});
  EXPECT_EQ(ns(a.status[0].frame_stamp()), kT0 + 200);
}

TEST(PickCycle, AGripperThatNeverAnswersEndsTheJobGripperSilentAndVents) {
  Driver d(config());
  d.to_grasping({grasp(0, 0, true)});
  // A status from before the command does not count as an answer.
  EXPECT_TRUE(d.cycle.on_gripper(gripper(d.now - 1, vg::GRIPPER_HOLDING, true), d.now + 10).empty());
  EXPECT_TRUE(d.cycle.tick(d.now + kS * 9 / 10).empty());
  const vc::Actions a = d.cycle.tick(d.now + kS);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_GRIPPER_SILENT);
  ASSERT_EQ(a.gripper.size(), 1u);
  EXPECT_EQ(a.gripper[0].action(), vg::GRIPPER_RELEASE);
}

TEST(PickCycle, AGripperSilentAfterTheLiftEndsTheJobGripperSilent) {
  Driver d(config());
  d.to_grasping({grasp(0, 0, true)});
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now);
  ASSERT_EQ(d.cycle.state(), vg::CELL_LIFTING);
  // lift_time_s passes, but no status confirmed the part after the LIFT.
  const vc::Actions a = d.cycle.tick(d.now + kS);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_GRIPPER_SILENT);
}

TEST(PickCycle, RetriesGoToTheNextGraspThenOneLevelStrongerAndReportEveryAttempt) {
  Driver d(config(5));
  d.to_grasping({grasp(0, 0, true, "I"), grasp(1, 1, true, "II"), grasp(2, 2, false)});
  std::vector<std::pair<std::uint32_t, std::string>> tried;
  std::vector<std::int32_t> codes;
  auto grip_of = [&](const vc::Actions& a) {
    for (const auto& g : a.gripper)
      if (g.action() == vg::GRIPPER_GRIP) tried.emplace_back(g.object_id(), g.level_name());
  };
  auto codes_of = [&](const vc::Actions& a) {
    for (const auto& s : a.status)
      if (s.state() == vg::CELL_ATTEMPT_FAILED) codes.push_back(s.code());
  };
  tried.emplace_back(0, "I");  // attempt 1, commanded by to_grasping
  // 1: no seal (the simulator's evacuation timeout, fault 4).
  d.now += kS / 2;
  vc::Actions a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_FAULT, false, 4, "not holding after 1 s"), d.now);
  ASSERT_EQ(states(a), (std::vector<vg::CellState>{vg::CELL_ATTEMPT_FAILED, vg::CELL_GRASPING}));
  EXPECT_EQ(a.gripper.front().action(), vg::GRIPPER_RELEASE);  // vent first
  codes_of(a);
  grip_of(a);
  // 2: no seal within seal_timeout_s (the gripper evacuates forever).
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_EVACUATING, false), d.now);
  d.now += 2 * kS;
  a = d.cycle.tick(d.now);
  codes_of(a);
  grip_of(a);
  // 3: sealed, dropped during the lift.
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now);
  d.now += kS / 10;
  a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_FAULT, false, 5, "part dropped: force"), d.now);
  codes_of(a);
  grip_of(a);
  // 4: a gripper fault of another kind.
  d.now += kS / 10;
  a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_FAULT, false, 3, "level too weak"), d.now);
  codes_of(a);
  grip_of(a);
  // 5: the last allowed attempt fails too (the gripper answers, never seals).
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_EVACUATING, false), d.now);
  d.now += 2 * kS;
  a = d.cycle.tick(d.now);
  codes_of(a);
  EXPECT_EQ(tried, (std::vector<std::pair<std::uint32_t, std::string>>{
                       {0, "I"}, {1, "II"}, {0, "II"}, {1, "III"}, {0, "III"}}));
  EXPECT_EQ(codes, (std::vector<std::int32_t>{vg::CELL_CODE_NO_SEAL, vg::CELL_CODE_NO_SEAL, vg::CELL_CODE_DROPPED,
                                               vg::CELL_CODE_GRIPPER_FAULT, vg::CELL_CODE_NO_SEAL}));
  EXPECT_EQ(d.cycle.state(), vg::CELL_FAILED);
  EXPECT_EQ(d.cycle.status().code(), vg::CELL_CODE_RETRIES_EXHAUSTED);
  EXPECT_EQ(d.cycle.status().attempt(), 5u);
  EXPECT_EQ(d.cycle.take_attempts().size(), 5u);
}

TEST(PickCycle, RetriesTakeTheOtherObjectsOfTheCompleteCommandThatFollowsAnEarlyOne) {
  // A solver with plan_first_n: 1 publishes the next pick first (object 0 alone), then the complete
  // command of the same frame while the gripper works on the first attempt.
  Driver d(config(3));
  const std::int64_t frame = d.to_grasping({grasp(0, 0, true, "I")}, 3);
  d.now += kS / 20;
  vc::Actions a = d.cycle.on_grasps(
      grasps(frame, {grasp(0, 0, true, "I"), grasp(1, 1, true, "II"), grasp(2, 2, true, "I")}, 8), d.now);
  EXPECT_TRUE(a.status.empty() && a.gripper.empty()) << "the running attempt goes on unchanged";
  EXPECT_EQ(d.cycle.status().grasp_seq(), 8u);
  std::vector<std::pair<std::uint32_t, std::string>> tried{{0, "I"}};
  for (int k = 0; k < 2; ++k) {
    d.now += kS / 2;
    a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_FAULT, false, 4, "not holding after 1 s"), d.now);
    for (const auto& g : a.gripper)
      if (g.action() == vg::GRIPPER_GRIP) tried.emplace_back(g.object_id(), g.level_name());
  }
  // The next objects at their planned levels, not object 0 one level stronger.
  EXPECT_EQ(tried, (std::vector<std::pair<std::uint32_t, std::string>>{{0, "I"}, {1, "II"}, {2, "I"}}));
}

TEST(PickCycle, ACommandOfAnotherFrameOrNoLongerDoesNotReplaceTheJobsGrasps) {
  Driver d(config(3));
  const std::int64_t frame = d.to_grasping({grasp(0, 0, true, "I")}, 2);
  d.cycle.on_grasps(grasps(frame + kS / 30, {grasp(0, 0, true, "II"), grasp(1, 1, true, "I")}, 9), d.now);
  d.cycle.on_grasps(grasps(frame, {grasp(5, 0, true, "III")}, 10), d.now);  // same frame, not longer
  EXPECT_EQ(d.cycle.status().grasp_seq(), 7u);
  d.now += kS / 2;
  const vc::Actions a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_FAULT, false, 4, "not holding"), d.now);
  ASSERT_FALSE(a.gripper.empty());
  EXPECT_EQ(a.gripper.back().object_id(), 0u);
  EXPECT_EQ(a.gripper.back().level_name(), "II");  // the job's only grasp, one level stronger
}

TEST(PickCycle, ADropThenASuccessfulRetryEndsDoneAtAttemptTwo) {
  Driver d(config(3));
  d.to_grasping({grasp(0, 0, true, "I")}, 1);
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now);
  d.now += kS / 10;
  vc::Actions a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, false), d.now);  // part gone
  ASSERT_EQ(states(a), (std::vector<vg::CellState>{vg::CELL_ATTEMPT_FAILED, vg::CELL_GRASPING}));
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_DROPPED);
  EXPECT_EQ(a.gripper.back().level_name(), "II");  // the only grasp, one level stronger
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now);
  d.now += kS / 10;
  d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_HOLDING, true), d.now);
  d.now += kS;
  d.cycle.tick(d.now);
  d.now += kS / 10;
  a = d.cycle.on_gripper(gripper(d.now, vg::GRIPPER_IDLE, false), d.now);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_DONE});
  EXPECT_EQ(a.status[0].attempt(), 2u);
}

TEST(PickCycle, OneAllowedAttemptEndsTheJobWithThatAttemptsCode) {
  Driver d(config(1));
  d.to_grasping({grasp(0, 0, true), grasp(1, 1, true)});
  d.now += 2 * kS;
  d.cycle.on_gripper(gripper(d.now - kS, vg::GRIPPER_EVACUATING, false), d.now - kS);
  d.cycle.tick(d.now);
  EXPECT_EQ(d.cycle.state(), vg::CELL_FAILED);
  EXPECT_EQ(d.cycle.status().code(), vg::CELL_CODE_NO_SEAL);
}

TEST(PickCycle, AJobThatTakesTooLongEndsJobTimeout) {
  vc::CycleConfig cfg = config();
  cfg.job_timeout_s = 2.0;
  cfg.frame_timeout_s = 5.0;
  vc::PickCycle cycle(cfg);
  cycle.on_trigger(trigger(1), kT0);
  const vc::Actions a = cycle.tick(kT0 + 2 * kS);
  ASSERT_EQ(states(a), std::vector<vg::CellState>{vg::CELL_FAILED});
  EXPECT_EQ(a.status[0].code(), vg::CELL_CODE_JOB_TIMEOUT);
}

TEST(PickCycle, TheCurrentStatusIsRepublishedEveryStatusPeriod) {
  vc::CycleConfig cfg = config();
  cfg.status_period_s = 1.0;
  vc::PickCycle cycle(cfg);
  EXPECT_EQ(cycle.tick(kT0).status.size(), 1u);  // first tick: never published yet
  EXPECT_TRUE(cycle.tick(kT0 + kS / 2).empty());
  const vc::Actions a = cycle.tick(kT0 + kS * 3 / 2);
  ASSERT_EQ(a.status.size(), 1u);
  EXPECT_EQ(a.status[0].state(), vg::CELL_IDLE);
  EXPECT_EQ(ns(a.status[0].header().stamp()), kT0 + kS * 3 / 2);
  EXPECT_GT(a.status[0].header().seq(), 0u);
}

TEST(PickCycle, AnOutOfRangeSettingIsRefusedNamingTheField) {
  vc::CycleConfig cfg = config();
  cfg.max_attempts = 0;
  try {
    vc::PickCycle cycle(cfg);
    FAIL() << "accepted max_attempts 0";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("max_attempts: expected >= 1, got 0"), std::string::npos) << e.what();
  }
  cfg = config();
  cfg.seal_timeout_s = -1;
  EXPECT_THROW(vc::PickCycle{cfg}, std::invalid_argument);
}
