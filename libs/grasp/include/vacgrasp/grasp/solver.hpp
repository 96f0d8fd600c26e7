// The optimal two-cup grasp: minimise F_v,min over the pose (x_v, y_v, yaw)
// with both cups on the surface, ties to the pose nearest the SCS origin, then
// choose the weakest sufficient vacuum level (MODEL.md section 3).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vacgrasp/grasp/fixed_pose.hpp>
#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp {

struct GraspSolution {
  bool feasible = false;
  std::string reason;                     // empty when feasible; else why, with the numbers
  std::uint32_t reject_flags = 0;         // RejectFlag bits
  std::optional<SurfacePose> pose;        // yaw in (-pi/2, pi/2]: the cups are interchangeable
  std::optional<double> vacuum_force_min_n;  // F_v,min at `pose`, per cup, safety factor included
  std::optional<VacuumLevel> vacuum_level;   // the weakest with force_n >= F_v,min
  int binding_case = -1;                  // the load case that needs the most force
  std::string limited_by;                 // which constraint of that case sets F_v,min
  std::string notes;                      // feasible but better poses were rejected: the first rejection
  std::string solver;                     // "lp" or "ipopt"
  double solve_ms = 0.0;
};

// Returns "" when a cup pose is acceptable, else why not (e.g. the seal check
// of seal_check.hpp on the measured surface points).
using PoseFilter = std::function<std::string(const SurfacePose&)>;

struct SolveOptions {
  PoseFilter pose_filter;       // optional: candidate poses it rejects are skipped
  int yaw_samples = 90;         // lp: yaw grid over 180 degrees before refinement
  int max_candidates = 24;      // poses offered to pose_filter, best first
};

class GraspSolver {
 public:
  virtual ~GraspSolver() = default;
  virtual std::string name() const = 0;
  // Throws std::invalid_argument when the problem is malformed (see validate()).
  virtual GraspSolution solve(const GraspProblem& problem, const SolveOptions& options = {}) const = 0;
};

// "lp": exact LP (Clp, or the point model's closed form) for every yaw of a
//       structured yaw search, the cup midpoint solved inside the LP.
// "ipopt": the full nonlinear programme (pose and contact forces) in Ipopt,
//       multi-start, exact first and second derivatives.
// Throws std::invalid_argument for any other name.
std::unique_ptr<GraspSolver> make_solver(const std::string& name);
std::vector<std::string> solver_names();

}  // namespace vacgrasp::grasp
