// Geometry inside one cluster's estimation: see cluster_geometry.hpp.
#include "cluster_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include <Eigen/Dense>

namespace vacgrasp::perception::detail {
namespace {

struct Fit {
  bool ok = false;
  double c = 0, r = 0;
  double rms = 0;
  double sigma_c = 0;  // standard error of c from the Gauss-Newton normal matrix and the rms
  int used = 0;
};

// Gauss-Newton stops once a step moves (c, r) by less than this. The fits
// converge linearly here at a rate of about 1/4 a step (~8 steps from a
// centimetre off to the old 1e-7 m stop), so the answer is within ~1/3 of the
// last step (rate / (1 - rate)) of the converged one: a few micrometres,
// far below the 2 mm an origin may be off (Table I) and the 0.1 mm the
// accuracy bench reports; test Internals.CircleFitStopWithinMicrometresOfTheFullIteration
// bounds it against the 1e-7 m iteration on random arcs. Each step spared is a
// pass over every end-view point (est15b: test58's largest estimation item).
constexpr double kStepStop_m = 1e-5;

// Gauss-Newton on (c, r) of the circle centred at (c, r): residual |p - (c, r)| - r.
Fit gauss_newton_on_table(const std::vector<Eigen::Vector2d>& pts, double c, double r) {
  Fit f;
  if (pts.size() < 3) return f;
  Eigen::Matrix2d JtJ = Eigen::Matrix2d::Zero();
  for (int it = 0; it < 20; ++it) {
    // The normal equations' sums as scalars: J J^T's two off-diagonal entries
    // are the same product (j0 j1 == j1 j0), so three sums, not Eigen's four,
    // each with the products and the order of additions Eigen's
    // `JtJ += J * J.transpose(); Jte += J * (d - r);` had (bit for bit).
    double s00 = 0, s01 = 0, s11 = 0, e0 = 0, e1 = 0;
    const Eigen::Vector2d* const data = pts.data();
    const std::size_t count = pts.size();
    std::size_t i = 0;
#ifdef __SSE2__
    // Two points at a time: the per-point quantities (du, dh, d, j0, j1, e and
    // the five products) in the two lanes of SSE2 registers, each lane the
    // scalar loop's IEEE operations (no FMA in this build, so the same
    // roundings), then the sums in the point order, so bit for bit the scalar
    // loop. Signs: a = du / d = -j0 and b = dh / d + 1 = -j1 exactly (rounding
    // to nearest is symmetric), so j0 j0 = a a, j0 j1 = a b, j1 j1 = b b, and
    // e0 += j0 e is e0 -= a e (x - y is x + (-y) by definition). std::max(1e-9, s)
    // is s when 1e-9 < s, else 1e-9 (NaN too): _mm_max_pd(s, 1e-9) gives the same.
    // About half the instructions of the scalar loop (~42 a point and
    // iteration, the estimator's largest item on lying cylinders).
    const __m128d vc = _mm_set1_pd(c), vr = _mm_set1_pd(r), tiny = _mm_set1_pd(1e-9), one = _mm_set1_pd(1.0);
    for (; i + 2 <= count; i += 2) {
      const __m128d p0 = _mm_loadu_pd(data[i].data()), p1 = _mm_loadu_pd(data[i + 1].data());
      const __m128d du = _mm_sub_pd(_mm_unpacklo_pd(p0, p1), vc), dh = _mm_sub_pd(_mm_unpackhi_pd(p0, p1), vr);
      const __m128d d = _mm_max_pd(_mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(du, du), _mm_mul_pd(dh, dh))), tiny);
      const __m128d a = _mm_div_pd(du, d), b = _mm_add_pd(_mm_div_pd(dh, d), one), e = _mm_sub_pd(d, vr);
      const __m128d aa = _mm_mul_pd(a, a), ab = _mm_mul_pd(a, b), bb = _mm_mul_pd(b, b);
      const __m128d ae = _mm_mul_pd(a, e), be = _mm_mul_pd(b, e);
      s00 += _mm_cvtsd_f64(aa);
      s01 += _mm_cvtsd_f64(ab);
      s11 += _mm_cvtsd_f64(bb);
      e0 -= _mm_cvtsd_f64(ae);
      e1 -= _mm_cvtsd_f64(be);
      s00 += _mm_cvtsd_f64(_mm_unpackhi_pd(aa, aa));
      s01 += _mm_cvtsd_f64(_mm_unpackhi_pd(ab, ab));
      s11 += _mm_cvtsd_f64(_mm_unpackhi_pd(bb, bb));
      e0 -= _mm_cvtsd_f64(_mm_unpackhi_pd(ae, ae));
      e1 -= _mm_cvtsd_f64(_mm_unpackhi_pd(be, be));
    }
#endif
    for (; i < count; ++i) {
      const Eigen::Vector2d& p = data[i];
      // sqrt of the sum of squares, not std::hypot (~57 instructions a call, the
      // estimator's largest item on lying cylinders: 7.9 M of test57's 43 M): du,
      // dh are metres, far from overflow and underflow, and the two are within
      // 2 ulp (test Internals.CircleFitDistanceSqrtIsHypotWithinTwoUlp).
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
    if (step.norm() < kStepStop_m) break;
  }
  if (!(std::isfinite(c) && std::isfinite(r) && r > 0)) return f;
  double e2 = 0;
  // The residuals' distance as in the loop (sqrt of the sum of squares, within
  // 2 ulp of hypot, which cost 1.0 M of test57's 36.7 M here).
  std::size_t i = 0;
#ifdef __SSE2__
  {  // two at a time, the sum in the point order (as the loop above)
    const __m128d vc = _mm_set1_pd(c), vr = _mm_set1_pd(r);
    for (; i + 2 <= pts.size(); i += 2) {
      const __m128d p0 = _mm_loadu_pd(pts[i].data()), p1 = _mm_loadu_pd(pts[i + 1].data());
      const __m128d du = _mm_sub_pd(_mm_unpacklo_pd(p0, p1), vc), dh = _mm_sub_pd(_mm_unpackhi_pd(p0, p1), vr);
      const __m128d e = _mm_sub_pd(_mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(du, du), _mm_mul_pd(dh, dh))), vr);
      const __m128d ee = _mm_mul_pd(e, e);
      e2 += _mm_cvtsd_f64(ee);
      e2 += _mm_cvtsd_f64(_mm_unpackhi_pd(ee, ee));
    }
  }
#endif
  for (; i < pts.size(); ++i) {
    const Eigen::Vector2d& p = pts[i];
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

std::vector<Eigen::Vector2d> above(const std::vector<Eigen::Vector2d>& pts, double h_min) {
  std::vector<Eigen::Vector2d> out;
  for (const Eigen::Vector2d& p : pts)
    if (p.y() >= h_min) out.push_back(p);
  return out;
}

// The cap: surface normals within 45 deg of up (h >= r (1 + cos 45 deg)). A
// surface element whose normal is tilted by t from up sees the table under the
// view factor (1 - cos t) / 2: 15 % at 45 deg, 50 % at the flank (90 deg).
constexpr double kCapHeightOverR = 1.0 + 0.70710678118654752;
// Two fits differ by more than this many standard errors of their difference: a bias.
constexpr double kBiasSigmas = 3.0;
// A smaller difference is not worth the cap's extra noise: half the 2 mm an
// origin may be off (docs/benchmarks.md, Table I targets). Also a floor for the
// standard errors, which assume independent noise (quantised depth is not).
constexpr double kMinBias_m = 0.001;
// Samples across the cap, at least: two on each shoulder of the crest, or the
// cap alone does not fix a centre and a radius.
constexpr double kCapSamplesAcross = 4.0;
// Fewer points do not hold two parameters against the noise.
constexpr std::size_t kMinFitPoints = 10;

}  // namespace

TableCircle fit_circle_on_table(const std::vector<Eigen::Vector2d>& pts, double c0, double r0, double spacing_m) {
  TableCircle out;
  Fit all = gauss_newton_on_table(pts, c0, r0);
  if (!all.ok) return out;
  // The upper half (above the axis), then the cap, each started from the previous fit.
  Fit chosen = all;
  const std::vector<Eigen::Vector2d> half = above(pts, all.r);
  if (half.size() >= kMinFitPoints) {
    const Fit h = gauss_newton_on_table(half, all.c, all.r);
    if (h.ok) chosen = h;
  }
  // The cap must hold a few samples across to fix a centre and a radius on its
  // own: 2 r sin 45 deg = 14 mm on a 2 cm stick, 3 samples at 4-5 mm.
  const bool cap_resolved = 2.0 * 0.70710678118654752 * chosen.r >= kCapSamplesAcross * spacing_m;
  const std::vector<Eigen::Vector2d> cap = cap_resolved ? above(pts, kCapHeightOverR * chosen.r) : std::vector<Eigen::Vector2d>{};
  if (cap.size() >= kMinFitPoints && cap.size() < static_cast<std::size_t>(chosen.used)) {
    const Fit k = gauss_newton_on_table(cap, chosen.c, chosen.r);
    // The cap is a subset of the half: without bias both estimate the same c,
    // and their difference has variance sigma_cap^2 - sigma_half^2 (the
    // half's estimate is the more efficient one). A larger difference is the
    // half's bias (multipath on the flank): then the cap, else the half (less noise).
    if (k.ok) {
      const double sigma_diff = std::sqrt(std::max(0.0, k.sigma_c * k.sigma_c - chosen.sigma_c * chosen.sigma_c));
      if (std::abs(k.c - chosen.c) > std::max(kBiasSigmas * sigma_diff, kMinBias_m)) chosen = k;
    }
  }
  out.ok = true;
  out.c = chosen.c;
  out.r = chosen.r;
  out.rms = chosen.rms;
  out.used = chosen.used;
  return out;
}

namespace {
// The face band of a square section: 2.5 robust sigmas hold 99 % of a Gaussian
// face's points; at least 1 mm (quantised depth has a MAD of zero).
constexpr double kFaceBandSigmas = 2.5;
constexpr double kMinFaceBand_m = 0.001;
double median_of(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}
}  // namespace

SquareSection fit_square_section(const std::vector<Eigen::Vector2d>& pts, double top0, double band_m) {
  SquareSection out;
  std::vector<double> low_u;
  for (const Eigen::Vector2d& p : pts)
    if (p.y() < top0 - band_m) low_u.push_back(p.x());
  if (low_u.size() < kMinFitPoints || pts.size() < 2 * kMinFitPoints) return out;
  double top = top0, wall = median_of(low_u);
  for (int it = 0; it < 5; ++it) {
    std::vector<double> top_h, wall_u;
    for (const Eigen::Vector2d& p : pts)
      (std::abs(p.y() - top) < std::abs(p.x() - wall) ? top_h : wall_u).push_back(std::abs(p.y() - top) < std::abs(p.x() - wall) ? p.y() : p.x());
    if (top_h.size() < kMinFitPoints || wall_u.size() < kMinFitPoints) return out;
    top = median_of(top_h);
    wall = median_of(wall_u);
  }
  // The face's far edge: the extreme of the points ON the face, within
  // kFaceBandSigmas robust sigmas (MAD) of its height. Why: mixed pixels past
  // the far edge lie on the lines of sight between the face and the table
  // behind it, below the face and beyond its edge, yet nearer the face's line
  // than the wall's; as face points they put the far edge 3-5 mm out on a
  // time-of-flight camera (a 2 cm batten 2-3 mm too wide, +10-15 % of volume).
  std::vector<double> face_dev;
  for (const Eigen::Vector2d& p : pts) {
    const double dt = std::abs(p.y() - top), dw = std::abs(p.x() - wall);
    if (dt < dw) face_dev.push_back(dt);
  }
  if (face_dev.empty()) return out;
  const double band = std::max(kMinFaceBand_m, kFaceBandSigmas * 1.4826 * median_of(face_dev));
  double e2 = 0, face_min = 1e300, face_max = -1e300, face_mean = 0;
  int face_n = 0;
  for (const Eigen::Vector2d& p : pts) {
    const double dt = std::abs(p.y() - top), dw = std::abs(p.x() - wall);
    e2 += std::min(dt, dw) * std::min(dt, dw);
    if (dt < dw && dt <= band) {
      face_min = std::min(face_min, p.x());
      face_max = std::max(face_max, p.x());
      face_mean += p.x();
      ++face_n;
    }
  }
  if (face_n == 0) return out;
  // The face lies on the side of the wall where its points are.
  out.far = face_mean / face_n > wall ? face_max : face_min;
  out.ok = std::abs(out.far - wall) > 0 && top > 0;
  out.top = top;
  out.wall = wall;
  out.rms = std::sqrt(e2 / static_cast<double>(pts.size()));
  return out;
}

bool square_matches_circle(const SquareSection& sq, double r) {
  const double d = 2.0 * r, tol = 0.25 * d;
  return sq.ok && std::abs(std::abs(sq.far - sq.wall) - d) <= tol && std::abs(sq.top - d) <= tol;
}

double table_circle_rms(const std::vector<Eigen::Vector2d>& pts, double c, double r) {
  if (pts.empty()) return 0;
  double e2 = 0;
  for (const Eigen::Vector2d& p : pts) e2 += std::pow(std::hypot(p.x() - c, p.y() - r) - r, 2);
  return std::sqrt(e2 / static_cast<double>(pts.size()));
}

AxisExtent dense_axis_extent(const std::vector<double>& x, double x0, double x1, double bin_m) {
  AxisExtent out{x0, x1};
  if (!(bin_m > 0) || !(x1 > x0)) return out;
  const int bins = static_cast<int>(std::ceil((x1 - x0) / bin_m));
  if (bins < 4) return out;
  std::vector<int> count(static_cast<std::size_t>(bins), 0);
  for (double v : x) count[static_cast<std::size_t>(std::clamp(static_cast<int>((v - x0) / bin_m), 0, bins - 1))] += 1;
  std::vector<int> sorted = count;
  std::nth_element(sorted.begin(), sorted.begin() + bins / 2, sorted.end());
  const double median = sorted[static_cast<std::size_t>(bins / 2)];
  if (!(median > 0)) return out;
  auto fill = [&](int i) { return i < 0 || i >= bins ? 0.0 : std::min(1.0, count[static_cast<std::size_t>(i)] / median); };
  int lo = 0, hi = bins - 1;
  while (lo < bins && 2 * count[static_cast<std::size_t>(lo)] < median) ++lo;
  while (hi >= 0 && 2 * count[static_cast<std::size_t>(hi)] < median) --hi;
  if (hi - lo < 2) return out;
  // A sharp end (no mixed pixels) leaves at most one sparse bin past the dense
  // ones, the bin the end falls in: the extreme point is then the end. A tail
  // of two bins or more is mixed pixels: the end inside the last dense bin
  // (its fill says how much of it) and the next one out.
  if (lo >= 2) out.lo = std::max(x0, x0 + (lo + 1) * bin_m - (fill(lo) + fill(lo - 1)) * bin_m);
  if (hi <= bins - 3) out.hi = std::min(x1, x0 + hi * bin_m + (fill(hi) + fill(hi + 1)) * bin_m);
  return out;
}

namespace {
// The normal equations of h = a + b x + c y: sum of (1, x, y)(1, x, y)^T and of (1, x, y) h.
struct SlopeMoments {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d r = Eigen::Vector3d::Zero();
};
bool solve_slope(const SlopeMoments& m, Eigen::Vector2d& slope) {
  if (!(m.A(0, 0) >= 3) || std::abs(m.A.determinant()) < 1e-24 * std::max(1.0, m.A(0, 0) * m.A(0, 0) * m.A(0, 0))) return false;
  const Eigen::Vector3d coef = m.A.ldlt().solve(m.r);
  if (!coef.allFinite()) return false;
  slope = coef.tail<2>();
  return true;
}
}  // namespace

TopTilt top_tilt(const std::vector<Eigen::Vector3d>& xyh) {
  TopTilt out;
  if (xyh.size() < 2 * kMinFitPoints) return out;
  // Centred coordinates: the normal matrix stays well conditioned far from the table origin.
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const Eigen::Vector3d& p : xyh) {
    mean += p;
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  mean /= static_cast<double>(xyh.size());
  const double wx = std::max(1e-9, (x1 - x0) / kTiltBlocks), wy = std::max(1e-9, (y1 - y0) / kTiltBlocks);
  // Each block's moments once; a block left out is the total minus its own.
  std::vector<SlopeMoments> block(static_cast<std::size_t>(kTiltBlocks * kTiltBlocks));
  SlopeMoments total;
  for (const Eigen::Vector3d& p : xyh) {
    const int bx = std::clamp(static_cast<int>((p.x() - x0) / wx), 0, kTiltBlocks - 1);
    const int by = std::clamp(static_cast<int>((p.y() - y0) / wy), 0, kTiltBlocks - 1);
    const Eigen::Vector3d q = p - mean;
    const Eigen::Vector3d row(1.0, q.x(), q.y());
    SlopeMoments& m = block[static_cast<std::size_t>(by * kTiltBlocks + bx)];
    m.A += row * row.transpose();
    m.r += row * q.z();
  }
  for (const SlopeMoments& m : block) {
    total.A += m.A;
    total.r += m.r;
  }
  if (!solve_slope(total, out.slope)) return out;
  std::vector<Eigen::Vector2d> loo;
  for (const SlopeMoments& m : block) {
    if (m.A(0, 0) == 0) continue;  // no point in the block
    SlopeMoments rest;
    rest.A = total.A - m.A;
    rest.r = total.r - m.r;
    Eigen::Vector2d s;
    if (!solve_slope(rest, s)) return out;  // one block holds what fixes the plane: no judgement
    loo.push_back(s);
  }
  out.blocks = static_cast<int>(loo.size());
  out.tilt_rad = std::atan(out.slope.norm());
  if (out.blocks < kTiltBlocksMin) return out;
  Eigen::Vector2d loo_mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& s : loo) loo_mean += s;
  loo_mean /= static_cast<double>(loo.size());
  // The spread along the tilt's own direction (any direction when there is no tilt).
  const Eigen::Vector2d dir = out.slope.norm() > 0 ? Eigen::Vector2d(out.slope.normalized()) : Eigen::Vector2d(1.0, 0.0);
  double var = 0;
  for (const Eigen::Vector2d& s : loo) var += std::pow((s - loo_mean).dot(dir), 2);
  var *= static_cast<double>(loo.size() - 1) / static_cast<double>(loo.size());
  out.se_rad = std::atan(std::sqrt(var));
  out.ok = true;
  out.resolved = out.tilt_rad > kTiltSigmas * out.se_rad;
  return out;
}

double halton_unit(unsigned i, unsigned base, double shift_unit) {
  double f = 1.0 / base, r = 0;
  if (base == 2 && std::numeric_limits<unsigned>::digits == 32) {
    // Base 2: every term of the digit loop below is a power of two (exact) and
    // every partial sum has at most 32 significant bits (exact in a double), so
    // the loop's r is exactly the bit-reversed i times 2^-32: the same double,
    // without ~8 instructions a digit (the first frame's 4000 points).
    unsigned v = i;
    v = ((v >> 1) & 0x55555555u) | ((v & 0x55555555u) << 1);
    v = ((v >> 2) & 0x33333333u) | ((v & 0x33333333u) << 2);
    v = ((v >> 4) & 0x0f0f0f0fu) | ((v & 0x0f0f0f0fu) << 4);
    v = ((v >> 8) & 0x00ff00ffu) | ((v & 0x00ff00ffu) << 8);
    v = (v >> 16) | (v << 16);
    r = static_cast<double>(v) * 0x1p-32;
    i = 0;
  }
  for (; i > 0; i /= base, f /= base) r += f * (i % base);
  r += shift_unit;
  return r >= 1.0 ? r - 1.0 : r;
}

double cylinder_length_fraction(const std::vector<unsigned char>& on, int nx, int ny, double origin_x, double cell,
                                int crest_row, int section_rows, double x0, double x1) {
  if (!(x1 > x0) || !(cell > 0) || nx <= 0 || ny <= 0 || on.size() < static_cast<std::size_t>(nx) * ny) return 0.0;
  const int lo = std::max(0, crest_row - std::max(0, section_rows));
  const int hi = std::min(ny - 1, crest_row + std::max(0, section_rows));
  double covered = 0;
  for (int a = 0; a < nx; ++a) {
    bool any = false;
    for (int b = lo; b <= hi && !any; ++b) any = on[static_cast<std::size_t>(b) * nx + a] != 0;
    if (!any) continue;
    const double c0 = origin_x + a * cell, c1 = c0 + cell;
    covered += std::max(0.0, std::min(c1, x1) - std::max(c0, x0));
  }
  return std::clamp(covered / (x1 - x0), 0.0, 1.0);
}

namespace {
// The top's pieces (the largest region and, joining pieces, each region of at
// least min_region_cells distinct cells) and whether the top is a rim: what both
// ways of finding the cells (counting sort, comparison sort) decide the same way.
void mark_pieces(const std::vector<TopBandPoint>& band, int regions, int largest_region,
                 const std::vector<std::size_t>& cells_of_region, std::size_t min_region_cells, bool join_pieces,
                 VisibleTop& out) {
  for (int r = 0; r < regions; ++r) {
    const bool piece = r == largest_region || (join_pieces && cells_of_region[r] >= min_region_cells);
    out.region_in_top[r] = piece;
    out.pieces += piece;
  }
  std::size_t in_pieces = 0;
  for (const TopBandPoint& p : band) in_pieces += p.region >= 0 && p.region < regions && out.region_in_top[p.region];
  out.rim = join_pieces && 2 * in_pieces < band.size();
}

// visible_top() by the cells' order found with a counting sort: band points
// grouped by cell, ascending, each group in the band's order (what the stable
// sort by cell gives), with no comparison sort (the two sorts were 2.5 M of
// 40 M estimation instructions on mOSD test59). Per cell group the distinct
// regions are found with a per-region stamp: the same (region, cell) pairs as
// the sorted unique list. The same counts, and the same sums in the same order.
// Returns false (nothing written) when a cell is negative or the cells span
// more than 8 per band point plus 4096 (the bucket array would cost more than
// the sort; the caller then sorts).
bool visible_top_by_cells(const std::vector<TopBandPoint>& band, int regions, int largest_region,
                          std::size_t min_region_cells, bool join_pieces, VisibleTop& out) {
  int max_cell = -1;
  for (const TopBandPoint& p : band) {
    if (p.cell < 0) return false;
    max_cell = std::max(max_cell, p.cell);
  }
  const std::size_t span = static_cast<std::size_t>(max_cell) + 1;
  if (span > 8 * band.size() + 4096) return false;
  // Counting sort of the band's indices by cell (stable).
  std::vector<int> start(span + 1, 0);
  for (const TopBandPoint& p : band) ++start[static_cast<std::size_t>(p.cell) + 1];
  for (std::size_t c = 0; c < span; ++c) start[c + 1] += start[c];
  std::vector<int> order(band.size());
  {
    std::vector<int> next(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < band.size(); ++i) order[static_cast<std::size_t>(next[static_cast<std::size_t>(band[i].cell)]++)] = static_cast<int>(i);
  }
  // Distinct cells per region: a region counts a cell once (stamped with the cell).
  std::vector<std::size_t> cells_of_region(out.region_in_top.size(), 0);
  std::vector<int> stamp(out.region_in_top.size(), -1);
  for (std::size_t c = 0; c < span; ++c)
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const int r = band[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])].region;
      if (r < 0 || r >= regions || stamp[static_cast<std::size_t>(r)] == static_cast<int>(c)) continue;
      stamp[static_cast<std::size_t>(r)] = static_cast<int>(c);
      ++cells_of_region[static_cast<std::size_t>(r)];
    }
  mark_pieces(band, regions, largest_region, cells_of_region, min_region_cells, join_pieces, out);
  auto in_top = [&](const TopBandPoint& p) { return p.region >= 0 && p.region < regions && out.region_in_top[p.region]; };
  // Mean of the per-cell means of the top's points, cells ascending.
  for (std::size_t c = 0; c < span; ++c) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int count = 0;
    for (int k = start[c]; k < start[c + 1]; ++k) {
      const TopBandPoint& p = band[static_cast<std::size_t>(order[static_cast<std::size_t>(k)])];
      if (!out.rim && !in_top(p)) continue;
      sum += p.xy;
      ++count;
    }
    if (count == 0) continue;
    out.centroid += sum / count;
    ++out.cells;
  }
  if (out.cells > 0) out.centroid /= static_cast<double>(out.cells);
  return true;
}
}  // namespace

VisibleTop visible_top(const std::vector<TopBandPoint>& band, int regions, int largest_region,
                       std::size_t min_region_cells, bool join_pieces) {
  VisibleTop out;
  out.region_in_top.assign(static_cast<std::size_t>(std::max(0, regions)), 0);
  if (largest_region < 0 || largest_region >= regions) return out;
  if (visible_top_by_cells(band, regions, largest_region, min_region_cells, join_pieces, out)) return out;
  // Distinct cells per region, and below the per-cell sums in ascending cell
  // order, from sorted arrays instead of a std::set per region and a std::map of
  // cells (a node allocation per point: 3.4 M of a 20-object frame's 49 M
  // estimation instructions). The same counts, and the same sums in the same
  // order (a stable sort keeps the band's order within a cell).
  std::vector<std::pair<int, int>> region_cell;  // (region, cell)
  region_cell.reserve(band.size());
  for (const TopBandPoint& p : band)
    if (p.region >= 0 && p.region < regions) region_cell.emplace_back(p.region, p.cell);
  std::sort(region_cell.begin(), region_cell.end());
  region_cell.erase(std::unique(region_cell.begin(), region_cell.end()), region_cell.end());
  std::vector<std::size_t> cells_of_region(out.region_in_top.size(), 0);
  for (const auto& rc : region_cell) ++cells_of_region[rc.first];
  mark_pieces(band, regions, largest_region, cells_of_region, min_region_cells, join_pieces, out);
  auto in_top = [&](const TopBandPoint& p) { return p.region >= 0 && p.region < regions && out.region_in_top[p.region]; };
  // Mean of the per-cell means of the top's points.
  std::vector<const TopBandPoint*> top;
  top.reserve(band.size());
  for (const TopBandPoint& p : band)
    if (out.rim || in_top(p)) top.push_back(&p);
  std::stable_sort(top.begin(), top.end(), [](const TopBandPoint* a, const TopBandPoint* b) { return a->cell < b->cell; });
  for (std::size_t i = 0; i < top.size();) {
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    int count = 0;
    const int cell = top[i]->cell;
    for (; i < top.size() && top[i]->cell == cell; ++i) {
      sum += top[i]->xy;
      ++count;
    }
    out.centroid += sum / count;
    ++out.cells;
  }
  if (out.cells > 0) out.centroid /= static_cast<double>(out.cells);
  return out;
}

}  // namespace vacgrasp::perception::detail
