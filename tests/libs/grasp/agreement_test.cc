// The two solvers on 500 random problems (5 shards of 100, so ctest can run
// them in parallel): same outcome, F_v,min within 1e-3 N.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <vacgrasp/grasp/solver.hpp>

#include "fixtures.hpp"

namespace vacgrasp::grasp {
namespace {

class Agreement : public ::testing::TestWithParam<int> {};

TEST_P(Agreement, LpAndIpoptAgreeOnRandomProblems) {
  const auto lp = make_solver("lp");
  const auto ipopt = make_solver("ipopt");
  SolveOptions fast;
  fast.yaw_samples = 36;
  std::mt19937 rng(2024 + GetParam());
  int with_pose = 0, without = 0;
  for (int n = 0; n < 100; ++n) {
    const int i = GetParam() * 100 + n;
    const GraspProblem p = testing::random_problem(rng);
    const GraspSolution a = lp->solve(p, fast);
    const GraspSolution b = ipopt->solve(p, fast);
    ASSERT_EQ(a.vacuum_force_min_n.has_value(), b.vacuum_force_min_n.has_value())
        << "problem " << i << ": lp '" << a.reason << "' ipopt '" << b.reason << "'";
    if (!a.vacuum_force_min_n) {
      ++without;
      EXPECT_EQ(a.reject_flags, b.reject_flags) << i;
      continue;
    }
    ++with_pose;
    EXPECT_NEAR(*a.vacuum_force_min_n, *b.vacuum_force_min_n, 1e-3)
        << "problem " << i << " (" << to_string(p.gripper.contact_model) << ", " << p.load_cases.size() << " cases)";
    // Same feasibility unless F_v,min sits within the tolerance of a level.
    bool near_level = false;
    for (const VacuumLevel& l : p.gripper.vacuum_levels)
      near_level |= std::abs(l.force_n - *a.vacuum_force_min_n) < 1e-3;
    if (!near_level) {
      EXPECT_EQ(a.feasible, b.feasible) << i;
    }
  }
  EXPECT_GT(with_pose, 30);  // each shard exercises both outcomes
  EXPECT_GT(without, 4);
}

INSTANTIATE_TEST_SUITE_P(FiveHundredProblems, Agreement, ::testing::Range(0, 5));

}  // namespace
}  // namespace vacgrasp::grasp
