// Reading grasp problems and gripper configs from YAML (MODEL.md section 5).
// Every error names the file, line, column and field:
//   problem.yaml:14:5: load_cases[1]: give tilt_x_deg or gravity_scs_mps2, not both
#pragma once

#include <stdexcept>
#include <string>

#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp {

class ProblemFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A gripper config (config/grippers/*.yaml, or the `gripper:` map of a
// problem file). Keys: cup_radius_m, cup_distance_m, friction,
// min_contact_force_n (default 0), contact_model (point|ring, default point),
// vacuum_levels [{name, pressure_bar, force_n}], and optionally
// stand_off_m (default 0.05) and description.
struct GripperConfig {
  Gripper gripper;
  double stand_off_m = 0.05;  // pre-grasp distance above the surface along its normal
  std::string description;
};

GripperConfig parse_gripper_file(const std::string& path);
// `source` names the text in messages (a file name or "component 'x': gripper").
GripperConfig parse_gripper_text(const std::string& yaml_text, const std::string& source);

// A whole problem file. A `gripper_file:` key (path relative to the problem
// file) may replace the inline `gripper:` map.
GraspProblem parse_problem_file(const std::string& path);
GraspProblem parse_problem_text(const std::string& yaml_text, const std::string& source,
                                const std::string& base_dir = ".");

// Load cases from a YAML list ([{tilt_x_deg: 30, accel_scs_mps2: [0, 0, 2]}, ...]).
std::vector<LoadCase> parse_load_cases_text(const std::string& yaml_text, const std::string& source);

}  // namespace vacgrasp::grasp
