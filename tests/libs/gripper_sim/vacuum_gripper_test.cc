// The simulated vacuum gripper model (libs/gripper_sim): physics, state
// machine, faults and parameters. Pure model: time is the dt given to step().
#include <gtest/gtest.h>

#include <vacgrasp/gripper_sim/vacuum_gripper.hpp>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace gs = vacgrasp::gripper_sim;
using gs::GripperState;

namespace {

constexpr double kLevelIBar = 0.6;  // config/grippers/paper_two_cup.yaml, level I

gs::PickRequest level_one_pick(std::uint32_t object_id = 7) {
  gs::PickRequest r;
  r.object_id = object_id;
  r.feasible = true;
  r.has_vacuum_level = true;
  r.level_name = "I";
  r.level_pressure_bar = kLevelIBar;
  r.level_force_n = 4.0;
  r.required_force_n = 2.67;
  return r;
}

// A gripper that has just been commanded a level I pick.
gs::VacuumGripper picking(const gs::GripperParameters& p, std::uint32_t object_id = 7) {
  gs::VacuumGripper g(p);
  EXPECT_EQ(g.command(level_one_pick(object_id)), gs::VacuumGripper::Accepted::kStarted);
  return g;
}

// Steps in dt_s until `done` or `limit_s` of model time; returns the model time.
double run_until(gs::VacuumGripper& g, double dt_s, double limit_s, const std::function<bool()>& done) {
  while (!done() && g.time_s() < limit_s) g.step(dt_s);
  return g.time_s();
}

// Steps in dt_s while the gripper stays in `state` (10 s of model time at
// most); returns how long it stayed.
double time_in(gs::VacuumGripper& g, GripperState state, double dt_s) {
  const double from = g.time_s();
  run_until(g, dt_s, from + 10.0, [&] { return g.state() != state; });
  return g.time_s() - from;
}

std::string what_of(const gs::GripperParameters& p) {
  try {
    gs::validate(p);
  } catch (const gs::ParameterError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST(VacuumGripperModel, CupVacuumIsAtOneMinusInverseEOfTheLevelAfterOneTimeConstant) {
  gs::GripperParameters p;
  p.evacuation_time_constant_s = 0.15;
  gs::VacuumGripper g = picking(p);
  EXPECT_EQ(g.state(), GripperState::kEvacuating);
  EXPECT_EQ(g.cup_pressure_bar(0), 0.0);
  for (int i = 0; i < 150; ++i) g.step(0.001);
  const double expected = kLevelIBar * (1.0 - std::exp(-1.0));
  for (int cup = 0; cup < gs::kCupCount; ++cup) EXPECT_NEAR(g.cup_pressure_bar(cup), expected, 1e-9) << "cup " << cup;
  EXPECT_EQ(g.state(), GripperState::kEvacuating);  // 0.379 bar: far from 0.6
}

TEST(VacuumGripperModel, ResultDoesNotDependOnHowTimeIsCutIntoSteps) {
  gs::GripperParameters p;
  p.leak_rate_per_s = {0.0, 0.3};
  gs::VacuumGripper fine = picking(p), coarse = picking(p);
  for (int i = 0; i < 200; ++i) fine.step(0.0005);  // 0.1 s
  coarse.step(0.03);
  coarse.step(0.07);
  for (int cup = 0; cup < gs::kCupCount; ++cup)
    EXPECT_NEAR(fine.cup_pressure_bar(cup), coarse.cup_pressure_bar(cup), 1e-12) << "cup " << cup;
  EXPECT_LT(fine.cup_pressure_bar(1), fine.cup_pressure_bar(0));  // the leaking cup lags
}

TEST(VacuumGripperModel, HoldsWhenBothCupsAreWithinToleranceAfterTauTimesLogOfLevelOverTolerance) {
  gs::GripperParameters p;
  p.evacuation_time_constant_s = 0.1;
  p.holding_tolerance_bar = 0.02;
  gs::VacuumGripper g = picking(p);
  const double evacuation_s = time_in(g, GripperState::kEvacuating, 0.001);
  EXPECT_EQ(g.state(), GripperState::kHolding);
  // 0.6 (1 - e^(-t/tau)) >= 0.58  <=>  t >= tau ln(0.6 / 0.02) = 0.3401 s
  EXPECT_NEAR(evacuation_s, 0.1 * std::log(kLevelIBar / 0.02), 0.001 + 1e-9);
  const gs::GripperStatus s = g.status();
  EXPECT_TRUE(s.part_present);
  EXPECT_TRUE(s.seal_ok[0] && s.seal_ok[1]);
  EXPECT_EQ(s.commanded_level, "I");
  EXPECT_DOUBLE_EQ(s.commanded_pressure_bar, kLevelIBar);
  EXPECT_EQ(s.fault_code, gs::FaultCode::kNone);
  EXPECT_EQ(s.object_id, 7u);
}

TEST(VacuumGripperModel, ReleaseAfterHoldTimeReturnsToIdleOnceTheCupsAreBackAtAmbient) {
  gs::GripperParameters p;
  p.hold_time_s = 0.4;
  p.release_time_constant_s = 0.05;
  gs::VacuumGripper g = picking(p);
  const double dt = 0.001;
  time_in(g, GripperState::kEvacuating, dt);
  ASSERT_EQ(g.state(), GripperState::kHolding);
  EXPECT_NEAR(time_in(g, GripperState::kHolding, dt), p.hold_time_s, dt + 1e-9);
  ASSERT_EQ(g.state(), GripperState::kReleased);
  gs::GripperStatus s = g.status();
  EXPECT_FALSE(s.part_present);
  EXPECT_EQ(s.commanded_level, "");
  EXPECT_EQ(s.commanded_pressure_bar, 0.0);
  EXPECT_FALSE(s.seal_ok[0] || s.seal_ok[1]);
  const double p0 = g.cup_pressure_bar(0);
  const double release_s = time_in(g, GripperState::kReleased, dt);
  ASSERT_EQ(g.state(), GripperState::kIdle);
  // Blow-off: p0 e^(-t/tau_r) <= 0.02  <=>  t >= tau_r ln(p0 / 0.02)
  EXPECT_NEAR(release_s, p.release_time_constant_s * std::log(p0 / p.holding_tolerance_bar), dt + 1e-9);
  EXPECT_LE(g.cup_pressure_bar(0), p.holding_tolerance_bar);
  EXPECT_FALSE(g.busy());
  // And it picks again.
  EXPECT_EQ(g.command(level_one_pick(8)), gs::VacuumGripper::Accepted::kStarted);
  EXPECT_EQ(g.state(), GripperState::kEvacuating);
}

TEST(VacuumGripperModel, SmallLeakSettlesBelowTheLevelButStillHolds) {
  gs::GripperParameters p;
  p.evacuation_time_constant_s = 0.1;
  p.leak_rate_per_s = {0.2, 0.0};  // settles at 0.6 / 1.02 = 0.588 bar: within 0.02
  p.hold_time_s = 10.0;
  gs::VacuumGripper g = picking(p);
  for (int i = 0; i < 2000; ++i) g.step(0.001);
  EXPECT_EQ(g.state(), GripperState::kHolding);
  EXPECT_NEAR(g.cup_pressure_bar(0), kLevelIBar / (1.0 + 0.2 * 0.1), 1e-6);
  EXPECT_LT(g.cup_pressure_bar(0), kLevelIBar - 0.005);
  EXPECT_NEAR(g.cup_pressure_bar(1), kLevelIBar, 1e-6);
}

TEST(VacuumGripperModel, LeakingCupNeverHoldsAndFaultsAtTheTimeoutNamingTheCupAndPressures) {
  gs::GripperParameters p;
  p.evacuation_time_constant_s = 0.1;
  p.evacuation_timeout_s = 1.0;
  p.leak_rate_per_s = {0.0, 5.0};  // cup 1 settles at 0.6 / 1.5 = 0.4 bar
  gs::VacuumGripper g = picking(p);
  for (int i = 0; i < 99; ++i) {
    g.step(0.01);
    ASSERT_EQ(g.state(), GripperState::kEvacuating) << "at t = " << g.time_s();
  }
  g.step(0.01);  // t = 1.00 s
  ASSERT_EQ(g.state(), GripperState::kFault);
  const gs::GripperStatus s = g.status();
  EXPECT_EQ(s.fault_code, gs::FaultCode::kEvacuationTimeout);
  EXPECT_NE(s.fault_text.find("evacuation timeout"), std::string::npos) << s.fault_text;
  EXPECT_NE(s.fault_text.find("1.000 s"), std::string::npos) << s.fault_text;
  EXPECT_NE(s.fault_text.find("cup 1 at 0.400 bar,"), std::string::npos) << s.fault_text;
  EXPECT_NE(s.fault_text.find("commanded 0.600 bar"), std::string::npos) << s.fault_text;
  EXPECT_NE(s.fault_text.find("cup 0 at 0.600 bar (held)"), std::string::npos) << s.fault_text;
  EXPECT_FALSE(s.part_present);
  // The valve closes on a fault: the vacuum decays, the fault stays.
  for (int i = 0; i < 100; ++i) g.step(0.01);
  EXPECT_EQ(g.state(), GripperState::kFault);
  EXPECT_LT(g.cup_pressure_bar(0), 0.01);
  EXPECT_EQ(g.status().fault_text, s.fault_text);
}

TEST(VacuumGripperModel, InfeasibleGraspFaultsAtOnceWithItsReasonAndANewCommandResets) {
  gs::VacuumGripper g(gs::GripperParameters{});
  gs::PickRequest r = level_one_pick(3);
  r.feasible = false;
  r.reason = "no vacuum level is strong enough: F_v,min 12.40 N > 11.00 N";
  EXPECT_EQ(g.command(r), gs::VacuumGripper::Accepted::kStarted);
  EXPECT_EQ(g.state(), GripperState::kFault);
  gs::GripperStatus s = g.status();
  EXPECT_EQ(s.fault_code, gs::FaultCode::kInfeasibleGrasp);
  EXPECT_NE(s.fault_text.find("object 3"), std::string::npos) << s.fault_text;
  EXPECT_NE(s.fault_text.find(r.reason), std::string::npos) << s.fault_text;
  EXPECT_EQ(s.commanded_pressure_bar, 0.0);  // the valve never opened
  g.step(0.5);
  EXPECT_EQ(g.cup_pressure_bar(0), 0.0);
  EXPECT_EQ(g.command(level_one_pick(4)), gs::VacuumGripper::Accepted::kStarted);
  s = g.status();
  EXPECT_EQ(s.state, GripperState::kEvacuating);
  EXPECT_EQ(s.fault_code, gs::FaultCode::kNone);
  EXPECT_EQ(s.fault_text, "");
}

TEST(VacuumGripperModel, LevelWeakerThanFvMinFaultsWithBothForces) {
  gs::VacuumGripper g(gs::GripperParameters{});
  gs::PickRequest r = level_one_pick(2);
  r.required_force_n = 5.2;  // level I gives 4 N per cup
  g.command(r);
  const gs::GripperStatus s = g.status();
  EXPECT_EQ(s.state, GripperState::kFault);
  EXPECT_EQ(s.fault_code, gs::FaultCode::kLevelTooWeak);
  EXPECT_NE(s.fault_text.find("'I' gives 4.000 N per cup, below F_v,min 5.200 N"), std::string::npos) << s.fault_text;
  r.required_force_n = 4.0;  // exactly enough: the solver's choice at the limit
  g.command(r);
  EXPECT_EQ(g.state(), GripperState::kEvacuating);
  gs::VacuumGripper unknown_force(gs::GripperParameters{});
  r.required_force_n = NAN;
  unknown_force.command(r);
  EXPECT_EQ(unknown_force.status().fault_code, gs::FaultCode::kLevelTooWeak) << unknown_force.status().fault_text;
}

TEST(VacuumGripperModel, GraspWithoutVacuumLevelFaults) {
  gs::VacuumGripper g(gs::GripperParameters{});
  gs::PickRequest r = level_one_pick();
  r.has_vacuum_level = false;
  g.command(r);
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kNoVacuumLevel);
  r.has_vacuum_level = true;
  r.level_pressure_bar = 0.0;
  g.command(r);
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kNoVacuumLevel);
  EXPECT_NE(g.status().fault_text.find("0.000 bar"), std::string::npos) << g.status().fault_text;
}

TEST(VacuumGripperModel, CommandDuringAPickWaitsAndTheNewestReplacesTheWaitingOne) {
  gs::GripperParameters p;
  p.hold_time_s = 0.2;
  gs::VacuumGripper g(p);
  EXPECT_EQ(g.command(level_one_pick(1)), gs::VacuumGripper::Accepted::kStarted);
  g.step(0.05);
  EXPECT_EQ(g.command(level_one_pick(2)), gs::VacuumGripper::Accepted::kQueued);
  EXPECT_EQ(g.command(level_one_pick(3)), gs::VacuumGripper::Accepted::kReplacedWaiting);
  EXPECT_EQ(g.status().object_id, 1u);  // the pick under way is not aborted
  bool saw_holding = false;
  run_until(g, 0.001, 5.0, [&] {
    saw_holding = saw_holding || g.state() == GripperState::kHolding;
    return g.status().object_id != 1u;
  });
  EXPECT_TRUE(saw_holding);
  EXPECT_EQ(g.status().object_id, 3u);  // object 2's command was replaced
  EXPECT_EQ(g.state(), GripperState::kEvacuating);
  EXPECT_FALSE(g.has_waiting_command());
  run_until(g, 0.001, 10.0, [&] { return g.state() == GripperState::kIdle; });
  EXPECT_EQ(g.state(), GripperState::kIdle);
  EXPECT_EQ(g.status().object_id, 3u);
}

TEST(VacuumGripperModel, ParametersOutOfRangeNameTheFieldAndTheValue) {
  auto with = [](const std::function<void(gs::GripperParameters&)>& change) {
    gs::GripperParameters p;
    change(p);
    return what_of(p);
  };
  EXPECT_EQ(with([](auto&) {}), "(no error)");
  EXPECT_EQ(with([](auto& p) { p.evacuation_time_constant_s = -1; }), "evacuation_time_constant_s: expected > 0, got -1");
  EXPECT_EQ(with([](auto& p) { p.evacuation_time_constant_s = 0; }), "evacuation_time_constant_s: expected > 0, got 0");
  EXPECT_EQ(with([](auto& p) { p.release_time_constant_s = -0.5; }), "release_time_constant_s: expected > 0, got -0.5");
  EXPECT_EQ(with([](auto& p) { p.holding_tolerance_bar = 0; }), "holding_tolerance_bar: expected > 0, got 0");
  EXPECT_EQ(with([](auto& p) { p.evacuation_timeout_s = NAN; }), "evacuation_timeout_s: expected > 0, got nan");
  EXPECT_EQ(with([](auto& p) { p.hold_time_s = -2; }), "hold_time_s: expected >= 0, got -2");
  EXPECT_EQ(with([](auto& p) { p.leak_rate_per_s = {0.0, -0.25}; }), "leak_rate_per_s: cup 1: expected >= 0, got -0.25");
  gs::GripperParameters bad;
  bad.hold_time_s = -1;
  try {
    gs::VacuumGripper g(bad);
    FAIL() << "constructed with hold_time_s -1";
  } catch (const gs::ParameterError& e) {
    EXPECT_EQ(e.field(), "hold_time_s");
    EXPECT_EQ(e.problem(), "expected >= 0, got -1");
  }
}

TEST(VacuumGripperModel, NegativeOrNonFiniteStepIsRefused) {
  gs::VacuumGripper g(gs::GripperParameters{});
  EXPECT_THROW(g.step(-0.01), std::invalid_argument);
  EXPECT_THROW(g.step(INFINITY), std::invalid_argument);
  EXPECT_THROW(g.step(NAN), std::invalid_argument);
  EXPECT_EQ(g.time_s(), 0.0);
}

// Issue 16: faults are events, and every state entered is recorded.

namespace {

// A pick whose evacuation can never hold (both cups settle at 0.15 of 0.6 bar).
gs::GripperParameters leaking(gs::FaultPolicy on_fault) {
  gs::GripperParameters p;
  p.evacuation_time_constant_s = 0.1;
  p.evacuation_timeout_s = 1.0;
  p.leak_rate_per_s = {30.0, 30.0};
  p.on_fault = on_fault;
  return p;
}

std::vector<GripperState> states_of(const std::deque<gs::Transition>& transitions) {
  std::vector<GripperState> out;
  for (const auto& t : transitions) out.push_back(t.status.state);
  return out;
}

}  // namespace

TEST(VacuumGripperModel, HoldTimeoutWithACommandWaitingStaysInFaultAndDropsTheWaitingCommand) {
  gs::VacuumGripper g = picking(leaking(gs::FaultPolicy::kHold), 1);
  for (int i = 0; i < 50; ++i) g.step(0.01);
  EXPECT_EQ(g.command(level_one_pick(2)), gs::VacuumGripper::Accepted::kQueued);  // sent before the fault
  for (int i = 0; i < 49; ++i) g.step(0.01);
  ASSERT_EQ(g.state(), GripperState::kEvacuating);
  g.step(0.01);  // t = 1.00 s: the timeout
  // Before issue 16 this step started object 2's pick at once: the FAULT was never seen.
  ASSERT_EQ(g.state(), GripperState::kFault);
  gs::GripperStatus s = g.status();
  EXPECT_EQ(s.fault_code, gs::FaultCode::kEvacuationTimeout);
  EXPECT_EQ(s.object_id, 1u);
  EXPECT_FALSE(g.has_waiting_command());
  EXPECT_EQ(g.counters().faults, 1u);
  EXPECT_EQ(g.counters().commands_dropped_on_fault, 1u);
  // Latched: nothing starts by itself.
  for (int i = 0; i < 300; ++i) g.step(0.01);
  EXPECT_EQ(g.state(), GripperState::kFault);
  EXPECT_EQ(g.status().fault_text, s.fault_text);
  const auto transitions = g.take_transitions();
  ASSERT_EQ(states_of(transitions), (std::vector<GripperState>{GripperState::kEvacuating, GripperState::kFault}));
  const gs::Transition& f = transitions[1];
  EXPECT_NEAR(f.time_s, 1.0, 1e-9);
  EXPECT_EQ(f.status.fault_code, gs::FaultCode::kEvacuationTimeout);
  EXPECT_EQ(f.status.fault_text, s.fault_text);
  EXPECT_EQ(f.fault_number, 1u);
  EXPECT_TRUE(f.dropped_waiting_command);
  EXPECT_EQ(f.dropped_object_id, 2u);
  EXPECT_TRUE(g.take_transitions().empty()) << "taken once";
  // A new command (after the fault) is the reset.
  EXPECT_EQ(g.command(level_one_pick(3)), gs::VacuumGripper::Accepted::kStarted);
  s = g.status();
  EXPECT_EQ(s.state, GripperState::kEvacuating);
  EXPECT_EQ(s.fault_code, gs::FaultCode::kNone);
  EXPECT_EQ(s.object_id, 3u);
}

TEST(VacuumGripperModel, OnFaultNextStartsTheWaitingCommandOneStepAfterTheFault) {
  gs::VacuumGripper g = picking(leaking(gs::FaultPolicy::kNext), 1);
  g.step(0.5);
  EXPECT_EQ(g.command(level_one_pick(2)), gs::VacuumGripper::Accepted::kQueued);
  g.step(0.5);  // the timeout
  ASSERT_EQ(g.state(), GripperState::kFault);
  EXPECT_TRUE(g.has_waiting_command());
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kEvacuationTimeout);
  g.step(0.0);  // the next step, however short
  EXPECT_EQ(g.state(), GripperState::kEvacuating);
  EXPECT_EQ(g.status().object_id, 2u);
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kNone);
  const auto transitions = g.take_transitions();
  ASSERT_EQ(states_of(transitions), (std::vector<GripperState>{GripperState::kEvacuating, GripperState::kFault,
                                                              GripperState::kEvacuating}));
  EXPECT_EQ(transitions[1].status.object_id, 1u);
  EXPECT_FALSE(transitions[1].dropped_waiting_command);
  EXPECT_EQ(transitions[2].status.object_id, 2u);
  EXPECT_EQ(g.counters().faults, 1u);
  EXPECT_EQ(g.counters().commands_dropped_on_fault, 0u);
}

TEST(VacuumGripperModel, OnFaultNextANewCommandBeforeTheNextStepReplacesTheWaitingOne) {
  gs::VacuumGripper g = picking(leaking(gs::FaultPolicy::kNext), 1);
  g.step(0.5);
  g.command(level_one_pick(2));
  g.step(0.5);
  ASSERT_EQ(g.state(), GripperState::kFault);
  EXPECT_EQ(g.command(level_one_pick(3)), gs::VacuumGripper::Accepted::kStarted);
  EXPECT_FALSE(g.has_waiting_command());
  EXPECT_EQ(g.counters().commands_replaced, 1u);
  g.step(0.01);
  EXPECT_EQ(g.status().object_id, 3u);
}

TEST(VacuumGripperModel, EveryStateEnteredIsRecordedAlsoTheIdleBetweenAPickAndTheWaitingOne) {
  gs::GripperParameters p;
  p.hold_time_s = 0.2;
  gs::VacuumGripper g(p);
  g.command(level_one_pick(1));
  g.step(0.05);
  g.command(level_one_pick(2));
  run_until(g, 0.001, 10.0, [&] {
    EXPECT_FALSE(g.state() == GripperState::kIdle && g.has_waiting_command());
    return g.status().object_id == 2u && g.state() == GripperState::kHolding;
  });
  const auto transitions = g.take_transitions();
  ASSERT_EQ(states_of(transitions),
            (std::vector<GripperState>{GripperState::kEvacuating, GripperState::kHolding, GripperState::kReleased,
                                       GripperState::kIdle, GripperState::kEvacuating, GripperState::kHolding}));
  // The IDLE was entered and left in one step: recorded with the same time as the next pick.
  EXPECT_EQ(transitions[3].time_s, transitions[4].time_s);
  EXPECT_EQ(transitions[3].status.object_id, 1u);
  EXPECT_EQ(transitions[3].status.commanded_level, "");
  EXPECT_EQ(transitions[4].status.object_id, 2u);
  EXPECT_EQ(transitions[4].status.commanded_level, "I");
  EXPECT_TRUE(transitions[1].status.part_present);
  for (std::size_t i = 1; i < transitions.size(); ++i) EXPECT_GE(transitions[i].time_s, transitions[i - 1].time_s);
  EXPECT_EQ(g.counters().faults, 0u);
}

TEST(VacuumGripperModel, EachFaultIsANewTransitionEvenWithTheSameText) {
  gs::VacuumGripper g(gs::GripperParameters{});
  gs::PickRequest r = level_one_pick(3);
  r.feasible = false;
  r.reason = "no level";
  g.command(r);
  g.command(r);
  const auto transitions = g.take_transitions();
  ASSERT_EQ(states_of(transitions), (std::vector<GripperState>{GripperState::kFault, GripperState::kFault}));
  EXPECT_EQ(transitions[0].fault_number, 1u);
  EXPECT_EQ(transitions[1].fault_number, 2u);
  EXPECT_EQ(transitions[1].status.fault_code, gs::FaultCode::kInfeasibleGrasp);
  EXPECT_EQ(transitions[1].status.fault_text, transitions[0].status.fault_text);
  EXPECT_EQ(g.counters().faults, 2u);
}

TEST(VacuumGripperModel, TransitionsNotTakenAreBoundedAndTheLostOnesCounted) {
  gs::VacuumGripper g(gs::GripperParameters{});
  gs::PickRequest r = level_one_pick();
  r.feasible = false;
  const std::size_t n = gs::VacuumGripper::kMaxTransitions + 10;
  for (std::size_t i = 0; i < n; ++i) g.command(r);
  EXPECT_EQ(g.counters().transitions_lost, 10u);
  const auto transitions = g.take_transitions();
  ASSERT_EQ(transitions.size(), gs::VacuumGripper::kMaxTransitions);
  EXPECT_EQ(transitions.back().fault_number, n) << "the newest are kept";
}
