// merge_check.cc's helpers on their own.
#include <cmath>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "internal.hpp"
#include "merge_check.hpp"

namespace vd = vacgrasp::perception::detail;
namespace vp = vacgrasp::perception;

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

// cell_slope_within() decides as std::hypot(cell_plane_slope()) <= tan_max does:
// every occupancy of 5..9 cells, cell sizes of 2..20 mm, heights up to a metre,
// random planes with slopes spread around the limit (many within 1e-6 of it,
// some exactly on it) plus noise of 0..2 mm, and flat, tilted and noisy windows.
// Also measured: the largest difference between a cofactor solve
// (Eigen's 3x3 inverse) and the LDLT's slope magnitude, which must be far
// below kSlopeAgreement for the early decision to be the LDLT's.
TEST(MergeCheck, CellSlopeWithinIsTheLdltDecision) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> base(-0.05, 1.0), cell(0.002, 0.02), unit(0.0, 1.0), angle(0.0, 2 * M_PI);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double tan_max = std::tan(15.0 * M_PI / 180.0);
  int tested = 0, near = 0;
  double worst = 0;
  for (unsigned occupied = 0; occupied < 512; ++occupied) {
    if (__builtin_popcount(occupied) < 5) continue;
    for (int trial = 0; trial < 200; ++trial) {
      const double cs = cell(rng);
      // Slope magnitude: around the limit (a quarter within 1e-6 of it, a few
      // exactly at it), else anywhere in 0..2 tan_max.
      double slope = 2 * tan_max * unit(rng);
      if (trial % 4 == 0) slope = tan_max * (1 + 1e-6 * gauss(rng));
      if (trial % 50 == 1) slope = tan_max;
      const double dir = angle(rng), h0 = base(rng);
      const double noise = trial % 3 == 0 ? 0.0 : 0.002 * unit(rng);
      double h[9];
      for (int db = -1; db <= 1; ++db)
        for (int da = -1; da <= 1; ++da)
          h[da + 1 + 3 * (db + 1)] =
              h0 + slope * cs * (da * std::cos(dir) + db * std::sin(dir)) + noise * gauss(rng);
      Eigen::Matrix3d A;
      Eigen::Vector3d rhs;
      window_sums(occupied, h, cs, A, rhs);
      if (std::abs(A.determinant()) < 1e-18) continue;
      const Eigen::Vector2d ldlt = vd::cell_plane_slope(A, rhs);
      const bool want = std::hypot(ldlt(0), ldlt(1)) <= tan_max;
      ASSERT_EQ(vd::cell_slope_within(A, rhs, tan_max), want) << "occupancy " << occupied << " trial " << trial;
      const Eigen::Vector3d cof = A.inverse() * rhs;
      worst = std::max(worst, std::abs(std::hypot(cof(1), cof(2)) - std::hypot(ldlt(0), ldlt(1))));
      near += std::abs(std::hypot(ldlt(0), ldlt(1)) - tan_max) <= vd::kSlopeAgreement;
      ++tested;
    }
  }
  EXPECT_GT(tested, 50000);
  EXPECT_GT(near, 1000);  // the fallback was exercised
  EXPECT_LT(worst, 1e-3 * vd::kSlopeAgreement) << "largest cofactor vs LDLT slope difference " << worst;
  std::printf("cofactor vs LDLT slope magnitude: largest difference %.3g over %d windows (%d near the limit)\n", worst,
              tested, near);
}

// The diagonal windows (all 9 cells, or any occupancy symmetric about its cell)
// that cell_slope_within() decides from the sum of the slope's squares: the
// same decision as std::hypot(cell_plane_slope()) <= tan_max for slopes spread
// over 0..2 tan_max, within 1e-12..1e-6 (relative) of the limit on both sides,
// exactly on it, tiny (underflowing squares) and huge (overflowing ones).
TEST(MergeCheck, DiagonalSlopeDecisionIsTheHypots) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> base(-0.05, 1.0), cell(0.002, 0.02), unit(0.0, 1.0), angle(0.0, 2 * M_PI);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const double tan_max = std::tan(15.0 * M_PI / 180.0);
  const unsigned symmetric_masks[] = {511u, 0b101111101u, 0b111101111u, 0b010111010u, 0b101010101u | 0b000010000u};
  int tested = 0;
  for (unsigned occupied : symmetric_masks)
    for (int trial = 0; trial < 40000; ++trial) {
      // A window's sums are exactly symmetric only when they cancel exactly
      // (-c - c - c + c + c + c is 0 only if 3c is exact): half the cells are
      // multiples of 2^-12 m, which always cancel; the others when they do.
      const double cs = trial % 2 ? cell(rng) : std::ldexp(std::round(cell(rng) * 4096), -12);
      double slope = 2 * tan_max * unit(rng);
      const int kind = trial / 2 % 8;  // every kind with both kinds of cell
      if (kind == 1) slope = tan_max * (1 + std::pow(10.0, -12 + 6 * unit(rng)) * (unit(rng) < 0.5 ? -1 : 1));
      if (kind == 2) slope = tan_max;
      if (kind == 3) slope = 1e-170 * unit(rng);
      if (kind == 4) slope = 1e160 * (1 + unit(rng));
      const double dir = angle(rng), h0 = kind == 4 ? 0.0 : base(rng);
      const double noise = kind >= 1 && kind <= 4 ? 0.0 : 0.002 * unit(rng);
      double h[9];
      for (int db = -1; db <= 1; ++db)
        for (int da = -1; da <= 1; ++da)
          h[da + 1 + 3 * (db + 1)] = h0 + slope * cs * (da * std::cos(dir) + db * std::sin(dir)) + noise * gauss(rng);
      Eigen::Matrix3d A;
      Eigen::Vector3d rhs;
      window_sums(occupied, h, cs, A, rhs);
      if (!(A(0, 1) == 0 && A(0, 2) == 0 && A(1, 2) == 0)) continue;  // not diagonal: the other tests' case
      const Eigen::Vector2d c = vd::cell_plane_slope(A, rhs);
      const bool want = std::hypot(c(0), c(1)) <= tan_max;
      ASSERT_EQ(vd::cell_slope_within(A, rhs, tan_max), want) << "occupancy " << occupied << " trial " << trial;
      ++tested;
    }
  EXPECT_GE(tested, 100000);  // at least the 2^-12 m cells of the five occupancies
}

namespace {

// Points of boxes seen from above and from the front (y = y_front), table z = 0,
// sampled every `s` metres with a little depth noise: what analyse_merge gets of
// one cluster. Each point's object in `owner`.
struct StackPoints {
  std::vector<Eigen::Vector3f> pts;
  std::vector<int> owner;
  std::mt19937 rng{3};
  std::normal_distribution<double> noise{0.0, 0.0007};
  void add(double x, double y, double z, int o) {
    pts.emplace_back(static_cast<float>(x), static_cast<float>(y), static_cast<float>(z + noise(rng)));
    owner.push_back(o);
  }
  // A flat top at height z over [x0, x1) x [y0, y1).
  void top(double x0, double x1, double y0, double y1, double z, int o, double s) {
    for (double y = y0 + 0.5 * s; y < y1; y += s)
      for (double x = x0 + 0.5 * s; x < x1; x += s) add(x, y, z, o);
  }
  // A front wall in the plane y = y_front over [x0, x1), from z0 up to z1.
  void wall(double x0, double x1, double y_front, double z0, double z1, int o, double s) {
    for (double z = z0 + 0.5 * s; z < z1; z += s)
      for (double x = x0 + 0.5 * s; x < x1; x += s) pts.emplace_back(static_cast<float>(x), static_cast<float>(y_front), static_cast<float>(z)), owner.push_back(o);
  }
};

vp::Plane table_z0() {
  vp::Plane t;
  t.normal = Eigen::Vector3d(0, 0, 1);
  t.d = 0;
  return t;
}

}  // namespace

// test61's objects 12 and 13 (docs/benchmarks.md, merge61): a box 40 mm tall
// stands on a 52 mm box, their fronts flush, and covers the lower top but for a
// 30 mm strip at each side: narrower than a top's 5 x 5 core at 5 mm sampling
// (7.5 mm cells), so without the ledge rule the cluster has one flat top and
// is neither split nor flagged. Each strip still holds a 3 x 3 flat square 40 mm
// below the upper top: the lower level of a stack. The split gives the lower
// box its strips and its front face (the upper box stands on the strips'
// rectangle: flushsplit's rule).
TEST(MergeCheck, ALowerBoxsTopLeftAsNarrowStripsBesideTheBoxOnItIsSplitOff) {
  const double s = 0.005;
  StackPoints sp;
  sp.top(-0.05, 0.05, -0.05, 0.05, 0.092, 1, s);   // the upper box's top
  sp.top(-0.08, -0.05, -0.05, 0.05, 0.052, 0, s);  // the lower top's strips
  sp.top(0.05, 0.08, -0.05, 0.05, 0.052, 0, s);
  sp.wall(-0.05, 0.05, -0.05, 0.052, 0.092, 1, s);  // the upper box's front face
  sp.wall(-0.08, 0.08, -0.05, 0.0, 0.052, 0, s);    // the lower box's, flush below it
  const vd::MergeAnalysis m = vd::analyse_merge(sp.pts, table_z0(), vp::SegmenterConfig{}, true, true);
  ASSERT_EQ(m.parts, 2) << m.reason;
  // Parts are numbered by level, lowest first.
  std::size_t right = 0;
  for (std::size_t i = 0; i < sp.pts.size(); ++i) right += m.part_of_point[i] == sp.owner[i];
  EXPECT_GE(right, sp.pts.size() * 97 / 100) << right << " of " << sp.pts.size() << " points in their box's part; " << m.reason;
}

// The guard: one box whose top has a lip 10 mm wide, 40 mm below it, along its
// sides (a tray's flange, a lid's rim): less than the 3 x 3 cells (22.5 mm) of
// a ledge, so it is the box's own edge and the box stays one part, unflagged.
TEST(MergeCheck, ABoxWithANarrowLipBelowItsTopStaysOneObject) {
  const double s = 0.005;
  StackPoints sp;
  sp.top(-0.05, 0.05, -0.05, 0.05, 0.092, 0, s);
  sp.top(-0.06, -0.05, -0.05, 0.05, 0.052, 0, s);
  sp.top(0.05, 0.06, -0.05, 0.05, 0.052, 0, s);
  sp.wall(-0.05, 0.05, -0.05, 0.052, 0.092, 0, s);
  sp.wall(-0.06, 0.06, -0.05, 0.0, 0.052, 0, s);
  const vd::MergeAnalysis m = vd::analyse_merge(sp.pts, table_z0(), vp::SegmenterConfig{}, true, true);
  EXPECT_EQ(m.parts, 1) << m.reason;
  EXPECT_FALSE(m.merged_suspected) << m.reason;
}

// The other guard: a flat piece of a ledge's size at a full top's own height
// (a bit of the top's edge cut off by a crease) is not a lower level.
TEST(MergeCheck, ALedgeAtTheTopsOwnHeightIsNotASecondObject) {
  const double s = 0.005;
  StackPoints sp;
  sp.top(-0.05, 0.05, -0.05, 0.05, 0.092, 0, s);
  sp.top(0.06, 0.09, -0.05, 0.05, 0.090, 0, s);  // 2 mm lower, beyond a 10 mm gap
  sp.wall(-0.05, 0.05, -0.05, 0.0, 0.092, 0, s);
  const vd::MergeAnalysis m = vd::analyse_merge(sp.pts, table_z0(), vp::SegmenterConfig{}, true, true);
  EXPECT_EQ(m.parts, 1) << m.reason;
}

// test56's object 2 (docs/benchmarks.md, merge61b): a low box (35 mm) beside a
// tall one (150 mm), apart from it by 35 mm of the low box's top that the tall
// box hides from the camera but for the low box's far corner, a 20 mm square:
// a ledge 115 mm below the tall top, but the tall top rises 5 cells from it,
// not at its edge. It is no stack's lower level (a split gives the low box only
// that corner, its walls going to the nearer tall level), so no split is made.
TEST(MergeCheck, ALowTopsCornerApartFromATallTopIsNotSplitOff) {
  const double s = 0.005;
  StackPoints sp;
  sp.top(-0.05, 0.05, -0.05, 0.05, 0.150, 1, s);    // the tall box's top
  sp.wall(-0.05, 0.05, -0.05, 0.0, 0.150, 1, s);    // its front face
  sp.top(0.085, 0.115, -0.05, -0.02, 0.035, 0, s);  // the low box's visible corner
  sp.wall(0.05, 0.115, -0.05, 0.0, 0.035, 0, s);    // the low box's front face, from the tall box on
  const vd::MergeAnalysis m = vd::analyse_merge(sp.pts, table_z0(), vp::SegmenterConfig{}, true, true);
  EXPECT_EQ(m.parts, 1) << m.reason;
}
