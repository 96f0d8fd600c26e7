// What the vacuum_gripper_sim tests send and check, shared by the harness test
// (tests/components/vacuum_gripper_sim/vacuum_gripper_sim_test.cc) and the
// real-DDS test (tests/integration/vacuum_gripper_sim_dds_test.cc), so that
// both hold the component to the same pick sequence.
#pragma once

#include <gtest/gtest.h>

#include <vacgrasp/messages.hpp>

#include <sstream>
#include <string>
#include <vector>

namespace vacgrasp {
namespace testing {

// A one-grasp command for object 4 at level "I" (0.6 bar), source stamp 1234.000005678.
inline vg::GraspCommand gripper_command_for(bool feasible, const std::string& reason) {
  vg::GraspCommand cmd;
  cmd.header().frame_id("rcs");
  cmd.header().source_stamp().sec(1234);
  cmd.header().source_stamp().nanosec(5678);
  cmd.pick_order("highest_first");
  vg::Grasp g;
  g.object_id(4);
  g.rank(0);
  g.feasible(feasible);
  g.reason(reason);
  g.vacuum_force_min_n(2.67);
  g.has_vacuum_level(feasible);
  g.vacuum_level().name("I");
  g.vacuum_level().pressure_bar(0.6);
  g.vacuum_level().force_n(4.0);
  cmd.grasps().push_back(g);
  return cmd;
}

// The states with consecutive repeats removed.
inline std::vector<vg::GripperState> state_changes(const std::vector<vg::VacuumStatus>& samples) {
  std::vector<vg::GripperState> out;
  for (const auto& s : samples)
    if (out.empty() || out.back() != s.state()) out.push_back(s.state());
  return out;
}

inline std::string state_names(const std::vector<vg::GripperState>& states) {
  static const char* kNames[] = {"IDLE", "EVACUATING", "HOLDING", "RELEASED", "FAULT"};
  std::ostringstream out;
  for (auto s : states) out << kNames[static_cast<int>(s)] << " ";
  return out.str();
}

inline double stamp_s(const vg::Time& t) { return t.sec() + 1e-9 * t.nanosec(); }

inline bool ends_idle_after_release(const std::vector<vg::VacuumStatus>& samples) {
  const auto c = state_changes(samples);
  return c.size() >= 2 && c.back() == vg::GRIPPER_IDLE && c[c.size() - 2] == vg::GRIPPER_RELEASED;
}

// Checks the statuses of one pick of gripper_command_for(true, ""): the states
// IDLE, EVACUATING, HOLDING, RELEASED, IDLE; increasing seq; each state's
// fields; held for hold_time_s of the component's clock. Returns the time held
// (first RELEASED stamp - first HOLDING stamp), or -1 when the states are wrong.
inline double expect_one_pick(const std::vector<vg::VacuumStatus>& samples, double hold_time_s,
                              const std::string& log_text) {
  const std::vector<vg::GripperState> expected{vg::GRIPPER_IDLE, vg::GRIPPER_EVACUATING, vg::GRIPPER_HOLDING,
                                               vg::GRIPPER_RELEASED, vg::GRIPPER_IDLE};
  const auto changes = state_changes(samples);
  EXPECT_EQ(changes, expected) << state_names(changes) << "\n" << log_text;
  if (changes != expected) return -1;
  double first_holding_s = -1, first_released_s = -1;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto& s = samples[i];
    if (i > 0) {
      EXPECT_GT(s.header().seq(), samples[i - 1].header().seq());
    }
    EXPECT_GT(s.header().stamp().sec(), 0);
    EXPECT_EQ(s.fault_code(), 0u) << s.fault_text();
    if (s.state() == vg::GRIPPER_EVACUATING) {
      EXPECT_EQ(s.commanded_level(), "I");
      EXPECT_DOUBLE_EQ(s.commanded_pressure_bar(), 0.6);
      EXPECT_EQ(s.header().source_stamp().sec(), 1234);
      EXPECT_EQ(s.header().source_stamp().nanosec(), 5678u);
    }
    if (s.state() == vg::GRIPPER_HOLDING) {
      if (first_holding_s < 0) first_holding_s = stamp_s(s.header().stamp());
      EXPECT_TRUE(s.part_present());
      EXPECT_TRUE(s.seal_ok()[0] && s.seal_ok()[1]);
      for (double p : s.cup_pressure_bar()) EXPECT_NEAR(p, 0.6, 0.02 + 1e-9);
    }
    if (s.state() == vg::GRIPPER_RELEASED) {
      if (first_released_s < 0) first_released_s = stamp_s(s.header().stamp());
      EXPECT_FALSE(s.part_present());
      EXPECT_EQ(s.commanded_level(), "");
      EXPECT_EQ(s.commanded_pressure_bar(), 0.0);
    }
  }
  // Held for hold_time_s of model time, which is the component's clock time
  // (stamps are published one tick, 20 ms, apart).
  const double held_s = first_released_s - first_holding_s;
  EXPECT_GE(held_s, hold_time_s - 0.021);
  EXPECT_LT(held_s, hold_time_s + 0.5);
  return held_s;
}

}  // namespace testing
}  // namespace vacgrasp
