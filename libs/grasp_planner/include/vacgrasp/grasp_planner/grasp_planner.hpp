// The grasp planner: ObjectEstimate + gripper config -> ranked GraspCommand in the
// robot frame. The grasp_solver_lp / grasp_solver_ipopt components and `vacgrasp plan`
// all call it, so a cloud gets the same grasps whichever way it is planned.
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/grasp/seal_check.hpp>
#include <vacgrasp/grasp/solver.hpp>
#include <vacgrasp/messages.hpp>
#include <vacgrasp/params.hpp>

namespace vacgrasp::grasp_planner {

// Pick-order strategies (parameter `pick_order`):
//   highest_first       (default) feasible grasps by the height of the grasp point
//                       in RCS, highest first (RCS z up): the top of a pile goes
//                       first and never drags what lies on it; ties: least vacuum
//   least_vacuum_first  feasible grasps by F_v,min, smallest first (the surest holds)
//   input_order         feasible grasps in the order perception listed the objects
// Infeasible objects always follow, in input order, with their reasons.
const std::vector<std::string>& pick_orders();

struct PlannerConfig {
  grasp::GripperConfig gripper;
  std::vector<grasp::LoadCase> load_cases;  // empty: static gravity
  double safety_factor = 1.0;
  std::string pick_order = "highest_first";
  double stand_off_m = 0.05;
  bool seal_check = true;                   // needs top_surface_points_scs; skipped when absent
  grasp::SealCheckParams seal;
  int yaw_samples = 90;
};

// Reads the component parameters (every error located by Params::fail):
//   gripper_file: path | gripper: {inline map, as config/grippers/*.yaml}
//   load_cases: [{tilt_x_deg: 30, accel_scs_mps2: [0, 0, 2]} | {gravity_scs_mps2: [...]}]
//   safety_factor (>= 1, default 1), pick_order, stand_off_m (default: the gripper file's),
//   seal_check (default true), seal_ring_band_m, seal_flatness_tolerance_m,
//   seal_max_tilt_deg, seal_max_gap_deg, yaw_samples
PlannerConfig read_config(const Params& params);

// The grasp problem of one estimated object (its top polygon taken as the
// convex hull of the given vertices, so a clockwise one is accepted too).
grasp::GraspProblem problem_for(const vg::EstimatedObject& object, const PlannerConfig& config);

// One Grasp per object, ranked (rank 0 first) by config.pick_order. The header
// carries the estimate's source_stamp; its stamp is the caller's (Context::now()).
// `notes`, when given, receives one line per object whose best poses the seal
// check rejected (the Grasp itself carries REJECT_NO_SEAL; its reason stays
// empty when it is feasible).
vg::GraspCommand plan_grasps(const vg::ObjectEstimate& estimate, const PlannerConfig& config,
                             const grasp::GraspSolver& solver, std::vector<std::string>* notes = nullptr);

}  // namespace vacgrasp::grasp_planner
