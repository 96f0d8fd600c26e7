#include <vacgrasp/grasp/problem.hpp>

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <vacgrasp/grasp/geometry.hpp>

#include "format.hpp"

namespace vacgrasp::grasp {

std::string to_string(ContactModel model) { return model == ContactModel::ring ? "ring" : "point"; }

LoadCase LoadCase::tilt_x(double tilt_deg, Vec3 accel_scs_mps2) {
  const double beta = tilt_deg * M_PI / 180.0;
  LoadCase c;
  c.gravity_scs_mps2 = {0.0, -kStandardGravityMps2 * std::sin(beta), -kStandardGravityMps2 * std::cos(beta)};
  c.accel_scs_mps2 = accel_scs_mps2;
  c.label = "tilt_x_deg " + fmt(tilt_deg);
  return c;
}

LoadCase LoadCase::gravity(Vec3 gravity_scs_mps2, Vec3 accel_scs_mps2) {
  LoadCase c;
  c.gravity_scs_mps2 = gravity_scs_mps2;
  c.accel_scs_mps2 = accel_scs_mps2;
  c.label = "gravity_scs_mps2 [" + fmt(gravity_scs_mps2.x) + ", " + fmt(gravity_scs_mps2.y) + ", " +
            fmt(gravity_scs_mps2.z) + "]";
  return c;
}

Vec3 external_force_n(const GraspProblem& problem, const LoadCase& c) {
  const double k = problem.safety_factor * problem.mass_kg;
  return {k * (c.gravity_scs_mps2.x - c.accel_scs_mps2.x), k * (c.gravity_scs_mps2.y - c.accel_scs_mps2.y),
          k * (c.gravity_scs_mps2.z - c.accel_scs_mps2.z)};
}

std::vector<LoadCase> effective_load_cases(const GraspProblem& problem) {
  if (!problem.load_cases.empty()) return problem.load_cases;
  LoadCase stat;
  stat.label = "static gravity";
  return {stat};
}

namespace {
void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument(message);
}
bool finite3(const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

// Input values are shown as given (1e-300 is not "0"), unlike fmt's rounding
// for the reasons of a solution.
std::string given(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

void require_range(const std::string& field, double v, double lo, double hi, bool lo_exclusive = false) {
  require(lo_exclusive ? v > lo : v >= lo, field + ": expected " + (lo_exclusive ? "> " : ">= ") + given(lo) + ", got " + given(v));
  require(v <= hi, field + ": expected <= " + given(hi) + " (a plausible value), got " + given(v));
}

void require_vec(const std::string& field, const Vec3& v, double max_abs) {
  const double c[3] = {v.x, v.y, v.z};
  for (int i = 0; i < 3; ++i) require_range(field + "[" + std::to_string(i) + "]", c[i], -max_abs, max_abs);
}
}  // namespace

void validate(const GraspProblem& p) {
  require_range("mass_kg", p.mass_kg, 0.0, kMaxMassKg, true);
  require(finite3(p.com_scs_m), "com_scs_m: expected finite coordinates");
  require_vec("com_scs_m", p.com_scs_m, kMaxLengthM);
  // The SCS has its origin on the top surface and z up (MODEL.md 3): the
  // centre of mass of the object under the surface is at z <= 0.
  require(p.com_scs_m.z <= 0.0, "com_scs_m[2]: expected <= 0 (the centre of mass lies at or below the top surface, "
                                "z up), got " + given(p.com_scs_m.z));
  for (std::size_t i = 0; i < p.surface_polygon_m.size(); ++i) {
    const std::string where = "surface_polygon_m[" + std::to_string(i) + "]";
    require_range(where + "[0]", p.surface_polygon_m[i].x, -kMaxLengthM, kMaxLengthM);
    require_range(where + "[1]", p.surface_polygon_m[i].y, -kMaxLengthM, kMaxLengthM);
  }
  check_convex_ccw(p.surface_polygon_m);
  const Gripper& g = p.gripper;
  require_range("cup_radius_m", g.cup_radius_m, 0.0, kMaxLengthM, true);
  require(std::isfinite(g.cup_distance_m) && g.cup_distance_m >= 2.0 * g.cup_radius_m,
          "cup_distance_m: expected >= 2 * cup_radius_m = " + given(2.0 * g.cup_radius_m) +
              " (the cups would overlap), got " + given(g.cup_distance_m));
  require_range("cup_distance_m", g.cup_distance_m, 0.0, kMaxLengthM, true);
  require_range("friction", g.friction, 0.0, kMaxFriction);
  require_range("min_contact_force_n", g.min_contact_force_n, 0.0, kMaxForceN);
  require(!g.vacuum_levels.empty(), "vacuum_levels: expected at least one level");
  for (std::size_t i = 0; i < g.vacuum_levels.size(); ++i) {
    const VacuumLevel& v = g.vacuum_levels[i];
    const std::string where = "vacuum_levels[" + std::to_string(i) + "]";
    require(!v.name.empty(), where + ".name: expected a non-empty name");
    for (std::size_t j = 0; j < i; ++j) {
      require(g.vacuum_levels[j].name != v.name, where + ".name: '" + v.name + "' is already the name of vacuum_levels[" +
                                                     std::to_string(j) + "] (names must be unique)");
    }
    require_range(where + ".force_n", v.force_n, 0.0, kMaxForceN, true);
    require_range(where + ".pressure_bar", v.pressure_bar, 0.0, kMaxPressureBar);
  }
  require_range("safety_factor", p.safety_factor, 1.0, kMaxSafetyFactor);
  for (std::size_t i = 0; i < p.load_cases.size(); ++i) {
    require(finite3(p.load_cases[i].gravity_scs_mps2) && finite3(p.load_cases[i].accel_scs_mps2),
            "load_cases[" + std::to_string(i) + "]: expected finite vectors");
    require_vec("load_cases[" + std::to_string(i) + "].gravity_scs_mps2", p.load_cases[i].gravity_scs_mps2,
                kMaxAccelMps2);
    require_vec("load_cases[" + std::to_string(i) + "].accel_scs_mps2", p.load_cases[i].accel_scs_mps2,
                kMaxAccelMps2);
  }
  if (p.fixed_pose) {
    require(std::isfinite(p.fixed_pose->x_m) && std::isfinite(p.fixed_pose->y_m) &&
                std::isfinite(p.fixed_pose->yaw_rad),
            "pose: expected finite x_m, y_m, yaw_deg");
    require_range("pose.x_m", p.fixed_pose->x_m, -kMaxLengthM, kMaxLengthM);
    require_range("pose.y_m", p.fixed_pose->y_m, -kMaxLengthM, kMaxLengthM);
    require_range("pose.yaw_rad", p.fixed_pose->yaw_rad, -4 * M_PI, 4 * M_PI);
  }
}

std::array<Vec2, 2> cup_centers(const SurfacePose& pose, double d) {
  const double hx = 0.5 * d * std::cos(pose.yaw_rad), hy = 0.5 * d * std::sin(pose.yaw_rad);
  return {Vec2{pose.x_m - hx, pose.y_m - hy}, Vec2{pose.x_m + hx, pose.y_m + hy}};
}

}  // namespace vacgrasp::grasp
