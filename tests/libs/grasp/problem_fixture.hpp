// The reference grasp problem file of the problem-file tests (tests/libs/grasp)
// and of the `vacgrasp solve` tests (tests/tools): MODEL.md section 5's example.
#pragma once

#include <string>

#include <gtest/gtest.h>

namespace vacgrasp::grasp::testing {

inline const std::string kProblem = R"(object:
  mass_kg: 0.544
  com_scs_m: [0.0, 0.0, -0.025]
  surface_polygon_m:
    [[-0.20, -0.012], [0.20, -0.012], [0.20, 0.012], [-0.20, 0.012]]
gripper:
  cup_radius_m: 0.008
  cup_distance_m: 0.0392
  friction: 0.5
  min_contact_force_n: 0.0
  contact_model: point
  vacuum_levels:
    - {name: I,   pressure_bar: 0.6, force_n: 4.0}
    - {name: II,  pressure_bar: 0.8, force_n: 8.0}
    - {name: III, pressure_bar: 1.4, force_n: 11.0}
safety_factor: 1.0
load_cases:
  - {tilt_x_deg: 0}
)";

// Replaces the first occurrence of `from` in the reference problem.
inline std::string edited(const std::string& from, const std::string& to) {
  std::string text = kProblem;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

}  // namespace vacgrasp::grasp::testing
