// The two-cup vacuum grasp problem of MODEL.md section 3 (paper III-D).
// Plain values, SI units, everything in the surface frame (SCS): origin at the
// top-surface midpoint, z = outward surface normal.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace vacgrasp::grasp {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

struct Vec3 {
  double x = 0.0;
  double y = 0.0;
  double z = 0.0;
};

constexpr double kStandardGravityMps2 = 9.81;  // the value MODEL.md uses

enum class ContactModel {
  point,  // the paper: a cup is a point contact (force only)
  ring,   // beyond the paper: the lip also carries a tilting moment and torsional friction
};

std::string to_string(ContactModel model);

struct VacuumLevel {
  std::string name;
  double pressure_bar = 0.0;  // vacuum (below ambient), as the valve is set
  double force_n = 0.0;       // holding force of ONE cup at this level
};

struct Gripper {
  double cup_radius_m = 0.0;         // lip radius r
  double cup_distance_m = 0.0;       // distance d between the two cup centres
  double friction = 0.0;             // cup-object friction coefficient mu
  double min_contact_force_n = 0.0;  // N_min: least lip force that keeps the seal
  ContactModel contact_model = ContactModel::point;
  std::vector<VacuumLevel> vacuum_levels;  // any order; the weakest sufficient one is chosen
};

// One way the object is loaded while it hangs on the gripper. The external
// force on the object is F_e = s * m * (g - a), both vectors in SCS.
struct LoadCase {
  Vec3 gravity_scs_mps2{0.0, 0.0, -kStandardGravityMps2};
  Vec3 accel_scs_mps2{0.0, 0.0, 0.0};
  std::string label;  // how messages name it, e.g. "load case 2 (tilt_x_deg 30)"

  // The paper's Table III tilt beta about SCS X: g = 9.81 (0, -sin b, -cos b).
  static LoadCase tilt_x(double tilt_deg, Vec3 accel_scs_mps2 = {});
  static LoadCase gravity(Vec3 gravity_scs_mps2, Vec3 accel_scs_mps2 = {});
};

// Gripper pose on the surface: cup midpoint P = (x, y, 0) and the yaw of the
// cup line about SCS z. Cup centres p1,2 = P -/+ (d/2)(cos yaw, sin yaw).
struct SurfacePose {
  double x_m = 0.0;
  double y_m = 0.0;
  double yaw_rad = 0.0;
};

struct GraspProblem {
  double mass_kg = 0.0;
  Vec3 com_scs_m;                      // centre of mass in SCS (z < 0 for a real object)
  std::vector<Vec2> surface_polygon_m; // convex, counter-clockwise, SCS x-y plane
  Gripper gripper;
  double safety_factor = 1.0;          // s >= 1, multiplies every external force
  std::vector<LoadCase> load_cases;    // empty: one static case, gravity (0, 0, -9.81)
  std::optional<SurfacePose> fixed_pose;  // set: evaluate this pose; absent: optimise
};

// The external force s m (g - a) of one load case, in SCS.
Vec3 external_force_n(const GraspProblem& problem, const LoadCase& load_case);

// The load cases that apply: the problem's, or the default static one.
std::vector<LoadCase> effective_load_cases(const GraspProblem& problem);

// Plausible physical ranges, checked by validate() and, located at the value,
// by the problem-file parser. A value outside is a typo or a hostile file, and
// values near the double range overflow inside the solvers (1e160 * 1e160 =
// inf, inf * 0 = nan) into answers such as "feasible with 0 N" or "yaw -nan".
// Generous for a vacuum gripper cell: no object above 1000 kg, no length above
// 10 m, no force above 1 MN, no acceleration above 100 g.
constexpr double kMaxMassKg = 1000.0;
constexpr double kMaxLengthM = 10.0;
constexpr double kMaxForceN = 1e6;
constexpr double kMaxPressureBar = 10.0;
constexpr double kMaxFriction = 10.0;
constexpr double kMaxSafetyFactor = 100.0;
constexpr double kMaxAccelMps2 = 1000.0;

// Throws std::invalid_argument naming the field and value when the problem is
// not well formed (mass <= 0, polygon not convex or not counter-clockwise, ...).
void validate(const GraspProblem& problem);

// The cup centres of a pose (index 0 is p1 = P - d/2 u).
std::array<Vec2, 2> cup_centers(const SurfacePose& pose, double cup_distance_m);

}  // namespace vacgrasp::grasp
