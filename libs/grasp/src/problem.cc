#include <vacgrasp/grasp/problem.hpp>

#include <cmath>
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
}  // namespace

void validate(const GraspProblem& p) {
  require(std::isfinite(p.mass_kg) && p.mass_kg > 0.0, "mass_kg: expected > 0, got " + fmt(p.mass_kg));
  require(finite3(p.com_scs_m), "com_scs_m: expected finite coordinates");
  check_convex_ccw(p.surface_polygon_m);
  const Gripper& g = p.gripper;
  require(std::isfinite(g.cup_radius_m) && g.cup_radius_m > 0.0,
          "cup_radius_m: expected > 0, got " + fmt(g.cup_radius_m));
  require(std::isfinite(g.cup_distance_m) && g.cup_distance_m >= 2.0 * g.cup_radius_m,
          "cup_distance_m: expected >= 2 * cup_radius_m = " + fmt(2.0 * g.cup_radius_m) +
              " (the cups would overlap), got " + fmt(g.cup_distance_m));
  require(std::isfinite(g.friction) && g.friction >= 0.0, "friction: expected >= 0, got " + fmt(g.friction));
  require(std::isfinite(g.min_contact_force_n) && g.min_contact_force_n >= 0.0,
          "min_contact_force_n: expected >= 0, got " + fmt(g.min_contact_force_n));
  require(!g.vacuum_levels.empty(), "vacuum_levels: expected at least one level");
  for (std::size_t i = 0; i < g.vacuum_levels.size(); ++i) {
    const VacuumLevel& v = g.vacuum_levels[i];
    const std::string where = "vacuum_levels[" + std::to_string(i) + "]";
    require(!v.name.empty(), where + ".name: expected a non-empty name");
    require(std::isfinite(v.force_n) && v.force_n > 0.0, where + ".force_n: expected > 0, got " + fmt(v.force_n));
    require(std::isfinite(v.pressure_bar) && v.pressure_bar >= 0.0,
            where + ".pressure_bar: expected >= 0, got " + fmt(v.pressure_bar));
  }
  require(std::isfinite(p.safety_factor) && p.safety_factor >= 1.0,
          "safety_factor: expected >= 1, got " + fmt(p.safety_factor));
  for (std::size_t i = 0; i < p.load_cases.size(); ++i) {
    require(finite3(p.load_cases[i].gravity_scs_mps2) && finite3(p.load_cases[i].accel_scs_mps2),
            "load_cases[" + std::to_string(i) + "]: expected finite vectors");
  }
  if (p.fixed_pose) {
    require(std::isfinite(p.fixed_pose->x_m) && std::isfinite(p.fixed_pose->y_m) &&
                std::isfinite(p.fixed_pose->yaw_rad),
            "pose: expected finite x_m, y_m, yaw_deg");
  }
}

std::array<Vec2, 2> cup_centers(const SurfacePose& pose, double d) {
  const double hx = 0.5 * d * std::cos(pose.yaw_rad), hy = 0.5 * d * std::sin(pose.yaw_rad);
  return {Vec2{pose.x_m - hx, pose.y_m - hy}, Vec2{pose.x_m + hx, pose.y_m + hy}};
}

}  // namespace vacgrasp::grasp
