// Shared problems for the grasp tests.
#pragma once

#include <cmath>
#include <random>

#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp::testing {

constexpr double kG = 9.81;

// The paper's rolling pin (Table III): 0.544 kg, cups 39.2 mm apart (MODEL.md section 4).
inline GraspProblem rolling_pin(ContactModel model = ContactModel::point) {
  GraspProblem p;
  p.mass_kg = 0.544;
  p.com_scs_m = {0.0, 0.0, -0.025};
  p.surface_polygon_m = {{-0.2, -0.012}, {0.2, -0.012}, {0.2, 0.012}, {-0.2, 0.012}};
  p.gripper.cup_radius_m = 0.008;
  p.gripper.cup_distance_m = 0.0392;
  p.gripper.friction = 0.5;
  p.gripper.contact_model = model;
  p.gripper.vacuum_levels = {{"I", 0.6, 4.0}, {"II", 0.8, 8.0}, {"III", 1.4, 11.0}};
  return p;
}

inline std::vector<Vec2> rectangle(double half_x, double half_y) {
  return {{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}};
}

// A random but physically sensible problem: a convex polygon (a rotated,
// possibly corner-cut rectangle) of 3-30 cm, a COM above its middle part,
// cups of 5-15 mm, 1-3 load cases (static, tilt about x, acceleration).
inline GraspProblem random_problem(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  GraspProblem p;
  p.mass_kg = 0.05 + 2.5 * u(rng);
  const double hx = 0.02 + 0.13 * u(rng), hy = 0.015 + 0.1 * u(rng);
  const double rot = (u(rng) - 0.5) * 0.6;
  const double cut = u(rng) < 0.5 ? 0.0 : 0.3 * std::min(hx, hy) * u(rng);
  std::vector<Vec2> base = cut > 0 ? std::vector<Vec2>{{-hx + cut, -hy}, {hx - cut, -hy}, {hx, -hy + cut}, {hx, hy - cut},
                                                         {hx - cut, hy}, {-hx + cut, hy}, {-hx, hy - cut}, {-hx, -hy + cut}}
                                   : rectangle(hx, hy);
  for (Vec2& v : base) v = {std::cos(rot) * v.x - std::sin(rot) * v.y, std::sin(rot) * v.x + std::cos(rot) * v.y};
  p.surface_polygon_m = base;
  p.com_scs_m = {(u(rng) - 0.5) * hx * 0.6, (u(rng) - 0.5) * hy * 0.6, -(0.005 + 0.08 * u(rng))};
  p.gripper.cup_radius_m = 0.005 + 0.01 * u(rng);
  p.gripper.cup_distance_m = p.gripper.cup_radius_m * (2.1 + 2.5 * u(rng));
  p.gripper.friction = 0.2 + 0.8 * u(rng);
  p.gripper.min_contact_force_n = u(rng) < 0.5 ? 0.0 : 1.0 * u(rng);
  p.gripper.contact_model = u(rng) < 0.5 ? ContactModel::point : ContactModel::ring;
  p.gripper.vacuum_levels = {{"low", 0.3, 5.0}, {"mid", 0.6, 15.0}, {"high", 0.9, 40.0}};
  p.safety_factor = 1.0 + u(rng);
  const int n_cases = 1 + static_cast<int>(3 * u(rng));
  for (int k = 0; k < n_cases; ++k) {
    const double kind = u(rng);
    if (kind < 0.4) {
      p.load_cases.push_back(LoadCase::tilt_x(0.0));
    } else if (kind < 0.7) {
      p.load_cases.push_back(LoadCase::tilt_x(40.0 * (u(rng) - 0.5)));
    } else {
      p.load_cases.push_back(LoadCase::gravity({0, 0, -kG}, {4.0 * (u(rng) - 0.5), 4.0 * (u(rng) - 0.5), 3.0 * (u(rng) - 0.5)}));
    }
  }
  return p;
}

}  // namespace vacgrasp::grasp::testing
