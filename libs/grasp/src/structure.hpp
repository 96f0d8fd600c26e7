// Internal: what the point contact model allows, before any search.
//
// Two point contacts on the line through p1, p2 cannot resist a moment about
// that line. For load case k the moment of F_e about the cup line vanishes iff
// the line passes through Q_k, where F_e's line of action through the COM
// pierces the surface plane: Q_k = c_xy - (c_z / F_ez) F_e,xy. A force parallel
// to the surface (F_ez = 0) instead fixes the cup line's direction (along
// F_e,xy) unless the COM lies in the surface plane. So the feasible poses are:
// any yaw through one point, a single line, or nothing (points not collinear).
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/grasp/geometry.hpp>
#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp::detail {

struct YawStructure {
  enum class Kind { any_yaw, fixed_yaw, inconsistent };
  Kind kind = Kind::any_yaw;
  double yaw_rad = 0.0;               // fixed_yaw: the cup line direction
  std::vector<Vec2> points;           // distinct pierce points Q
  std::vector<std::string> point_cases;  // which cases give each point
  std::string reason;                 // inconsistent: why, with the numbers
  std::string describe_points() const;   // "(0, 0) m [load case 1], ..."
};

YawStructure analyse_yaw_structure(const GraspProblem& problem);

// Yaw in (-pi/2, pi/2] (a half turn swaps the identical cups).
double normalise_yaw(double yaw_rad);

// Yaws worth trying for `any_yaw`: a uniform grid of n over a half turn,
// plus every edge direction of the polygon (a tight fit is along an edge),
// plus the ends of the yaw ranges in which both cups fit.
std::vector<double> candidate_yaws(const std::vector<Vec2>& polygon, double cup_radius_m, double cup_distance_m, int n);
// The same for a problem, plus the yaw the point model's structure fixes
// (a good candidate for the ring model too: the moment about the cup line vanishes there).
std::vector<double> candidate_yaws(const GraspProblem& problem, int n);

// "no pose keeps both cups on the surface" with the sizes, or "" if some yaw fits.
std::string no_fit_reason(const GraspProblem& problem, const std::vector<double>& yaws);

// Smallest distance between point q and a cup line (through a feasible
// midpoint at one of `yaws`), for reasons.
double nearest_fitting_line_distance(const GraspProblem& problem, Vec2 q, const std::vector<double>& yaws);

// The full set of reasons when the point model's structure finds no pose.
std::string point_model_no_pose_reason(const GraspProblem& problem, const YawStructure& s,
                                       const std::vector<double>& yaws);

}  // namespace vacgrasp::grasp::detail
