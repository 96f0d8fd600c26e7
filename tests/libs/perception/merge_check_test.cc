// merge_check.cc's helpers on their own.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "merge_check.hpp"

namespace vd = vacgrasp::perception::detail;

namespace {

// The normal equations of the 3x3 top-view window as find_patches() sums them:
// cells of `occupied` (bit da + 1 + 3 (db + 1)), heights h, cell size `cell`.
void window_sums(unsigned occupied, const double (&h)[9], double cell, Eigen::Matrix3d& A, Eigen::Vector3d& rhs) {
  double s = 0, sx = 0, sy = 0, sh = 0, sxx = 0, sxy = 0, syy = 0, sxh = 0, syh = 0;
  for (int db = -1; db <= 1; ++db)
    for (int da = -1; da <= 1; ++da) {
      const int bit = da + 1 + 3 * (db + 1);
      if (!(occupied >> bit & 1u)) continue;
      const double x = da * cell, y = db * cell, z = h[bit];
      s += 1; sx += x; sy += y; sh += z; sxx += x * x; sxy += x * y; syy += y * y; sxh += x * z; syh += y * z;
    }
  A << s, sx, sy, sx, sxx, sxy, sy, sxy, syy;
  rhs = Eigen::Vector3d(sh, sxh, syh);
}

}  // namespace

// Every occupancy of 5..9 cells (the full window the fast path, most others the
// LDLT), random heights and cell sizes: the slope is the LDLT's, compared with ==.
TEST(MergeCheck, CellPlaneSlopeIsWhatTheLdltSolveGives) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> height(-0.05, 0.4), cell(0.002, 0.02);
  int symmetric = 0, tested = 0;
  for (unsigned occupied = 0; occupied < 512; ++occupied) {
    if (__builtin_popcount(occupied) < 5) continue;
    for (int trial = 0; trial < 40; ++trial) {
      double h[9];
      for (double& v : h) v = height(rng);
      Eigen::Matrix3d A;
      Eigen::Vector3d rhs;
      window_sums(occupied, h, cell(rng), A, rhs);
      if (std::abs(A.determinant()) < 1e-18) continue;
      const Eigen::Vector3d c = A.ldlt().solve(rhs);
      const Eigen::Vector2d slope = vd::cell_plane_slope(A, rhs);
      ASSERT_EQ(slope(0), c(1)) << "occupancy " << occupied << " trial " << trial;
      ASSERT_EQ(slope(1), c(2)) << "occupancy " << occupied << " trial " << trial;
      ++tested;
      if (A(0, 1) == 0 && A(0, 2) == 0 && A(1, 2) == 0) ++symmetric;
    }
  }
  EXPECT_GT(tested, 10000);
  EXPECT_GE(symmetric, 40);  // the full window at least: the fast path was exercised
}
