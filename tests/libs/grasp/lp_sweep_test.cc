// The yaw sweep (one GLPK problem re-solved from the previous basis as the
// yaw changes) must give exactly what independent solves give: the solvers'
// pre-scans and grids rely on it.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <vacgrasp/grasp/geometry.hpp>

#include "../../../libs/grasp/src/lp_model.hpp"
#include "fixtures.hpp"

namespace vacgrasp::grasp {
namespace {

// The pre-scan's request: P and the forces free, every load case.
detail::LpRequest position_free_request(const GraspProblem& p, const std::vector<HalfPlane>& edges) {
  detail::LpRequest rq;
  rq.problem = &p;
  rq.cases = effective_load_cases(p);
  rq.position_free = true;
  rq.edges = &edges;
  return rq;
}

TEST(LpYawSweep, MatchesIndependentSolvesAtEveryYaw) {
  std::mt19937 rng(31);
  int optimal = 0, infeasible = 0;
  for (int n = 0; n < 40; ++n) {
    const GraspProblem p = testing::random_problem(rng);
    const std::vector<HalfPlane> edges = edge_half_planes(p.surface_polygon_m);
    detail::LpRequest rq = position_free_request(p, edges);
    std::vector<double> yaws;
    for (int k = 0; k < 24; ++k) {
      const double yaw = -M_PI / 2 + (k + 0.5) * M_PI / 24;
      if (!midpoint_region(edges, p.gripper.cup_radius_m, p.gripper.cup_distance_m, yaw).empty()) yaws.push_back(yaw);
    }
    const std::vector<detail::LpResult> swept = detail::solve_glpk_sweep(rq, yaws);
    ASSERT_EQ(swept.size(), yaws.size());
    for (std::size_t k = 0; k < yaws.size(); ++k) {
      rq.yaw_rad = yaws[k];
      const detail::LpResult alone = detail::solve_glpk(rq);
      ASSERT_EQ(static_cast<int>(swept[k].status), static_cast<int>(alone.status)) << "problem " << n << " yaw " << yaws[k];
      if (alone.status != detail::LpStatus::optimal) {
        ++infeasible;
        continue;
      }
      ++optimal;
      EXPECT_NEAR(swept[k].force_n, alone.force_n, 1e-9 * std::max(1.0, alone.force_n)) << "problem " << n;
      // The full solution the ipopt solver warm-starts from is present.
      EXPECT_EQ(swept[k].columns.size(), alone.columns.size());
      EXPECT_EQ(swept[k].row_duals.size(), alone.row_duals.size());
    }
  }
  EXPECT_GT(optimal, 100);
  EXPECT_GT(infeasible, 10);
}

TEST(LpYawSweep, DualsFollowGlpksSignConventionForTheWarmStart) {
  // The ipopt solver maps GLPK's row duals pi and reduced costs d onto its
  // multipliers assuming c = A' pi + d column by column. F_v costs 1 and
  // appears only in each case's force-z row (coefficient 2): 1 = 2 pi_z + d.
  GraspProblem p = testing::rolling_pin(ContactModel::ring);
  p.surface_polygon_m = testing::rectangle(0.08, 0.05);
  p.com_scs_m = {0.01, -0.004, -0.03};
  const std::vector<HalfPlane> edges = edge_half_planes(p.surface_polygon_m);
  const detail::LpRequest rq = position_free_request(p, edges);
  const auto results = detail::solve_glpk_sweep(rq, {-0.3, 0.0, 0.2});
  for (const detail::LpResult& r : results) {
    ASSERT_EQ(static_cast<int>(r.status), static_cast<int>(detail::LpStatus::optimal));
    // F_v's reduced cost: its only cost is 1; it appears in the force-z row (coefficient 2).
    ASSERT_FALSE(r.column_duals.empty());
    EXPECT_NEAR(r.columns[0], r.force_n, 1e-12);
    EXPECT_NEAR(1.0, 2.0 * r.row_duals[2] + r.column_duals[0], 1e-9);
  }
}

}  // namespace
}  // namespace vacgrasp::grasp
