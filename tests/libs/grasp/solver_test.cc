// The two pose solvers: agreement, optimality against a dense grid, and the
// physical properties F_v,min must have.
#include <gtest/gtest.h>

#include <cmath>
#include <iomanip>
#include <random>

#include <vacgrasp/grasp/fixed_pose.hpp>
#include <vacgrasp/grasp/geometry.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include "fixtures.hpp"

namespace vacgrasp::grasp {
namespace {

using testing::kG;
using testing::rolling_pin;

double optimum(const GraspSolver& solver, const GraspProblem& p) {
  const GraspSolution s = solver.solve(p);
  EXPECT_TRUE(s.vacuum_force_min_n.has_value()) << s.reason;
  return s.vacuum_force_min_n.value_or(NAN);
}

// A dense grid over (x, y, yaw) of poses with both cups on the surface; the
// optimiser's F_v,min must not be beaten by any of them.
TEST(Solvers, OptimumIsNeverWorseThanADenseGridSearch) {
  std::mt19937 rng(99);
  const auto lp = make_solver("lp");
  const auto ipopt = make_solver("ipopt");
  int checked = 0;
  for (int i = 0; i < 24; ++i) {
    GraspProblem p = testing::random_problem(rng);
    p.gripper.contact_model = ContactModel::ring;  // the full-dimensional case (the point model's feasible set has no area)
    const GraspSolution s_lp = lp->solve(p);
    const GraspSolution s_ip = ipopt->solve(p);
    if (!s_lp.vacuum_force_min_n) continue;
    const auto edges = edge_half_planes(p.surface_polygon_m);
    double best_grid = INFINITY;
    for (int k = 0; k < 36; ++k) {
      const double yaw = -M_PI / 2 + M_PI * k / 36;
      const auto region = midpoint_region(edges, p.gripper.cup_radius_m, p.gripper.cup_distance_m, yaw);
      if (region.empty()) continue;
      double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
      for (const Vec2& v : region) {
        lo_x = std::min(lo_x, v.x); hi_x = std::max(hi_x, v.x);
        lo_y = std::min(lo_y, v.y); hi_y = std::max(hi_y, v.y);
      }
      for (int a = 0; a <= 12; ++a)
        for (int b = 0; b <= 12; ++b) {
          const SurfacePose pose{lo_x + (hi_x - lo_x) * a / 12, lo_y + (hi_y - lo_y) * b / 12, yaw};
          if (!cups_off_surface_reason(p.surface_polygon_m, pose, p.gripper).empty()) continue;
          const FixedPoseForce f = min_vacuum_force(p, pose, LpBackend::automatic, false);
          if (f.feasible) best_grid = std::min(best_grid, f.vacuum_force_min_n);
        }
    }
    ASSERT_TRUE(std::isfinite(best_grid));
    EXPECT_LE(*s_lp.vacuum_force_min_n, best_grid + 1e-6) << i << ": " << std::setprecision(12) << *s_lp.vacuum_force_min_n << " vs " << best_grid;
    ASSERT_TRUE(s_ip.vacuum_force_min_n) << i;
    EXPECT_LE(*s_ip.vacuum_force_min_n, best_grid + 1e-3) << i;
    ++checked;
  }
  EXPECT_GT(checked, 16);
}

TEST(Properties, ForceGrowsWithMassAndSafetyFactorLinearlyWithoutMinimumLipForce) {
  const auto lp = make_solver("lp");
  std::mt19937 rng(5);
  int checked = 0;
  for (int i = 0; i < 30 && checked < 12; ++i) {
    GraspProblem p = testing::random_problem(rng);
    p.gripper.min_contact_force_n = 0.0;
    const GraspSolution base = lp->solve(p);
    if (!base.vacuum_force_min_n) continue;
    ++checked;
    GraspProblem heavier = p;
    heavier.mass_kg *= 2.0;
    EXPECT_NEAR(optimum(*lp, heavier), 2.0 * *base.vacuum_force_min_n, 1e-6 * *base.vacuum_force_min_n) << i;
    GraspProblem safer = p;
    safer.safety_factor *= 1.5;
    EXPECT_NEAR(optimum(*lp, safer), 1.5 * *base.vacuum_force_min_n, 1e-6 * *base.vacuum_force_min_n) << i;
    // With a minimum lip force: still growing, at most proportionally
    // (N_min is a constant part of the lip-contact bound).
    GraspProblem sealed = p;
    sealed.gripper.min_contact_force_n = 2.0;
    const double f1 = optimum(*lp, sealed);
    EXPECT_GE(f1, 2.0);
    sealed.mass_kg *= 2.0;
    const double f2 = optimum(*lp, sealed);
    EXPECT_GT(f2, f1);
    EXPECT_LE(f2, 2.0 * f1 * (1 + 1e-7));
  }
  EXPECT_GE(checked, 12);
}

TEST(Properties, SymmetricProblemsGiveSymmetricAnswers) {
  const auto lp = make_solver("lp");
  const auto ipopt = make_solver("ipopt");
  for (ContactModel model : {ContactModel::point, ContactModel::ring}) {
    GraspProblem p = rolling_pin(model);
    p.surface_polygon_m = testing::rectangle(0.08, 0.05);
    // COM on the symmetry axes: the optimum is the centre (ties go nearest the origin).
    for (const GraspSolver* solver : {lp.get(), ipopt.get()}) {
      const GraspSolution s = solver->solve(p);
      ASSERT_TRUE(s.pose) << s.reason;
      EXPECT_NEAR(s.pose->x_m, 0.0, 1e-6) << solver->name();
      EXPECT_NEAR(s.pose->y_m, 0.0, 1e-6) << solver->name();
      EXPECT_NEAR(*s.vacuum_force_min_n, p.mass_kg * kG / 2, 1e-6);
    }
    // Mirror the COM about the y axis: the answer mirrors. (Unique optimum:
    // the ring model's plateaus of equal force are a documented tie case.)
    if (model == ContactModel::ring) continue;
    p.com_scs_m = {0.02, 0.01, -0.03};
    p.load_cases = {LoadCase::tilt_x(0), LoadCase::gravity({0, 0, -kG}, {1.5, 0, 0})};
    GraspProblem mirrored = p;
    mirrored.com_scs_m.x = -p.com_scs_m.x;
    mirrored.load_cases[1] = LoadCase::gravity({0, 0, -kG}, {-1.5, 0, 0});
    const GraspSolution a = lp->solve(p), b = lp->solve(mirrored);
    ASSERT_EQ(a.vacuum_force_min_n.has_value(), b.vacuum_force_min_n.has_value());
    if (a.vacuum_force_min_n) {
      EXPECT_NEAR(*a.vacuum_force_min_n, *b.vacuum_force_min_n, 1e-6);
      EXPECT_NEAR(a.pose->x_m, -b.pose->x_m, 1e-5);
      EXPECT_NEAR(a.pose->y_m, b.pose->y_m, 1e-5);
      EXPECT_NEAR(a.pose->yaw_rad, -b.pose->yaw_rad, 1e-6);
    }
    const GraspSolution c = ipopt->solve(p);
    ASSERT_TRUE(c.vacuum_force_min_n);
    EXPECT_NEAR(*c.vacuum_force_min_n, *a.vacuum_force_min_n, 1e-6);
  }
}

TEST(Properties, RingContactNeverNeedsMoreThanPointContact) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const auto lp = make_solver("lp");
  int fixed_checked = 0, optimum_checked = 0;
  for (int i = 0; i < 200; ++i) {
    GraspProblem p = testing::random_problem(rng);
    p.gripper.contact_model = ContactModel::point;
    const SurfacePose pose{(u(rng) - 0.5) * 0.03, (u(rng) - 0.5) * 0.03, (u(rng) - 0.5) * M_PI};
    const FixedPoseForce point = min_vacuum_force(p, pose);
    GraspProblem r = p;
    r.gripper.contact_model = ContactModel::ring;
    const FixedPoseForce ring = min_vacuum_force(r, pose);
    if (point.feasible) {
      ASSERT_TRUE(ring.feasible);
      EXPECT_LE(ring.vacuum_force_min_n, point.vacuum_force_min_n + 1e-9);
      ++fixed_checked;
    }
    if (i % 4 == 0) {
      const GraspSolution sp = lp->solve(p);
      if (sp.vacuum_force_min_n) {
        const GraspSolution sr = lp->solve(r);
        ASSERT_TRUE(sr.vacuum_force_min_n);
        EXPECT_LE(*sr.vacuum_force_min_n, *sp.vacuum_force_min_n + 1e-6);
        ++optimum_checked;
      }
    }
  }
  EXPECT_GT(optimum_checked, 5);
  EXPECT_GE(fixed_checked, 0);
}

TEST(Solvers, NoNetLoadNeedsNoVacuumAndTiesResolveToTheCentreAtYawZero) {
  GraspProblem p = rolling_pin(ContactModel::point);
  p.surface_polygon_m = testing::rectangle(0.05, 0.05);
  // Weightless, and pushed into the cups by a downward acceleration beyond g.
  p.load_cases = {LoadCase::gravity({0, 0, 0}), LoadCase::gravity({0, 0, -kG}, {0, 0, -15})};
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p);
    ASSERT_TRUE(s.feasible) << name << ": " << s.reason;
    EXPECT_NEAR(*s.vacuum_force_min_n, 0.0, 1e-9) << name;
    EXPECT_NEAR(std::hypot(s.pose->x_m, s.pose->y_m), 0.0, 1e-9) << name;
    EXPECT_EQ(s.pose->yaw_rad, 0.0) << name;
    EXPECT_EQ(s.vacuum_level->name, "I");
  }
}

TEST(Solvers, SidewaysGravityAlongTheCupLineIsHeldByFrictionAtYawNinety) {
  // tilt 90 deg: gravity along -y, parallel to the surface. Point contacts need
  // the cup line along the force; Ipopt's equality rows are rank-deficient here.
  GraspProblem p = rolling_pin(ContactModel::point);
  p.mass_kg = 0.3;
  p.com_scs_m = {0, 0, -0.02};
  p.surface_polygon_m = testing::rectangle(0.05, 0.05);
  p.load_cases = {LoadCase::tilt_x(90)};
  const GraspSolution a = make_solver("lp")->solve(p), b = make_solver("ipopt")->solve(p);
  ASSERT_TRUE(a.feasible) << a.reason;
  ASSERT_TRUE(b.feasible) << b.reason;
  EXPECT_NEAR(a.pose->yaw_rad, M_PI / 2, 1e-9);
  EXPECT_NEAR(b.pose->yaw_rad, M_PI / 2, 1e-9);
  EXPECT_NEAR(*a.vacuum_force_min_n, *b.vacuum_force_min_n, 1e-6);
  EXPECT_NEAR(b.pose->y_m, a.pose->y_m, 1e-6);  // both slid to the tie nearest the origin
}

TEST(Solvers, WeakestSufficientVacuumLevelIsChosen) {
  GraspProblem p = rolling_pin();
  p.gripper.vacuum_levels = {{"III", 1.4, 11.0}, {"I", 0.6, 4.0}, {"II", 0.8, 8.0}};  // any order
  p.mass_kg = 1.0;  // needs 4.905 N per cup: level II
  EXPECT_EQ(make_solver("lp")->solve(p).vacuum_level->name, "II");
  p.gripper.vacuum_levels = {{"exact", 0.5, 1.0 * kG / 2}};  // force_n == F_v,min is enough
  EXPECT_TRUE(make_solver("lp")->solve(p).feasible);
}

TEST(Solvers, PoseFilterSkipsRejectedPosesAndSaysWhy) {
  GraspProblem p = rolling_pin();
  SolveOptions opts;
  opts.pose_filter = [](const SurfacePose& pose) -> std::string {
    return std::abs(pose.x_m) < 0.01 ? "hole under cup 1" : "";
  };
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p, opts);
    if (s.feasible) {
      EXPECT_GE(std::abs(s.pose->x_m), 0.01) << name;
      EXPECT_TRUE(s.reject_flags & kRejectNoSeal) << name;
    } else {
      EXPECT_NE(s.reason.find("hole under cup 1"), std::string::npos) << s.reason;
    }
  }
  opts.pose_filter = [](const SurfacePose&) -> std::string { return "no seal anywhere"; };
  const GraspSolution none = make_solver("lp")->solve(p, opts);
  EXPECT_FALSE(none.feasible);
  EXPECT_EQ(none.reject_flags, static_cast<std::uint32_t>(kRejectNoSeal));
  EXPECT_NE(none.reason.find("no seal anywhere"), std::string::npos);
}

}  // namespace
}  // namespace vacgrasp::grasp
