// The vacuum_gripper_sim component on the test harness: GraspCommand samples
// in, the VacuumStatus it publishes out, on the harness's manual clock (no
// DDS, no threads, no sleeps). Over real DDS: tests/integration/vacuum_gripper_sim_dds_test.cc.
#include <gtest/gtest.h>

#include <vacgrasp/testing/harness.hpp>

#include "gripper_status_checks.hpp"

#include <iostream>
#include <sstream>
#include <string>
#include <vector>

using vacgrasp::ConfigError;
using vacgrasp::testing::ComponentHarness;
using vacgrasp::testing::HarnessOptions;
using vacgrasp::testing::ends_idle_after_release;
using vacgrasp::testing::expect_one_pick;
using vacgrasp::testing::state_changes;
using vacgrasp::testing::state_names;
using vacgrasp::testing::stamp_s;

namespace {

HarnessOptions options() {
  HarnessOptions o;
  o.id = "gripper";
  o.source = "g.yaml";
  o.inputs["grasps"] = {"/t/grasps"};
  o.outputs["status"] = {"/t/status"};
  return o;
}

std::string construct_error(const std::string& params) {
  try {
    ComponentHarness h("vacuum_gripper_sim", params, options());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(VacuumGripperSimComponent, ParametersOutOfRangeAreLocatedInTheParameterFile) {
  std::string e = construct_error("{rate_hz: -1}");
  EXPECT_NE(e.find("g.yaml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("component 'gripper': rate_hz: expected > 0"), std::string::npos) << e;
  EXPECT_NE(e.find("got -1"), std::string::npos) << e;
  e = construct_error("rate_hz: 50\nhold_time_s: -0.5\n");
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;  // the line of the bad value
  EXPECT_NE(e.find("component 'gripper': hold_time_s: expected >= 0, got -0.5"), std::string::npos) << e;
  e = construct_error("{evacuation_time_constant_s: 0}");
  EXPECT_NE(e.find("evacuation_time_constant_s: expected > 0, got 0"), std::string::npos) << e;
  e = construct_error("{leak_rate_per_s: [0, -1]}");
  EXPECT_NE(e.find("g.yaml:1:"), std::string::npos) << e;
  EXPECT_NE(e.find("leak_rate_per_s: cup 1: expected >= 0, got -1"), std::string::npos) << e;
  e = construct_error("{leak_rate_per_s: [0.1]}");
  EXPECT_NE(e.find("leak_rate_per_s: expected 2 numbers, got 1"), std::string::npos) << e;
  e = construct_error("{publish: sometimes}");
  EXPECT_NE(e.find("publish: expected one of"), std::string::npos) << e;
  e = construct_error("{hold_tme_s: 1}");
  EXPECT_NE(e.find("unknown parameter 'hold_tme_s'"), std::string::npos) << e;
  EXPECT_EQ(construct_error("{rate_hz: 50, hold_time_s: 0.2}"), "(no error)");
}

TEST(VacuumGripperSimComponent, GraspCommandGoesIdleEvacuatingHoldingReleasedIdle) {
  const double hold_time_s = 0.3;
  ComponentHarness h("vacuum_gripper_sim",
                     "{rate_hz: 50, evacuation_time_constant_s: 0.05, release_time_constant_s: 0.03, hold_time_s: " +
                         std::to_string(hold_time_s) + "}",
                     options());
  h.start();  // the first tick publishes right away
  const auto before = h.outputs<vg::VacuumStatus>("status");
  ASSERT_FALSE(before.empty()) << "no VacuumStatus at start\n" << h.log_text();
  EXPECT_EQ(before.front().state(), vg::GRIPPER_IDLE);
  h.push("grasps", vacgrasp::testing::gripper_command_for(true, ""));
  const std::int64_t sent_at_ns = h.now_ns();
  ASSERT_TRUE(h.advance_until([&] { return ends_idle_after_release(h.outputs<vg::VacuumStatus>("status")); }, 10.0))
      << state_names(state_changes(h.outputs<vg::VacuumStatus>("status"))) << "\n" << h.log_text();
  const double cycle_s = 1e-9 * static_cast<double>(h.now_ns() - sent_at_ns);
  h.stop();
  const auto samples = h.outputs<vg::VacuumStatus>("status");

  const double held_s = expect_one_pick(samples, hold_time_s, h.log_text());
  ASSERT_GE(held_s, 0.0);
  // Every status carries the harness clock of its tick: 20 ms apart.
  for (std::size_t i = 1; i < samples.size(); ++i) {
    EXPECT_NEAR(stamp_s(samples[i].header().stamp()) - stamp_s(samples[i - 1].header().stamp()), 0.02, 1e-6);
  }
  std::cout << "command to IDLE again: " << cycle_s << " s of graph time, held " << held_s
            << " s, " << samples.size() << " statuses\n";
}

TEST(VacuumGripperSimComponent, InfeasibleCommandFaultsWithItsReason) {
  ComponentHarness h("vacuum_gripper_sim", "{rate_hz: 50}", options());
  h.start();
  ASSERT_FALSE(h.outputs<vg::VacuumStatus>("status").empty());
  const std::string reason = "a cup disk leaves the top surface at every yaw";
  h.push("grasps", vacgrasp::testing::gripper_command_for(false, reason));
  h.advance_until(
      [&] {
        const auto s = h.outputs<vg::VacuumStatus>("status");
        return !s.empty() && s.back().state() == vg::GRIPPER_FAULT;
      },
      10.0);
  h.stop();
  const auto samples = h.outputs<vg::VacuumStatus>("status");
  ASSERT_FALSE(samples.empty());
  const auto& last = samples.back();
  ASSERT_EQ(last.state(), vg::GRIPPER_FAULT) << state_names(state_changes(samples));
  EXPECT_EQ(last.fault_code(), 1u);
  EXPECT_NE(last.fault_text().find(reason), std::string::npos) << last.fault_text();
  EXPECT_NE(last.fault_text().find("object 4"), std::string::npos) << last.fault_text();
  for (const auto& s : samples) EXPECT_NE(s.state(), vg::GRIPPER_EVACUATING);  // the valve never opened
  EXPECT_NE(h.log_text().find("FAULT: grasp of object 4 is not feasible"), std::string::npos) << h.log_text();
  EXPECT_EQ(h.errors(), 0u);
}

TEST(VacuumGripperSimComponent, OnChangePublishesEachStateOfAPickExactlyOnce) {
  ComponentHarness h("vacuum_gripper_sim",
                     "{rate_hz: 50, publish: on_change, evacuation_time_constant_s: 0.05, hold_time_s: 0.1}", options());
  h.start();
  ASSERT_FALSE(h.outputs<vg::VacuumStatus>("status").empty()) << "no VacuumStatus at start\n" << h.log_text();
  h.push("grasps", vacgrasp::testing::gripper_command_for(true, ""));
  h.advance_until([&] { return ends_idle_after_release(h.outputs<vg::VacuumStatus>("status")); }, 10.0);
  // Nothing more comes while idle: 10 more ticks of the clock.
  h.advance(0.2);
  h.stop();
  const auto samples = h.outputs<vg::VacuumStatus>("status");
  std::vector<vg::GripperState> states;
  for (const auto& s : samples) states.push_back(s.state());
  EXPECT_EQ(states, (std::vector<vg::GripperState>{vg::GRIPPER_IDLE, vg::GRIPPER_EVACUATING, vg::GRIPPER_HOLDING,
                                                    vg::GRIPPER_RELEASED, vg::GRIPPER_IDLE}))
      << state_names(states);
  for (std::size_t i = 0; i < samples.size(); ++i) EXPECT_EQ(samples[i].header().seq(), i);
}

}  // namespace
