// Every infeasibility reason names what failed, with the numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include <vacgrasp/grasp/fixed_pose.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include "fixtures.hpp"

namespace vacgrasp::grasp {
namespace {

using testing::kG;
using testing::rolling_pin;

std::string g4(double v) {  // the reasons' number format
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

void expect_contains(const std::string& text, const std::string& part) {
  EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in: " << text;
}

TEST(Reasons, NoPoseKeepsBothCupsOnASurfaceTooSmall) {
  GraspProblem p = rolling_pin();
  p.surface_polygon_m = testing::rectangle(0.025, 0.007);
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p);
    EXPECT_FALSE(s.feasible);
    EXPECT_FALSE(s.pose.has_value());
    EXPECT_FALSE(s.vacuum_force_min_n.has_value());
    EXPECT_TRUE(s.reject_flags & kRejectOffSurface);
    expect_contains(s.reason, "no pose keeps both cups on the surface");
    expect_contains(s.reason, "0.0552 m x 0.016 m footprint");
    expect_contains(s.reason, "0.05 m x 0.014 m");
  }
}

TEST(Reasons, PointModelWithTheComBesideEveryFittingCupLineSaysSo) {
  GraspProblem p = rolling_pin();
  p.surface_polygon_m = testing::rectangle(0.03, 0.012);
  p.com_scs_m = {0.0, 0.011, -0.02};
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p);
    EXPECT_FALSE(s.feasible);
    EXPECT_TRUE(s.reject_flags & kRejectMoment);
    expect_contains(s.reason, "point contact model");
    expect_contains(s.reason, "meets the surface at (0, 0.011) m");
    expect_contains(s.reason, "beside");
    expect_contains(s.reason, "ring contact model");
  }
  p.gripper.contact_model = ContactModel::ring;  // the ring carries the moment
  EXPECT_TRUE(make_solver("lp")->solve(p).vacuum_force_min_n.has_value());
}

TEST(Reasons, PointModelTiltAboutTheCupLineSaysTheLineMustBeAcrossAndDoesNotFit) {
  GraspProblem p = rolling_pin();
  p.load_cases = {LoadCase::tilt_x(0), LoadCase::tilt_x(30)};
  const double q_y = 0.025 * std::tan(30 * M_PI / 180);
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p);
    EXPECT_FALSE(s.feasible);
    EXPECT_EQ(s.reject_flags, static_cast<std::uint32_t>(kRejectMoment));
    expect_contains(s.reason, "yaw 90 deg");
    expect_contains(s.reason, "(0, " + g4(q_y) + ") m [load case 2 (tilt_x_deg 30)]");
    expect_contains(s.reason, "do not fit");
  }
}

TEST(Reasons, PointModelWithNonCollinearPiercePointsSaysSo) {
  GraspProblem p = rolling_pin();
  p.surface_polygon_m = testing::rectangle(0.2, 0.2);
  const double b = 20 * M_PI / 180;
  p.load_cases = {LoadCase::tilt_x(0), LoadCase::tilt_x(20),
                  LoadCase::gravity({-kG * std::sin(b), 0, -kG * std::cos(b)})};
  const GraspSolution s = make_solver("lp")->solve(p);
  EXPECT_FALSE(s.feasible);
  expect_contains(s.reason, "not on one line");
  expect_contains(s.reason, "load case 3");
  EXPECT_EQ(make_solver("ipopt")->solve(p).reason, s.reason);
}

TEST(Reasons, SidewaysForcesInTwoDirectionsCannotShareACupLine) {
  GraspProblem p = rolling_pin();
  p.surface_polygon_m = testing::rectangle(0.2, 0.2);
  p.load_cases = {LoadCase::gravity({kG, 0, 0}), LoadCase::gravity({0, kG, 0})};
  const GraspSolution s = make_solver("lp")->solve(p);
  EXPECT_FALSE(s.feasible);
  expect_contains(s.reason, "parallel to the surface in different directions (0 and 90 deg)");
}

TEST(Reasons, TooHeavyNamesTheCaseTheForceAndWhatIsMissing) {
  GraspProblem p = rolling_pin();
  p.mass_kg = 5.0;
  p.safety_factor = 1.2;
  const double need = 1.2 * 5.0 * kG / 2;
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p);
    EXPECT_FALSE(s.feasible);
    ASSERT_TRUE(s.vacuum_force_min_n.has_value());
    EXPECT_NEAR(*s.vacuum_force_min_n, need, 1e-6);
    EXPECT_FALSE(s.vacuum_level.has_value());
    EXPECT_EQ(s.reject_flags, static_cast<std::uint32_t>(kRejectForce));
    expect_contains(s.reason, "load case 1 (static gravity) needs " + g4(need) + " N per cup");
    expect_contains(s.reason, "safety factor 1.2 included");
    expect_contains(s.reason, "strongest vacuum level 'III' (1.4 bar) holds 11 N per cup: " + g4(need - 11.0) +
                                  " N missing");
    expect_contains(s.reason, "lip contact of cup");
  }
}

TEST(Reasons, NoFrictionCannotCarrySidewaysAcceleration) {
  GraspProblem p = rolling_pin();
  p.gripper.friction = 0.0;
  p.load_cases = {LoadCase::gravity({0, 0, -kG}, {2.0, 0, 0})};
  p.com_scs_m = {0, 0, 0};
  for (ContactModel model : {ContactModel::point, ContactModel::ring}) {
    p.gripper.contact_model = model;
    const GraspSolution s = make_solver("lp")->solve(p);
    EXPECT_FALSE(s.feasible);
    expect_contains(s.reason, "with friction 0 the cups cannot carry its tangential force (" + g4(0.544 * 2.0) + " N)");
  }
}

TEST(Reasons, FixedPoseWithACupOffTheSurfaceStillReportsTheForce) {
  GraspProblem p = rolling_pin();
  p.fixed_pose = SurfacePose{0.19, 0.0, 0.0};
  const GraspSolution s = make_solver("ipopt")->solve(p);
  EXPECT_FALSE(s.feasible);
  EXPECT_TRUE(s.reject_flags & kRejectOffSurface);
  expect_contains(s.reason, "cup 2 at (0.2096, 0) m leaves the surface");
  expect_contains(s.reason, "crosses edge 1 ((0.2, -0.012)-(0.2, 0.012)) by 0.0176 m");
  ASSERT_TRUE(s.vacuum_force_min_n.has_value());
  EXPECT_NEAR(*s.vacuum_force_min_n, 0.544 * kG * (0.19 + 0.0196) / 0.0392, 1e-9);
}

TEST(Reasons, FixedPoseBesideTheComSaysHowFarAndWhichMoment) {
  GraspProblem p = rolling_pin();
  p.fixed_pose = SurfacePose{0.0, 0.003, 0.0};
  const GraspSolution s = make_solver("lp")->solve(p);
  EXPECT_FALSE(s.feasible);
  EXPECT_FALSE(s.vacuum_force_min_n.has_value());
  EXPECT_TRUE(s.reject_flags & kRejectMoment);
  expect_contains(s.reason, "load case 1 (static gravity): moment " + g4(0.544 * kG * 0.003) + " N m about the cup line");
  expect_contains(s.reason, "0.003 m beside the cup line");
}

}  // namespace
}  // namespace vacgrasp::grasp
