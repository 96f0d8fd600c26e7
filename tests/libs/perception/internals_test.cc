// The perception library's private helpers (libs/perception/src/internal.hpp)
// that exist for speed: each must give exactly what the code it replaced gave.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>

#include "geometry2d.hpp"
#include "cluster_geometry.hpp"
#include "internal.hpp"

namespace vd = vacgrasp::perception::detail;

#if defined(__GLIBCXX__)
// The filling rate's K_T samples (estimate.cc): the same doubles, bit for bit,
// as std::uniform_real_distribution<double> on std::mt19937 (libstdc++), over
// ranges like the MVOBB's (negative, positive, tiny, empty) and many draws.
TEST(Internals, FillRateSamplerDrawsWhatTheStandardDistributionDraws) {
  for (std::uint32_t seed : {1u, 7u, 12345u}) {
    std::mt19937 rng(seed);
    vd::UniformSampler sampler(seed);
    const double ranges[][2] = {{-0.061, 0.0593}, {0.0, 0.2}, {1e-5, 2e-5}, {0.3, 0.3}, {-1.0, -0.5}};
    for (int k = 0; k < 20000; ++k) {
      const double a = ranges[k % 5][0], b = ranges[k % 5][1];
      std::uniform_real_distribution<double> standard(a, b);
      const double expected = standard(rng);
      const double got = sampler(a, b);
      ASSERT_EQ(expected, got) << "seed " << seed << ", draw " << k;
    }
  }
}
#endif

// The frame's shared filling-rate points (estimate_objects): point k is the
// Halton point k + 1 of bases 2, 3, 5 shifted by the first three draws of a
// UniformSampler of the seed, bit for bit (what estimate_object computed per
// object before), every coordinate in [0, 1); a count <= 0 gives no points.
TEST(Internals, FillPointsAreTheShiftedHaltonSequence) {
  for (std::uint32_t seed : {1u, 7u, 99u}) {
    const vd::FillPoints points(seed, 300);
    EXPECT_EQ(points.seed(), seed);
    ASSERT_EQ(points.size(), 300);
    vd::UniformSampler uniform(seed);
    const double shift[3] = {uniform(0.0, 1.0), uniform(0.0, 1.0), uniform(0.0, 1.0)};
    for (int k = 0; k < points.size(); ++k) {
      const unsigned q = static_cast<unsigned>(k) + 1;
      ASSERT_EQ(points[k][0], vd::halton_unit(q, 2, shift[0])) << "seed " << seed << ", point " << k;
      ASSERT_EQ(points[k][1], vd::halton_unit(q, 3, shift[1])) << "seed " << seed << ", point " << k;
      ASSERT_EQ(points[k][2], vd::halton_unit(q, 5, shift[2])) << "seed " << seed << ", point " << k;
      for (double u : points[k]) {
        EXPECT_GE(u, 0.0);
        EXPECT_LT(u, 1.0);
      }
    }
  }
  EXPECT_EQ(vd::FillPoints(7, 0).size(), 0);
  EXPECT_EQ(vd::FillPoints(7, -3).size(), 0);
}

// halton_unit's base 2 by bit reversal (exact: every term of the digit loop a
// power of two, every partial sum under 33 significant bits) is the digit
// loop's double, bit for bit: every i to 2^17, random ones, the largest, with
// shifts 0, random ones and just under 1 (the wrap).
TEST(Internals, HaltonBaseTwoByBitReversalIsTheDigitLoop) {
  auto loop = [](unsigned i, double shift) {
    double f = 0.5, r = 0;
    for (; i > 0; i /= 2, f /= 2) r += f * (i % 2);
    r += shift;
    return r >= 1.0 ? r - 1.0 : r;
  };
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<unsigned> is;
  for (unsigned i = 0; i <= (1u << 17); ++i) is.push_back(i);
  for (int k = 0; k < 100000; ++k) is.push_back(static_cast<unsigned>(rng()));
  for (unsigned i : {0xffffffffu, 0x80000000u, 0x7fffffffu, 0xaaaaaaaau}) is.push_back(i);
  for (unsigned i : is)
    for (double shift : {0.0, unit(rng), std::nextafter(1.0, 0.0)})
      ASSERT_EQ(vd::halton_unit(i, 2, shift), loop(i, shift)) << i << " " << shift;
}

// The merge check's occlusion test (segment.cc): the binned index gives the
// same fraction as the plain scan over every other cluster, for notch points
// behind, beside and in front of the clusters, at cell sizes from 2 mm to 20 cm,
// with points off-axis; and with a point at the camera centre and one behind it.
TEST(Internals, OccluderIndexGivesTheSameFractionAsTheFullScan) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> lateral(-0.6f, 0.6f), depth(0.3f, 1.6f), jitter(-0.01f, 0.01f);
  std::vector<vacgrasp::perception::Cluster> clusters(6);
  for (std::size_t c = 0; c < clusters.size(); ++c) {
    const Eigen::Vector3f centre(lateral(rng), lateral(rng), depth(rng));
    for (int i = 0; i < 400; ++i)
      clusters[c].points.emplace_back(centre + Eigen::Vector3f(lateral(rng), lateral(rng), lateral(rng)) * 0.1f);
  }
  int partly_hidden = 0;
  for (bool degenerate : {false, true}) {
    if (degenerate) {
      clusters.emplace_back();
      clusters.back().points.emplace_back(0.0f, 0.0f, 0.0f);    // at the camera centre: hides everything
      clusters.back().points.emplace_back(0.2f, -0.1f, -0.4f);  // behind the camera
    }
    const vd::OccluderIndex index(clusters);
    for (double cell_m : {0.002, 0.006, 0.015, 0.05, 0.2}) {
      for (std::size_t skip = 0; skip < clusters.size(); ++skip) {
        std::vector<Eigen::Vector3f> notch;
        // Behind the points of the clusters (scaled away from the camera), and anywhere.
        for (std::size_t c = 0; c < clusters.size(); ++c)
          for (std::size_t i = 0; i < clusters[c].points.size(); i += 37)
            notch.push_back(clusters[c].points[i] * 1.2f + Eigen::Vector3f(jitter(rng), jitter(rng), jitter(rng)));
        for (int i = 0; i < 50; ++i) notch.emplace_back(lateral(rng), lateral(rng), depth(rng));
        std::vector<const vacgrasp::perception::Cluster*> others;
        for (std::size_t j = 0; j < clusters.size(); ++j)
          if (j != skip) others.push_back(&clusters[j]);
        const double expected = vd::occluded_fraction(notch, others, cell_m);
        ASSERT_EQ(expected, index.occluded_fraction(notch, skip, cell_m))
            << "cell " << cell_m << ", skip " << skip << (degenerate ? ", with the degenerate points" : "");
        if (expected > 0.05 && expected < 0.95) ++partly_hidden;
      }
    }
  }
  EXPECT_GT(partly_hidden, 25);  // the cases tell hidden from visible points apart
}

// Raster::ix/iy's floor (geometry2d.hpp): the integer floor on every value
// around the integers and the int range's ends, where truncation and floor differ.
TEST(Internals, RasterFloorToIntIsTheIntegerFloor) {
  using vacgrasp::perception::detail::Raster;
  std::vector<double> values = {0.0, -0.0, 1e-300, -1e-300, 2147483647.0, 2147483646.5, -2147483648.0, -2147483647.5};
  for (int k = -2000; k <= 2000; ++k) {
    const double t = k * 0.0625;
    values.insert(values.end(), {t, std::nextafter(t, -1e9), std::nextafter(t, 1e9)});
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1e6, 1e6);
  for (int k = 0; k < 10000; ++k) values.push_back(u(rng));
  for (double t : values) ASSERT_EQ(Raster::floor_to_int(t), static_cast<int>(std::floor(t))) << t;
  EXPECT_EQ(Raster::floor_to_int(-0.5), -1);
  EXPECT_EQ(Raster::floor_to_int(-2147483647.5), -2147483648);
}

// RasterLookup::locate (geometry2d.hpp) is inside(ix(x), iy(y)) with i = ix(x), j = iy(y):
// rasters of odd origins and cells, coordinates on and next to every cell border
// and the raster's ends, far outside, and NaN/inf.
TEST(Internals, RasterLocateIsIxIyInside) {
  using vacgrasp::perception::detail::Raster;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0), c(0.0005, 0.01);
  const double inf = std::numeric_limits<double>::infinity(), nan = std::numeric_limits<double>::quiet_NaN();
  long checked = 0;
  for (int trial = 0; trial < 200; ++trial) {
    Raster r;
    const double x0 = u(rng), y0 = u(rng), cell = c(rng);
    r.init(x0, y0, x0 + 0.3 * (u(rng) + 1.0), y0 + 0.3 * (u(rng) + 1.0), cell, trial % 3);
    std::vector<double> xs = {inf, -inf, nan, 1e300, -1e300, 0.0, -0.0}, ys = xs;
    for (int i = -2; i <= r.nx + 2; ++i) {
      const double x = r.origin_x + i * r.cell;
      xs.insert(xs.end(), {x, std::nextafter(x, -1e9), std::nextafter(x, 1e9), r.cell_center_x(i)});
    }
    for (int j = -2; j <= r.ny + 2; ++j) {
      const double y = r.origin_y + j * r.cell;
      ys.insert(ys.end(), {y, std::nextafter(y, -1e9), std::nextafter(y, 1e9), r.cell_center_y(j)});
    }
    for (int k = 0; k < 200; ++k) xs.push_back(x0 + 2 * u(rng)), ys.push_back(y0 + 2 * u(rng));
    for (std::size_t k = 0; k < xs.size(); ++k)
      for (std::size_t l = k % 7; l < ys.size(); l += 7) {
        const double x = xs[k], y = ys[l];
        int i = -7, j = -7;
        const bool in = vacgrasp::perception::detail::RasterLookup(r).locate(x, y, i, j);
        if (!(std::abs(x) < 1e9 && std::abs(y) < 1e9)) {  // ix/iy's int conversion undefined there: out
          ASSERT_FALSE(in) << x << " " << y;
          ++checked;
          continue;
        }
        const bool want = r.inside(r.ix(x), r.iy(y));
        ASSERT_EQ(in, want) << x << " " << y;
        if (in) {
          ASSERT_EQ(i, r.ix(x));
          ASSERT_EQ(j, r.iy(y));
        }
        ++checked;
      }
  }
  EXPECT_GT(checked, 100000);
}

// fit_circle_on_table's Gauss-Newton distance (cluster_geometry.cc) is
// std::sqrt(du * du + dh * dh), not std::hypot(du, dh): for the end-view offsets
// it sees (metres: 1e-9 .. 1e3, where the squares neither overflow nor lose bits
// to underflow) both are within 2 ulp of each other: the squares and their sum are
// rounded once each (1.5 ulp of the sum, halved by the root) plus the root's own
// 0.5 ulp, and hypot is within 1 ulp. A relative 4.5e-16 on distances of a few
// centimetres moves the fitted centre and radius by far under a nanometre.
TEST(Internals, CircleFitDistanceSqrtIsHypotWithinTwoUlp) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> e(-9.0, 3.0), sgn(-1.0, 1.0);
  auto check = [](double du, double dh) {
    const double h = std::hypot(du, dh), s = std::sqrt(du * du + dh * dh);
    ASSERT_LE(std::abs(s - h), 2.0 * (std::nextafter(h, 1e300) - h)) << du << " " << dh;
  };
  for (int k = 0; k < 1000000; ++k) {
    const double du = std::copysign(std::pow(10.0, e(rng)), sgn(rng)), dh = std::copysign(std::pow(10.0, e(rng)), sgn(rng));
    check(du, dh);
  }
  // Degenerate: one or both zero, equal magnitudes, the range's ends.
  for (double a : {0.0, -0.0, 1e-9, 1e3, 0.05, -0.05}) for (double b : {0.0, 1e-9, -1e3, 0.05}) check(a, b);
  EXPECT_EQ(std::sqrt(0.0 * 0.0 + 0.0 * 0.0), std::hypot(0.0, 0.0));
}

// fit_circle_on_table's Gauss-Newton sums run two points at a time in SSE2
// lanes (cluster_geometry.cc, est15b); the answer must be the scalar loop's bit
// for bit. The reference below is the base's scalar fit (6996428), verbatim but
// for names and the stop (a parameter: the code's 1e-5 m here): random arcs (even and odd counts, so the scalar tail runs too),
// noisy and exact, small and large, starts near and far, and degenerate sets
// (one point repeated, collinear, three points, a NaN), every field memcmp-equal.
namespace {
struct RefFit {
  bool ok = false;
  double c = 0, r = 0, rms = 0, sigma_c = 0;
  int used = 0;
};
RefFit ref_gauss_newton(const std::vector<Eigen::Vector2d>& pts, double c, double r, double stop_m) {
  RefFit f;
  if (pts.size() < 3) return f;
  Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
  for (int it = 0; it < 20; ++it) {
    double s00 = 0, s01 = 0, s11 = 0, e0 = 0, e1 = 0;
    for (const Eigen::Vector2d& p : pts) {
      const double du = p.x() - c, dh = p.y() - r, d = std::max(1e-9, std::sqrt(du * du + dh * dh));
      const double j0 = -du / d, j1 = -dh / d - 1.0, e = d - r;
      s00 += j0 * j0;
      s01 += j0 * j1;
      s11 += j1 * j1;
      e0 += j0 * e;
      e1 += j1 * e;
    }
    JtJ << s00, s01, s01, s11;
    const Eigen::Vector2d Jte(e0, e1);
    if (std::abs(JtJ.determinant()) < 1e-30) return f;
    const Eigen::Vector2d step = JtJ.ldlt().solve(-Jte);
    if (!step.allFinite()) return f;
    c += step(0);
    r += step(1);
    if (step.norm() < stop_m) break;
  }
  if (!(std::isfinite(c) && std::isfinite(r) && r > 0)) return f;
  double e2 = 0;
  for (const Eigen::Vector2d& p : pts) {
    const double du = p.x() - c, dh = p.y() - r, e = std::sqrt(du * du + dh * dh) - r;
    e2 += e * e;
  }
  f.ok = true;
  f.c = c;
  f.r = r;
  f.rms = std::sqrt(e2 / static_cast<double>(pts.size()));
  f.sigma_c = f.rms * std::sqrt(std::max(0.0, JtJ.inverse()(0, 0)));
  f.used = static_cast<int>(pts.size());
  return f;
}
std::vector<Eigen::Vector2d> ref_above(const std::vector<Eigen::Vector2d>& pts, double h_min) {
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector2d& p : pts)
    if (p.y() >= h_min) out.push_back(p);
  return out;
}
vd::TableCircle ref_fit_circle_on_table(const std::vector<Eigen::Vector2d>& pts, double c0, double r0, double spacing_m,
                                        double stop_m = 1e-5) {
  vd::TableCircle out;
  RefFit all = ref_gauss_newton(pts, c0, r0, stop_m);
  if (!all.ok) return out;
  RefFit chosen = all;
  const std::vector<Eigen::Vector2d> half = ref_above(pts, all.r);
  if (half.size() >= 10) {
    const RefFit h = ref_gauss_newton(half, all.c, all.r, stop_m);
    if (h.ok) chosen = h;
  }
  const bool cap_resolved = 2.0 * 0.70710678118654752 * chosen.r >= 4.0 * spacing_m;
  const std::vector<Eigen::Vector2d> cap =
      cap_resolved ? ref_above(pts, (1.0 + 0.70710678118654752) * chosen.r) : std::vector<Eigen::Vector2d>{};
  if (cap.size() >= 10 && cap.size() < static_cast<std::size_t>(chosen.used)) {
    const RefFit k = ref_gauss_newton(cap, chosen.c, chosen.r, stop_m);
    if (k.ok) {
      const double sigma_diff = std::sqrt(std::max(0.0, k.sigma_c * k.sigma_c - chosen.sigma_c * chosen.sigma_c));
      if (std::abs(k.c - chosen.c) > std::max(3.0 * sigma_diff, 0.001)) chosen = k;
    }
  }
  out.ok = true;
  out.c = chosen.c;
  out.r = chosen.r;
  out.rms = chosen.rms;
  out.used = chosen.used;
  return out;
}
}  // namespace

TEST(Internals, CircleFitTwoPointsAtATimeIsTheScalarFitBitForBit) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  auto same = [](const vd::TableCircle& a, const vd::TableCircle& b) {
    return a.ok == b.ok && a.used == b.used && std::memcmp(&a.c, &b.c, sizeof a.c) == 0 &&
           std::memcmp(&a.r, &b.r, sizeof a.r) == 0 && std::memcmp(&a.rms, &b.rms, sizeof a.rms) == 0;
  };
  int fitted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double r = 0.005 + 0.1 * unit(rng), c = 0.2 * (unit(rng) - 0.5), noise = trial % 3 == 0 ? 0.0 : 0.003 * unit(rng);
    const int n = 3 + static_cast<int>(unit(rng) * 600);
    const double spread = 0.3 + 2.8 * unit(rng);  // the arc's half-angle about the crest, rad
    std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(n));
    for (Eigen::Vector2d& p : pts) {
      const double t = M_PI / 2 + spread * (2 * unit(rng) - 1);
      p = Eigen::Vector2d(c + r * std::cos(t) + noise * gauss(rng), r + r * std::sin(t) + noise * gauss(rng));
    }
    const double c0 = c + r * 0.5 * (unit(rng) - 0.5), r0 = r * (0.6 + 0.8 * unit(rng)), spacing = 0.001 + 0.005 * unit(rng);
    const vd::TableCircle got = vd::fit_circle_on_table(pts, c0, r0, spacing), want = ref_fit_circle_on_table(pts, c0, r0, spacing);
    ASSERT_TRUE(same(got, want)) << "trial " << trial << " n " << n << ": " << got.c << " " << want.c << " " << got.r << " " << want.r;
    fitted += got.ok;
  }
  EXPECT_GT(fitted, 2000);
  // Degenerate sets.
  std::vector<std::vector<Eigen::Vector2d>> odd;
  odd.push_back(std::vector<Eigen::Vector2d>(40, Eigen::Vector2d(0.01, 0.02)));  // one point repeated
  {
    std::vector<Eigen::Vector2d> line;
    for (int i = 0; i < 31; ++i) line.emplace_back(0.001 * i, 0.03);  // collinear
    odd.push_back(line);
  }
  odd.push_back({{-0.01, 0.01}, {0.0, 0.02}, {0.01, 0.01}});  // three points
  odd.push_back({{-0.01, 0.01}, {0.0, 0.02}, {0.01, 0.01}, {0.005, 0.019}});
  {
    std::vector<Eigen::Vector2d> nan_in(20, Eigen::Vector2d(0.0, 0.02));
    for (int i = 0; i < 20; ++i) nan_in[i] = Eigen::Vector2d(0.02 * std::cos(0.1 * i + 1), 0.02 + 0.02 * std::sin(0.1 * i + 1));
    nan_in[7].x() = std::numeric_limits<double>::quiet_NaN();
    odd.push_back(nan_in);
  }
  odd.push_back({});
  odd.push_back({{0.0, 0.01}, {0.0, 0.01}});
  for (const auto& pts : odd)
    for (double c0 : {0.0, 0.01, -0.3})
      for (double r0 : {0.0, 0.01, 0.5}) {
        const vd::TableCircle got = vd::fit_circle_on_table(pts, c0, r0, 0.004), want = ref_fit_circle_on_table(pts, c0, r0, 0.004);
        ASSERT_TRUE(same(got, want)) << pts.size() << " points, start " << c0 << " " << r0;
      }
}

// The Gauss-Newton stop (cluster_geometry.cc kStepStop_m = 1e-5 m, est15b)
// against the full iteration (the base's 1e-7 m stop): on random arcs like the
// end views of lying cylinders (radius 5 mm .. 10 cm, noise 0 .. 3 mm, arcs of
// 35 .. 320 deg, starts off by up to a quarter radius), the fitted centre and
// radius within 0.1 mm (the accuracy bench's reporting step, 1/20 of the 2 mm
// origin bar), the same ok; the largest difference seen is printed. The half and
// cap cuts (h >= r) may keep a point more or less when r moves by a micrometre:
// that changes the fit by one point's weight, which the bound covers too.
TEST(Internals, CircleFitStopWithinMicrometresOfTheFullIteration) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::normal_distribution<double> gauss(0.0, 1.0);
  double worst = 0;
  int fitted = 0, within_10um = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double r = 0.005 + 0.1 * unit(rng), c = 0.2 * (unit(rng) - 0.5), noise = trial % 3 == 0 ? 0.0 : 0.003 * unit(rng);
    const int n = 10 + static_cast<int>(unit(rng) * 1500);
    const double spread = 0.3 + 2.5 * unit(rng);
    std::vector<Eigen::Vector2d> pts(static_cast<std::size_t>(n));
    for (Eigen::Vector2d& p : pts) {
      const double t = M_PI / 2 + spread * (2 * unit(rng) - 1);
      p = Eigen::Vector2d(c + r * std::cos(t) + noise * gauss(rng), r + r * std::sin(t) + noise * gauss(rng));
    }
    const double c0 = c + r * 0.5 * (unit(rng) - 0.5), r0 = r * (0.75 + 0.5 * unit(rng)), spacing = 0.001 + 0.005 * unit(rng);
    const vd::TableCircle got = vd::fit_circle_on_table(pts, c0, r0, spacing);
    const vd::TableCircle full = ref_fit_circle_on_table(pts, c0, r0, spacing, 1e-7);
    ASSERT_EQ(got.ok, full.ok) << "trial " << trial;
    if (!got.ok) continue;
    ++fitted;
    const double diff = std::max(std::abs(got.c - full.c), std::abs(got.r - full.r));
    worst = std::max(worst, diff);
    within_10um += diff <= 1e-5;
    EXPECT_LE(diff, 1e-4) << "trial " << trial << " n " << n << " r " << r << " noise " << noise;
  }
  EXPECT_GT(fitted, 2500);
  EXPECT_GE(within_10um, fitted * 99 / 100);  // nearly all within the stop itself
  std::printf("circle fit stop 1e-5 m vs 1e-7 m: %d fits, largest centre/radius difference %.3g m, %d within 10 um\n", fitted,
              worst, within_10um);
}

// in_convex (geometry2d.hpp) tests the closing edge apart: a point outside only
// that edge is out, points on any edge (the closing one too) are in.
TEST(Internals, InConvexTestsEveryEdgeTheClosingOneToo) {
  using vacgrasp::perception::detail::Vec2;
  const std::vector<Vec2> square = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // CCW; closing edge (0,1) -> (0,0)
  EXPECT_TRUE(vacgrasp::perception::detail::in_convex(square, Vec2(0.5, 0.5)));
  EXPECT_FALSE(vacgrasp::perception::detail::in_convex(square, Vec2(-0.01, 0.5)));  // beyond the closing edge only
  EXPECT_FALSE(vacgrasp::perception::detail::in_convex(square, Vec2(1.01, 0.5)));
  EXPECT_TRUE(vacgrasp::perception::detail::in_convex(square, Vec2(0.0, 0.5)));  // on the closing edge
  EXPECT_TRUE(vacgrasp::perception::detail::in_convex(square, Vec2(1.0, 1.0)));  // a vertex
}

// ConvexEdges (geometry2d.hpp), the filling-rate loop's hull test, answers as
// in_convex for every point: random hulls, points near their edges and
// vertices (where rounding decides), on them, far out, and a NaN (in, as before).
TEST(Internals, ConvexEdgesContainsIsInConvexForEveryPoint) {
  using vacgrasp::perception::detail::Vec2;
  namespace d = vacgrasp::perception::detail;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-0.3, 0.3), jitter(-1e-12, 1e-12);
  int in = 0, out = 0;
  for (int shape = 0; shape < 200; ++shape) {
    std::vector<Vec2> pts(3 + shape % 60);
    for (Vec2& p : pts) p = Vec2(u(rng), 0.2 * u(rng)) + Vec2(1.5, -0.7);
    const std::vector<Vec2> hull = d::convex_hull(pts);
    const d::ConvexEdges edges(hull);
    std::vector<Vec2> probes = {Vec2(std::nan(""), 0.0), Vec2(10, 10)};
    for (int k = 0; k < 200; ++k) probes.push_back(Vec2(u(rng), 0.2 * u(rng)) + Vec2(1.5, -0.7));
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Vec2& a = hull[i];
      const Vec2& b = hull[(i + 1) % hull.size()];
      probes.push_back(a);
      for (int k = 0; k < 5; ++k) probes.push_back(a + (b - a) * (0.25 * k) + Vec2(jitter(rng), jitter(rng)));
    }
    for (const Vec2& p : probes) {
      const bool expected = d::in_convex(hull, p);
      ASSERT_EQ(edges.contains(p), expected) << "shape " << shape << " point " << p.x() << ", " << p.y();
      (expected ? in : out) += 1;
    }
  }
  EXPECT_GT(in, 1000);  // both answers exercised
  EXPECT_GT(out, 1000);
  EXPECT_FALSE(d::ConvexEdges(std::vector<Vec2>{{0, 0}, {1, 0}}).contains(Vec2(0.5, 0)));  // under 3 vertices: none
}

namespace {
bool same_points(const std::vector<vd::Vec2>& a, const std::vector<vd::Vec2>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(vd::Vec2)) == 0);
}
}  // namespace

// convex_hull with its deep interior dropped first (drop_deep_interior) gives
// the chain's hull on every point, bit for bit: random sets in boxes, discs,
// rings and thin strips at the estimator's scales and far from the origin;
// points on a lattice (many collinear and repeated points, where rounding
// decides which boundary points the chain keeps); a cluster-like set (a top
// sampled in rows and its walls seen edge-on, dense at the border); all on one
// line, all equal, and sets holding inf or NaN (kept whole).
TEST(Internals, ConvexHullIsTheWholeSetsHull) {
  using vd::Vec2;
  std::mt19937 rng(23);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int sets = 0, dropped_sets = 0;
  for (int shape = 0; shape < 6000; ++shape) {
    const std::size_t n = 3 + static_cast<std::size_t>(rng() % (shape % 10 == 0 ? 5000 : 400));
    const double scale = std::pow(10.0, -4 + static_cast<int>(rng() % 7));  // 1e-4 .. 1e2
    const Vec2 offset = (shape % 3 == 0) ? Vec2(0, 0) : Vec2(3.0 * u(rng), 3.0 * u(rng)) * (1 + scale);
    std::vector<Vec2> pts(n);
    const int kind = shape % 7;
    for (std::size_t i = 0; i < n; ++i) {
      Vec2 p;
      if (kind == 0) {
        p = Vec2(u(rng), 0.3 * u(rng));
      } else if (kind == 1) {
        do p = Vec2(u(rng), u(rng)); while (p.squaredNorm() > 1);
      } else if (kind == 2) {
        const double t = 3.14159 * u(rng), r = 1 - 0.01 * std::abs(u(rng));
        p = Vec2(r * std::cos(t), r * std::sin(t));
      } else if (kind == 3) {
        p = Vec2(std::round(20 * u(rng)) / 20, std::round(10 * u(rng)) / 20);  // a lattice
      } else if (kind == 4) {
        p = Vec2(u(rng), 1e-7 * u(rng));  // a strip: nearly collinear
      } else if (kind == 5) {
        // Rows of a top plus its border walls, rotated.
        const double a = std::round(30 * u(rng)) / 30, b = u(rng);
        p = (i % 3 == 0) ? Vec2(a, 0.5 * b) : Vec2(i % 2 ? 1.0 + 1e-3 * u(rng) : a, i % 2 ? 0.5 * b : 0.5 + 1e-3 * u(rng));
        const double c = std::cos(0.3 + shape), s = std::sin(0.3 + shape);
        p = Vec2(c * p.x() - s * p.y(), s * p.x() + c * p.y());
      } else {
        p = Vec2(u(rng), u(rng));
      }
      pts[i] = offset + scale * p;
    }
    std::vector<Vec2> copy = pts;
    vd::drop_deep_interior(copy);
    if (copy.size() < pts.size()) ++dropped_sets;
    ASSERT_TRUE(same_points(vd::convex_hull(pts), vd::monotone_chain(pts))) << "set " << shape << " of " << n;
    ++sets;
  }
  EXPECT_GT(dropped_sets, sets / 2);  // the filter did work on most sets
  // Degenerate sets.
  std::vector<std::vector<Vec2>> odd;
  odd.push_back(std::vector<Vec2>(100, Vec2(0.2, -0.1)));  // all equal
  {
    std::vector<Vec2> line;
    for (int i = 0; i < 100; ++i) line.emplace_back(0.01 * i, 0.02 * i + 0.3);
    odd.push_back(line);
    std::shuffle(line.begin(), line.end(), rng);
    odd.push_back(line);
  }
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(), 1e301}) {
    std::vector<Vec2> pts;
    for (int i = 0; i < 100; ++i) pts.emplace_back(u(rng), u(rng));
    pts[37] = Vec2(bad, 0.1);
    odd.push_back(pts);
  }
  for (const auto& pts : odd) {
    std::vector<Vec2> copy = pts;
    vd::drop_deep_interior(copy);
    if (!(std::abs(pts[37].x()) <= 1e300)) {
      EXPECT_EQ(copy.size(), pts.size());  // inf, NaN, beyond 1e300: kept whole
    }
    ASSERT_TRUE(same_points(vd::convex_hull(pts), vd::monotone_chain(pts)));
  }
}

// CellConvexTest (geometry2d.hpp) answers as ConvexEdges::contains for every
// point of a raster cell: random hulls over rasters of several cell sizes,
// points anywhere in the raster, on the hull's vertices and within 1e-12 of
// its edges (where rounding decides), on cell borders, the same cell asked
// many times (its cached verdict), and a hull of under 3 vertices.
TEST(Internals, CellConvexTestIsContainsForEveryPoint) {
  using vd::Vec2;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0), unit(0.0, 1.0), jitter(-1e-12, 1e-12);
  long in = 0, out = 0;
  for (int shape = 0; shape < 400; ++shape) {
    std::vector<Vec2> pts(3 + shape % 80);
    const double w = 0.02 + 0.3 * unit(rng), hgt = 0.02 + 0.2 * unit(rng);
    const Vec2 c(2 * u(rng), u(rng));
    for (Vec2& p : pts) p = c + Vec2(w * u(rng), hgt * u(rng));
    const std::vector<Vec2> hull = vd::convex_hull(pts);
    const vd::ConvexEdges edges(hull);
    vd::Raster r;
    r.init(c.x() - w, c.y() - hgt, c.x() + w, c.y() + hgt, (shape % 4 == 0 ? 0.001 : 0.003) * (1 + shape % 3), 3);
    vd::CellConvexTest cells(edges, r);
    std::vector<Vec2> probes;
    for (int k = 0; k < 3000; ++k)
      probes.push_back(Vec2(r.origin_x + r.nx * r.cell * unit(rng), r.origin_y + r.ny * r.cell * unit(rng)));
    for (std::size_t i = 0; i < hull.size(); ++i) {
      const Vec2& a = hull[i];
      const Vec2& b = hull[(i + 1) % hull.size()];
      probes.push_back(a);
      for (int k = 0; k < 40; ++k) probes.push_back(a + (b - a) * unit(rng) + Vec2(jitter(rng), jitter(rng)));
    }
    for (int k = 0; k < 200; ++k) {  // on a cell's border
      const int a = static_cast<int>(rng() % r.nx), b = static_cast<int>(rng() % r.ny);
      probes.push_back(Vec2(r.origin_x + a * r.cell, r.origin_y + (b + unit(rng)) * r.cell));
      probes.push_back(Vec2(r.origin_x + (a + unit(rng)) * r.cell, r.origin_y + b * r.cell));
    }
    for (const Vec2& p : probes) {
      const int a = r.ix(p.x()), b = r.iy(p.y());
      if (!r.inside(a, b)) continue;
      const bool expected = edges.contains(p);
      ASSERT_EQ(cells.contains(a, b, p), expected) << "shape " << shape << " point " << p.x() << ", " << p.y();
      (expected ? in : out) += 1;
    }
  }
  EXPECT_GT(in, 100000);  // both answers exercised
  EXPECT_GT(out, 100000);
  vd::Raster r;
  r.init(0, 0, 1, 1, 0.1, 1);
  const vd::ConvexEdges two(std::vector<Vec2>{{0, 0}, {1, 0}});
  vd::CellConvexTest none(two, r);
  EXPECT_FALSE(none.contains(r.ix(0.5), r.iy(0.0), Vec2(0.5, 0)));  // under 3 vertices: none
}

namespace {
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }
}  // namespace

// The top-flat test's 3x3 solve (estimate.cc): detail::ldlt_solve3 gives
// A.ldlt().solve(r) bit for bit (NaN for NaN), on the moment matrices the test
// builds (random points of a few cells' tilted tops, some on a line or one
// spot, so singular), on random symmetric matrices of either sign (every pivot
// order), and on matrices with zero, tiny, NaN and infinite entries.
TEST(Internals, LdltSolve3IsEigensLdltBitForBit) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0, pivoted = 0;
  auto check = [&](const Eigen::Matrix3d& A, const Eigen::Vector3d& r, int where) {
    const Eigen::Vector3d expected = A.ldlt().solve(r);
    const Eigen::Vector3d got = vd::ldlt_solve3(A, r);
    for (int i = 0; i < 3; ++i)
      ASSERT_TRUE(same_bits(expected(i), got(i)) || (std::isnan(expected(i)) && std::isnan(got(i))))
          << "case " << where << " coefficient " << i << ": Eigen " << expected(i) << ", got " << got(i) << "\nA =\n"
          << A << "\nr = " << r.transpose();
    ++checked;
  };
  for (int c = 0; c < 200000; ++c) {
    Eigen::Matrix3d A;
    Eigen::Vector3d r;
    if (c % 2 == 0) {
      // Moments of 1-40 points (x, y in a window of a few mm, h a tilted plane plus noise).
      const int n = 1 + c % 40;
      const double gx = 0.004 * u(rng), gy = 0.004 * u(rng), h0 = 0.1 + 0.05 * u(rng);
      const int kind = (c / 2) % 5;  // 0-2: spread points, 3: on a line, 4: one spot
      double sn = 0, sx = 0, sy = 0, sh = 0, sxx = 0, sxy = 0, syy = 0, sxh = 0, syh = 0;
      for (int k = 0; k < n; ++k) {
        double x = 0.012 * (0.5 + 0.5 * u(rng)), y = 0.012 * (0.5 + 0.5 * u(rng));
        if (kind == 3) y = 0.5 * x;
        if (kind == 4) { x = 0.003; y = 0.004; }
        const double z = h0 + gx * x / 0.012 + gy * y / 0.012 + 1e-4 * u(rng);
        sn += 1; sx += x; sy += y; sh += z; sxx += x * x; sxy += x * y; syy += y * y; sxh += x * z; syh += y * z;
      }
      A << sn, sx, sy, sx, sxx, sxy, sy, sxy, syy;
      r << sh, sxh, syh;
    } else {
      const double scale = std::pow(10.0, static_cast<int>(c % 13) - 6);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j <= i; ++j) A(i, j) = A(j, i) = scale * u(rng);
      r << u(rng), u(rng), u(rng);
    }
    const int big = A(1, 1) * A(1, 1) > A(0, 0) * A(0, 0) || A(2, 2) * A(2, 2) > A(0, 0) * A(0, 0);
    pivoted += big;
    check(A, r, c);
  }
  // Special entries: zero and subnormal diagonals, zero matrices, NaN and inf.
  const double specials[] = {0.0, -0.0, 1.0, -2.0, 1e-310, 1e300, std::numeric_limits<double>::quiet_NaN(),
                             std::numeric_limits<double>::infinity()};
  std::uniform_int_distribution<int> pick(0, 7);
  for (int c = 0; c < 20000; ++c) {
    Eigen::Matrix3d A;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j <= i; ++j) A(i, j) = A(j, i) = (c + i + j) % 3 == 0 ? specials[pick(rng)] : u(rng);
    const Eigen::Vector3d r(u(rng), specials[pick(rng)], u(rng));
    check(A, r, -c);
  }
  check(Eigen::Matrix3d::Zero(), Eigen::Vector3d(1, 2, 3), 0);
  EXPECT_EQ(checked, 220001);
  EXPECT_GT(pivoted, 10000);  // the pivoting branches exercised
}

// The slope threshold (estimate.cc): detail::hypot_at_most(a, b, limit) is
// std::hypot(a, b) <= limit for every pair, near the limit (within a few ulps
// either side), far from it, and at 0, subnormals, huge values, inf and NaN,
// for the slope limits a configuration can give and the limits outside the
// shortcut's range.
TEST(Internals, HypotAtMostIsHypotsAnswer) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * M_PI), u(-1.0, 1.0);
  int yes = 0, no = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  for (double limit : {std::tan(5.0 * M_PI / 180.0), std::tan(15.0 * M_PI / 180.0), std::tan(1e-3 * M_PI / 180.0), 1.0,
                       std::tan(89.0 * M_PI / 180.0), 1e-100, 1e100, 1e-200, 1e200, 0.0}) {
    for (int k = 0; k < 100000; ++k) {
      const double t = angle(rng);
      // A radius at the limit nudged by up to ~40 ulps, or anywhere in [0, 3 limit].
      double rad = limit * (k % 2 ? 1.0 + 1e-16 * 40 * u(rng) : 1.5 + 1.5 * u(rng));
      if (k % 7 == 0) rad = std::nextafter(limit, k % 14 ? inf : 0.0);
      const double a = rad * std::cos(t), b = rad * std::sin(t);
      const bool expected = std::hypot(a, b) <= limit;
      ASSERT_EQ(vd::hypot_at_most(a, b, limit), expected) << a << ", " << b << " limit " << limit;
      (expected ? yes : no) += 1;
    }
    for (double a : {0.0, -0.0, 1e-320, -1e-160, 1e-154, 1e154, -1e200, 1e308, inf, -inf, nan})
      for (double b : {0.0, 1e-320, 3e-155, -1e155, 1e308, inf, nan}) {
        ASSERT_EQ(vd::hypot_at_most(a, b, limit), std::hypot(a, b) <= limit) << a << ", " << b << " limit " << limit;
        ASSERT_EQ(vd::hypot_at_most(b, a, limit), std::hypot(b, a) <= limit) << b << ", " << a << " limit " << limit;
      }
  }
  EXPECT_GT(yes, 100000);
  EXPECT_GT(no, 100000);
}

// on_grid_border (segment.cc): for ascending cells, the outer-ring test of
// u = k % width, v = k / width, on grids of one row, one column and more, with
// empty rows between cells and the last cell of the grid.
TEST(Internals, OnGridBorderIsTheOuterRingOfTheDividedIndex) {
  std::mt19937 rng(11);
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {1, 7}, {9, 1}, {2, 2}, {13, 11}, {320, 240}}) {
    const std::uint32_t n = static_cast<std::uint32_t>(w * h);
    for (double keep : {1.0, 0.3, 0.01}) {
      std::bernoulli_distribution take(keep);
      std::vector<std::uint32_t> cells;
      for (std::uint32_t k = 0; k < n; ++k)
        if (take(rng) || k + 1 == n) cells.push_back(k);
      const std::vector<unsigned char> border = vd::on_grid_border(cells, w, h);
      ASSERT_EQ(border.size(), cells.size());
      for (std::size_t i = 0; i < cells.size(); ++i) {
        const int u = static_cast<int>(cells[i] % w), v = static_cast<int>(cells[i] / w);
        const bool expected = u == 0 || v == 0 || u == w - 1 || v == h - 1;
        ASSERT_EQ(border[i] != 0, expected) << w << "x" << h << " cell " << cells[i];
      }
    }
  }
  EXPECT_TRUE(vd::on_grid_border({}, 5, 5).empty());
  // A cell inside a 5x5 grid after an empty row: (2, 2) is not on the ring, (4, 2) is.
  EXPECT_EQ(vd::on_grid_border({12, 14}, 5, 5), (std::vector<unsigned char>{0, 1}));
}

// row_label_range (surface_fragment.cc): the least and greatest label >= 0 in
// each pixel's row window, against the direct scan of the window, on grids
// narrower and wider than the window, sparse and dense labels, rows without any.
TEST(Internals, RowLabelRangeIsTheDirectScanOfEachWindow) {
  std::mt19937 rng(13);
  constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::max();
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{1, 1}, {3, 2}, {8, 3}, {9, 4}, {10, 5}, {37, 6}, {320, 9}})
    for (int half : {0, 1, 4, 6})
      for (double keep : {1.0, 0.3, 0.02, 0.0}) {
        std::bernoulli_distribution take(keep);
        std::uniform_int_distribution<std::int32_t> pick(0, 5);
        std::vector<std::int32_t> label(static_cast<std::size_t>(w * h), -1);
        for (auto& l : label)
          if (take(rng)) l = pick(rng);
        std::vector<std::int32_t> lo(label.size(), 7), hi(label.size(), 7);
        vd::row_label_range(w, h, label.data(), half, lo.data(), hi.data());
        for (int v = 0; v < h; ++v)
          for (int u = 0; u < w; ++u) {
            std::int32_t want_lo = kNone, want_hi = -1;
            for (int x = std::max(0, u - half); x <= std::min(w - 1, u + half); ++x) {
              const std::int32_t l = label[static_cast<std::size_t>(v) * w + x];
              if (l < 0) continue;
              want_lo = std::min(want_lo, l), want_hi = std::max(want_hi, l);
            }
            const std::size_t k = static_cast<std::size_t>(v) * w + u;
            ASSERT_EQ(lo[k], want_lo) << w << "x" << h << " half " << half << " at " << u << "," << v;
            ASSERT_EQ(hi[k], want_hi) << w << "x" << h << " half " << half << " at " << u << "," << v;
          }
      }
}

// The closed-form smallest eigenvector (occlusion_join.cc, used by the
// occlusion join's patch normals and the side walls' flat test) against Eigen's
// iterative solver, which it replaced: on covariances of patches as the grid
// gives them (7 x 7 or 5 x 5 points: planar with sensor noise from none to
// 10 % of the patch, at any orientation and scale), thin ones (points along a
// line: the two small eigenvalues nearly equal), blobs, random positive
// semi-definite matrices and the degenerate ones (zero, one point repeated,
// exactly planar, exactly collinear, diagonal, isotropic). Tolerance 1e-8 rad:
// the closed form is taken only where the relative eigenvalue gap is at least
// 1e-3, and there its error is ~1e-9 rad at worst (the comment on the
// function); elsewhere the answer is the iterative solver's. The tests the
// normals decide compare angles of degrees, so 1e-8 rad flips one only at a
// threshold hit to within that.
TEST(Internals, SmallestEigenvectorIsTheIterativeSolversToWithin1e8Rad) {
  std::mt19937 rng(20261218);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  auto random_rotation = [&] {
    Eigen::Quaterniond q(uni(rng), uni(rng), uni(rng), uni(rng));
    if (q.norm() < 1e-3) q = Eigen::Quaterniond::Identity();
    return Eigen::Matrix3d(q.normalized());
  };
  auto covariance = [](const std::vector<Eigen::Vector3d>& pts) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& p : pts) mean += p;
    mean /= static_cast<double>(pts.size());
    Eigen::Matrix3d c = Eigen::Matrix3d::Zero();
    for (const auto& p : pts) c += (p - mean) * (p - mean).transpose();
    return c;
  };
  std::vector<Eigen::Matrix3d> cases;
  // Patches: a grid of side x side points spaced `spacing` on a random plane at
  // ~1 m, depth noise a fraction of the spacing; some stretched (a grazing wall).
  for (int trial = 0; trial < 20000; ++trial) {
    const int side = trial % 2 ? 7 : 5;
    const double spacing = 1e-3 * (1 + 9 * (uni(rng) + 1) / 2);
    const double noise = spacing * std::pow(10.0, -4 + 3 * (uni(rng) + 1) / 2) * (trial % 7 == 0 ? 0 : 1);
    const double stretch = trial % 3 == 0 ? 1 + 20 * (uni(rng) + 1) / 2 : 1;
    const Eigen::Matrix3d r = random_rotation();
    const Eigen::Vector3d centre(uni(rng), uni(rng), 1 + uni(rng) / 2);
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < side; ++i)
      for (int j = 0; j < side; ++j) {
        if (trial % 5 == 0 && uni(rng) > 0.4) continue;  // a patch with holes (other clusters' pixels)
        pts.push_back(centre + r * Eigen::Vector3d(i * spacing, j * spacing * stretch, noise * uni(rng)));
      }
    if (pts.size() >= 3) cases.push_back(covariance(pts));
  }
  // Thin (a line of points with noise across it) and blobs (isotropic noise).
  for (int trial = 0; trial < 5000; ++trial) {
    const Eigen::Matrix3d r = random_rotation();
    const double across = std::pow(10.0, -6 + 5 * (uni(rng) + 1) / 2);
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 25; ++i)
      pts.push_back(r * Eigen::Vector3d(trial % 2 ? 1e-3 * i : across * uni(rng), across * uni(rng), across * uni(rng)));
    cases.push_back(covariance(pts));
  }
  // Random positive semi-definite matrices A A^T of eigenvalue spreads up to 1e12.
  for (int trial = 0; trial < 5000; ++trial) {
    const Eigen::Matrix3d r = random_rotation();
    const Eigen::Vector3d l(std::pow(10.0, -12 * (uni(rng) + 1) / 2), std::pow(10.0, -6 * (uni(rng) + 1) / 2), 1.0);
    cases.push_back(std::pow(10.0, 4 * uni(rng)) * r * l.asDiagonal() * r.transpose());
  }
  // Degenerate.
  cases.push_back(Eigen::Matrix3d::Zero());
  cases.push_back(Eigen::Matrix3d::Identity());
  cases.push_back(Eigen::Vector3d(3, 2, 1).asDiagonal());
  cases.push_back(Eigen::Vector3d(1, 2, 3).asDiagonal());
  cases.push_back(Eigen::Vector3d(1, 1, 0).asDiagonal());
  cases.push_back(Eigen::Vector3d(0, 1, 0).asDiagonal());
  cases.push_back(Eigen::Vector3d(1e-300, 1e-300, 0).asDiagonal());
  cases.push_back(covariance({Eigen::Vector3d(0.1, 0.2, 0.9), Eigen::Vector3d(0.1, 0.2, 0.9), Eigen::Vector3d(0.1, 0.2, 0.9)}));
  cases.push_back(covariance({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.01, 0, 1), Eigen::Vector3d(0.02, 0, 1), Eigen::Vector3d(0.03, 0, 1)}));
  cases.push_back(covariance({Eigen::Vector3d(0, 0, 1), Eigen::Vector3d(0.01, 0, 1), Eigen::Vector3d(0, 0.01, 1), Eigen::Vector3d(0.01, 0.01, 1)}));
  int worse = 0;
  double worst = 0;
  for (const Eigen::Matrix3d& c : cases) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c);
    Eigen::Vector3d n(0, 0, 0);
    const bool ok = vd::smallest_eigenvector(c, n);
    ASSERT_EQ(ok, es.info() == Eigen::Success);
    if (!ok) continue;
    const Eigen::Vector3d e = es.eigenvectors().col(0).normalized();
    ASSERT_NEAR(n.norm(), 1.0, 1e-12);
    const double angle = n.cross(e).norm();  // sin of the angle between them, either sign
    worst = std::max(worst, angle);
    if (angle > 1e-8) ++worse;
  }
  EXPECT_EQ(worse, 0) << "worst " << worst << " rad of " << cases.size();
}
