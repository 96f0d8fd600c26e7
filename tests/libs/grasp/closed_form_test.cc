// The fixed-pose LP against closed forms of the mechanics, and its backends
// (closed form, GLPK, Clp, one joint LP) against each other.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <vacgrasp/grasp/fixed_pose.hpp>
#include <vacgrasp/grasp/geometry.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include "fixtures.hpp"

namespace vacgrasp::grasp {
namespace {

using testing::kG;
using testing::rolling_pin;

double force_at(const GraspProblem& p, SurfacePose pose, LpBackend backend = LpBackend::automatic) {
  const FixedPoseForce f = min_vacuum_force(p, pose, backend);
  EXPECT_TRUE(f.feasible) << f.reason;
  return f.vacuum_force_min_n;
}

TEST(ClosedForm, CentredGripperNeedsHalfTheWeightPerCup) {
  for (double mass : {0.1, 0.544, 3.0}) {
    GraspProblem p = rolling_pin();
    p.mass_kg = mass;
    for (LpBackend b : {LpBackend::closed_form, LpBackend::glpk, LpBackend::clp}) {
      EXPECT_NEAR(force_at(p, {0, 0, 0}, b), mass * kG / 2, 1e-6 * mass * kG);
    }
  }
}

TEST(ClosedForm, OffsetAlongTheCupLineFollowsTheLeverRule) {
  // F_v = m g (x_v + d/2) / d, also beyond d/2 (N has no upper bound).
  GraspProblem p = rolling_pin();
  const double d = p.gripper.cup_distance_m, w = p.mass_kg * kG;
  for (double x : {0.0, 0.005, 0.0196, 0.03, 0.04, 0.1, -0.04}) {
    const double expected = w * (std::abs(x) + d / 2) / d;
    for (LpBackend b : {LpBackend::closed_form, LpBackend::glpk, LpBackend::clp}) {
      EXPECT_NEAR(force_at(p, {x, 0, 0}, b), expected, 1e-6 * expected) << "x_v " << x;
    }
  }
  // Along y with the cup line along y: the same rule.
  p.surface_polygon_m = testing::rectangle(0.012, 0.2);
  EXPECT_NEAR(force_at(p, {0, 0.04, M_PI / 2}), w * (0.04 + d / 2) / d, 1e-9);
}

TEST(ClosedForm, TableIIIRollingPinOptimumNeeds2p67NewtonPerCup) {
  const GraspProblem p = rolling_pin();
  for (const std::string solver : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(solver)->solve(p);
    ASSERT_TRUE(s.feasible) << s.reason;
    EXPECT_NEAR(*s.vacuum_force_min_n, 2.67, 0.01 * 2.67) << solver;
    EXPECT_NEAR(s.pose->x_m, 0.0, 1e-6);
    EXPECT_NEAR(s.pose->y_m, 0.0, 1e-6);
    EXPECT_EQ(s.vacuum_level->name, "I");  // Table III row 1: holds at 0.6 bar
  }
}

TEST(ClosedForm, TableIIIRollingPinMovedFourCentimetresNeeds8p13NewtonPerCup) {
  GraspProblem p = rolling_pin();
  p.fixed_pose = SurfacePose{0.04, 0.0, 0.0};
  const GraspSolution s = make_solver("lp")->solve(p);
  ASSERT_TRUE(s.feasible) << s.reason;
  EXPECT_NEAR(*s.vacuum_force_min_n, 8.13, 0.01 * 8.13);
  EXPECT_EQ(s.vacuum_level->name, "III");  // 8.11 N > 8 N: only 1.4 bar holds, as in Table III row 2
}

// Schmalz load case II: horizontal acceleration a, friction mu, two cups:
// 2 F_v >= m (g + a / mu) with the friction cone. The pyramid of eq. 6 is
// inscribed in the cone (half-width mu N / sqrt 2 per SCS axis), so along an
// SCS axis it needs sqrt 2 times the friction share, and along the diagonal
// it matches the cone exactly. COM in the surface plane: no tipping moment.
TEST(ClosedForm, SchmalzLoadCaseTwoHoldsWithThePyramidsSqrtTwo) {
  GraspProblem p = rolling_pin();
  p.surface_polygon_m = testing::rectangle(0.1, 0.1);
  p.com_scs_m = {0, 0, 0};
  const double m = p.mass_kg, mu = p.gripper.friction;
  for (ContactModel model : {ContactModel::point, ContactModel::ring}) {
    p.gripper.contact_model = model;
    for (double a : {1.0, 5.0, 20.0}) {
      p.load_cases = {LoadCase::gravity({0, 0, -kG}, {a, 0, 0})};
      const double along_axis = 2 * force_at(p, {0, 0, 0});
      EXPECT_NEAR(along_axis, m * (kG + std::sqrt(2.0) * a / mu), 1e-6) << "a " << a;
      EXPECT_GE(along_axis, m * (kG + a / mu));  // never less than Schmalz
      p.load_cases = {LoadCase::gravity({0, 0, -kG}, {a / std::sqrt(2.0), a / std::sqrt(2.0), 0})};
      EXPECT_NEAR(2 * force_at(p, {0, 0, 0}), m * (kG + a / mu), 1e-6) << "diagonal a " << a;
    }
  }
}

TEST(ClosedForm, TiltAboutTheCupLineIsInfeasibleWithPointContactsButNotWithTheRing) {
  GraspProblem p = rolling_pin();
  p.load_cases = {LoadCase::tilt_x(30)};
  const FixedPoseForce point = min_vacuum_force(p, {0, 0, 0});
  EXPECT_FALSE(point.feasible);
  EXPECT_NE(point.reason.find("about the cup line"), std::string::npos) << point.reason;
  p.gripper.contact_model = ContactModel::ring;
  const FixedPoseForce ring = min_vacuum_force(p, {0, 0, 0});
  ASSERT_TRUE(ring.feasible) << ring.reason;
  EXPECT_GT(ring.vacuum_force_min_n, 11.0);  // at the centre even 1.4 bar is short...
  // ...but the optimal ring pose (cups across the pin, touching both sides)
  // needs between 8 and 11 N: Table III row 3, held only at 1.4 bar.
  const GraspSolution best = make_solver("lp")->solve(p);
  ASSERT_TRUE(best.feasible) << best.reason;
  EXPECT_GT(*best.vacuum_force_min_n, 8.0);
  EXPECT_EQ(best.vacuum_level->name, "III");
}

// The reductions of docs/model.md against the LP itself on random poses.
TEST(FixedPoseLp, ClosedFormsGlpkAndClpAgreeOnRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  int compared = 0, infeasible = 0;
  for (int i = 0; i < 300; ++i) {
    GraspProblem p = testing::random_problem(rng);
    if (i % 3 == 0) p.gripper.friction = 0.0;  // friction-free corner cases
    if (i % 5 == 1) p.gripper.friction = 0.03;  // slippery: large forces, wide brackets
    SurfacePose pose{(u(rng) - 0.5) * 0.05, (u(rng) - 0.5) * 0.05, (u(rng) - 0.5) * M_PI};
    if (p.gripper.contact_model == ContactModel::point && i % 2 == 0) {
      // Put the cup line through the first case's pierce point so the point model is feasible.
      const Vec3 fe = external_force_n(p, effective_load_cases(p)[0]);
      const Vec2 q{p.com_scs_m.x - p.com_scs_m.z * fe.x / fe.z, p.com_scs_m.y - p.com_scs_m.z * fe.y / fe.z};
      const double t = 0.03 * (u(rng) - 0.5);
      pose = {q.x + t * std::cos(pose.yaw_rad), q.y + t * std::sin(pose.yaw_rad), pose.yaw_rad};
      p.load_cases.resize(1);
    }
    const FixedPoseForce exact = min_vacuum_force(p, pose, LpBackend::closed_form);
    const FixedPoseForce glpk = min_vacuum_force(p, pose, LpBackend::glpk);
    const FixedPoseForce clp = min_vacuum_force(p, pose, LpBackend::clp);
    ASSERT_EQ(exact.feasible, clp.feasible) << i << " " << exact.reason << " | " << clp.reason;
    ASSERT_EQ(glpk.feasible, clp.feasible) << i;
    if (!exact.feasible) {
      ++infeasible;
      continue;
    }
    ++compared;
    const double tol = 1e-6 * std::max(1.0, clp.vacuum_force_min_n);
    EXPECT_NEAR(exact.vacuum_force_min_n, clp.vacuum_force_min_n, tol) << i;
    EXPECT_NEAR(glpk.vacuum_force_min_n, clp.vacuum_force_min_n, tol) << i;
    EXPECT_EQ(exact.binding_case, clp.binding_case) << i;
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(infeasible, 10);
}

TEST(FixedPoseLp, RingReductionStaysExactWhenLowFrictionNeedsHugeForces) {
  // mu = 0.02 and a sideways load: F_v,min is dozens of times the weight and
  // N_1 - N_2 far beyond the initial bracket of the reduction.
  GraspProblem p = rolling_pin(ContactModel::ring);
  p.surface_polygon_m = testing::rectangle(0.1, 0.1);
  p.gripper.friction = 0.02;
  p.com_scs_m = {0.01, 0.004, -0.05};
  p.load_cases = {LoadCase::gravity({0, 0, -kG}, {6.0, -2.0, 0.0})};
  for (double yaw : {0.0, 0.4, 1.3}) {
    const double exact = force_at(p, {0.005, -0.003, yaw}, LpBackend::closed_form);
    const double glpk = force_at(p, {0.005, -0.003, yaw}, LpBackend::glpk);
    EXPECT_GT(exact, 10 * p.mass_kg * kG);
    EXPECT_NEAR(exact, glpk, 1e-6 * glpk) << yaw;
  }
}

TEST(FixedPoseLp, SharedVacuumEqualsTheLargestPerCaseForce) {
  // One LP with every case sharing F_v gives max_k F_k (the monotonicity argument of fixed_pose.hpp).
  GraspProblem p = rolling_pin(ContactModel::ring);
  p.load_cases = {LoadCase::tilt_x(0), LoadCase::tilt_x(20), LoadCase::gravity({0, 0, -kG}, {2, 1, 3})};
  const FixedPoseForce f = min_vacuum_force(p, {0.01, 0.0, 0.1}, LpBackend::closed_form);
  ASSERT_TRUE(f.feasible);
  double largest = 0;
  for (const CaseForce& c : f.cases) largest = std::max(largest, c.force_min_n);
  EXPECT_DOUBLE_EQ(f.vacuum_force_min_n, largest);
  // The joint LP of all cases, via the optimiser's fixed-pose path with Clp:
  p.fixed_pose = SurfacePose{0.01, 0.0, 0.1};
  EXPECT_NEAR(min_vacuum_force(p, *p.fixed_pose, LpBackend::clp).vacuum_force_min_n, largest, 1e-6);
}

TEST(Geometry, DiskInConvexPolygonMeansCentreAtLeastRadiusInsideEveryEdge) {
  const auto poly = testing::rectangle(0.05, 0.02);
  const auto edges = edge_half_planes(poly);
  EXPECT_NEAR(disk_clearance_m(edges, {0, 0}, 0.01), 0.01, 1e-12);
  EXPECT_NEAR(disk_clearance_m(edges, {0.045, 0}, 0.01), -0.005, 1e-12);
  // The midpoint region at yaw 0: |x| <= 0.05 - r - d/2, |y| <= 0.02 - r.
  const auto region = midpoint_region(edges, 0.01, 0.04, 0.0);
  double max_x = 0, max_y = 0;
  for (const Vec2& v : region) { max_x = std::max(max_x, v.x); max_y = std::max(max_y, v.y); }
  EXPECT_NEAR(max_x, 0.02, 1e-12);
  EXPECT_NEAR(max_y, 0.01, 1e-12);
  EXPECT_TRUE(midpoint_region(edges, 0.01, 0.04, M_PI / 2).empty());  // 0.06 m of cups across 0.04 m
}

}  // namespace
}  // namespace vacgrasp::grasp
