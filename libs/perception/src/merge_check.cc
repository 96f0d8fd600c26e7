// Objects that touch: a top-view analysis of one cluster, shared by the
// organized and the voxel path (docs/perception.md, "Touching objects").
//
// Seen from above (projected along the table normal) a cluster is a height map.
// The tops of boxes, books, cartons and bottles are large patches of that map
// parallel to the table. One object has one such top (or none: cylinders,
// bowls); two objects that touch have two, at different heights when their
// heights differ. So:
//  - patches at heights that differ by more than the sensor can blur (and by at
//    least min_object_height_m, the smallest thing the segmenter calls an
//    object) are STRONG evidence: the cluster is split, every point going to
//    the nearest top that is not below it;
//  - weaker evidence (two disjoint tops at one height, points well above the
//    only top, a strongly non-convex footprint) only raises merged_suspected.
// Every threshold is in raster cells (1.5 x the measured point spacing) or in
// multiples of the noise measured on the patches themselves, so it follows the
// camera distance and the sensor instead of the scenes it was tried on.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Cholesky>

#include "geometry2d.hpp"
#include "internal.hpp"
#include "merge_check.hpp"

namespace vacgrasp::perception::detail {

Eigen::Vector2d cell_plane_slope(const Eigen::Matrix3d& A, const Eigen::Vector3d& rhs) {
  const double tiny = std::numeric_limits<double>::min();
  if (A(1, 0) == 0 && A(2, 0) == 0 && A(2, 1) == 0 && A(0, 1) == 0 && A(0, 2) == 0 && A(1, 2) == 0 &&
      std::abs(A(0, 0)) > tiny && std::abs(A(1, 1)) > tiny && std::abs(A(2, 2)) > tiny) {
    const double c0 = rhs(0) / A(0, 0), c1 = rhs(1) / A(1, 1), c2 = rhs(2) / A(2, 2);
    // The LDLT's triangular solves add 0 x (each other row): exact only for finite rows.
    if (std::isfinite(rhs(0)) && std::isfinite(rhs(1)) && std::isfinite(rhs(2)) && std::isfinite(c0) &&
        std::isfinite(c1) && std::isfinite(c2))
      return {c1, c2};
  }
  const Eigen::Vector3d c = A.ldlt().solve(rhs);
  return {c(1), c(2)};
}

bool cell_slope_within(const Eigen::Matrix3d& A, const Eigen::Vector3d& rhs, double tan_max) {
  const bool symmetric = A(1, 0) == 0 && A(2, 0) == 0 && A(2, 1) == 0;
  if (!symmetric) {
    // Cramer's rule: rows 1 and 2 of the adjugate of the symmetric A.
    const double a = A(0, 0), b = A(0, 1), cc = A(0, 2), d = A(1, 1), e = A(1, 2), f = A(2, 2);
    const double c10 = cc * e - b * f, c11 = a * f - cc * cc, c12 = b * cc - a * e;
    const double c20 = b * e - cc * d, c22 = a * d - b * b;
    const double det = a * (d * f - e * e) + b * c10 + cc * c20;
    const double s1 = (c10 * rhs(0) + c11 * rhs(1) + c12 * rhs(2)) / det;
    const double s2 = (c20 * rhs(0) + c12 * rhs(1) + c22 * rhs(2)) / det;
    const double mag = std::sqrt(s1 * s1 + s2 * s2);
    // Decided here only when the slope is clear of the limit by far more than
    // the two solves can differ (kSlopeAgreement); a near or non-finite case
    // goes to the LDLT below.
    if (std::isfinite(mag) && std::abs(mag - tan_max) > kSlopeAgreement) return mag < tan_max;
  } else if (A(0, 1) == 0 && A(0, 2) == 0 && A(1, 2) == 0 && tan_max > 0) {
    // cell_plane_slope's diagonal case: the slope is (rhs1 / A11, rhs2 / A22),
    // the same divisions. Its hypot is decided from the sum of squares when
    // that is clear of tan_max^2 by a relative 1e-9: the sum of squares carries
    // a relative error of at most 3 ulp (~7e-16) and hypot one ulp, so the
    // comparison cannot come out otherwise; nearer, or anything cell_plane_slope
    // would hand to the LDLT (a tiny diagonal, a non-finite value), falls through.
    const double tiny = std::numeric_limits<double>::min();
    if (std::abs(A(0, 0)) > tiny && std::abs(A(1, 1)) > tiny && std::abs(A(2, 2)) > tiny) {
      const double c0 = rhs(0) / A(0, 0), c1 = rhs(1) / A(1, 1), c2 = rhs(2) / A(2, 2);
      const double q = c1 * c1 + c2 * c2, t2 = tan_max * tan_max;
      if (std::isfinite(rhs(0)) && std::isfinite(rhs(1)) && std::isfinite(rhs(2)) && std::isfinite(c0) &&
          std::isfinite(c1) && std::isfinite(c2) && std::isfinite(t2)) {
        if (q <= t2 * (1 - 1e-9)) return true;
        if (q >= t2 * (1 + 1e-9)) return false;
      }
    }
  }
  const Eigen::Vector2d slope = cell_plane_slope(A, rhs);
  return std::hypot(slope(0), slope(1)) <= tan_max;
}

namespace {

// A patch must hold a square of kPatchCoreCells x kPatchCoreCells cells (at
// 1.5 x the point spacing: 7.5 x 7.5 samples; 3.8 cm at the default 5 mm
// spacing) to count as the top of an object: smaller flat bits are the crest
// strip of a lying cylinder, a cap, a rim or noise.
constexpr int kPatchCoreCells = 5;
// Two tops are at different heights when they differ by more than this many
// noise sigmas (sigma measured on the patches: depth noise plus disparity steps).
constexpr double kStepSigmas = 6.0;
// A footprint is strongly non-convex when the part of its convex hull that no
// point covers is more than this fraction of the hull AND holds an uncovered
// kPatchCoreCells square (room for another object's top: a ragged border, the
// staircase of a slanted edge or the unseen back strip of a cylinder are long
// but thin; the missing arm of an L is not). Both areas are counted on the same
// raster (the hull of the footprint's solid cells), so border cells count the
// same way in both and a convex object's ratio stays near 1 at any point
// spacing. An L of three equal squares misses 0.143 of its hull, a T 0.25.
constexpr double kNotchMinFraction = 0.12;
// A ledge: a flat patch too small for a top of its own (no kPatchCoreCells
// core) that still holds a 3 x 3 square of its cells but for kLedgeMissing
// (3 x 3 is the window of the flatness test itself, so nothing smaller is
// known to be flat; two cells of it may be noise or a border cell, as the
// full core allows 3 of 25). It counts only as the lower level under a full
// top (see find_patches): what a taller object standing on a lower one leaves
// visible of the lower top, a strip along each side or a corner beside it, is
// narrower than a core when the upper object covers most of that top.
constexpr int kLedgeMissing = 2;
// A ledge is kept only under an upper level's edge: the higher level rises
// within kLedgeWallRings cells of it (the flatness test's 3 x 3 window makes
// the ledge's last flat cell one short of the wall, whose cell holds the upper
// top's edge: 2 rings). That is what an object standing on a lower one leaves
// of the lower top. A small low top with the higher level further off is a low
// object's corner beside a taller one, not under it: split off, it would be a
// part holding only that corner (its walls go to the nearer tall level), so it
// is no evidence to split on.
constexpr int kLedgeWallRings = 2;

struct TopView {
  Raster occ;                      // cells holding points (before closing)
  std::vector<float> hmax;         // highest point per cell, -inf when empty
  std::vector<int> cell_of_point;  // -1 outside the raster
  std::vector<double> h;           // height above the table per point
  std::vector<Vec2> xy;            // table-frame coordinates per point
  TableFrame frame;                // table frame in CCS
  Eigen::Vector3f to_ccs(double x, double y, double h) const {
    return (frame.p0 + x * frame.e1 + y * frame.e2 + h * frame.Z).cast<float>();
  }
};

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Point spacing of the highest surface, from the area of the convex hull of the
// points within top_band_m of the top and their number (the top is sampled more
// sparsely than walls seen edge-on, so the spacing of all points would be too
// small). The top is the (n/200)-th highest point, as in the estimator, so a few
// flying pixels above the object do not make a "band" of three points.
double top_spacing(const std::vector<Vec2>& xy, const std::vector<double>& h, double top_band_m) {
  std::vector<double> sorted = h;
  const std::size_t k = std::min(sorted.size() - 1, std::max<std::size_t>(2, sorted.size() / 200));
  std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end(), std::greater<double>());
  const double top = sorted[k];
  std::vector<Vec2> band;
  for (std::size_t i = 0; i < h.size(); ++i)
    if (h[i] >= top - top_band_m && h[i] <= top + top_band_m) band.push_back(xy[i]);
  if (band.size() < 20) return 0.0;  // the caller's floor (the leaf size) applies
  return std::sqrt(std::max(0.0, polygon_area(convex_hull(band))) / static_cast<double>(band.size()));
}

TopView make_top_view(const std::vector<Eigen::Vector3f>& pts, const Plane& table, double leaf_m, double top_band_m) {
  TopView tv;
  tv.frame = table_frame(table);
  const Eigen::Vector3d e1 = tv.frame.e1, e2 = tv.frame.e2, Z = tv.frame.Z, p0 = tv.frame.p0;
  const std::size_t n = pts.size();
  tv.xy.resize(n);
  tv.h.resize(n);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = pts[i].cast<double>() - p0;
    tv.xy[i] = Vec2(q.dot(e1), q.dot(e2));
    tv.h[i] = q.dot(Z);
    x0 = std::min(x0, tv.xy[i].x()); x1 = std::max(x1, tv.xy[i].x());
    y0 = std::min(y0, tv.xy[i].y()); y1 = std::max(y1, tv.xy[i].y());
  }
  // At most 4 leaves: both paths sample to about one leaf at the median depth,
  // and a top at 1.5 x that depth seen at 60 deg incidence is 3 leaves apart.
  const double cell = std::clamp(1.5 * top_spacing(tv.xy, tv.h, top_band_m), leaf_m, 4.0 * leaf_m);
  tv.occ.init(x0, y0, x1, y1, cell, 2);  // margin: the closing (1 cell) and an empty border for the hole fill
  tv.hmax.assign(tv.occ.on.size(), -std::numeric_limits<float>::infinity());
  tv.cell_of_point.assign(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int a = tv.occ.ix(tv.xy[i].x()), b = tv.occ.iy(tv.xy[i].y());
    if (!tv.occ.inside(a, b)) continue;
    const int k = b * tv.occ.nx + a;
    tv.cell_of_point[i] = k;
    tv.occ.on[k] = 1;
    tv.hmax[k] = std::max(tv.hmax[k], static_cast<float>(tv.h[i]));
  }
  return tv;
}

struct Patch {
  std::vector<int> cells;
  double height_m = 0;
  double sigma_m = 0;       // robust residual of the cell heights about the patch plane
  bool reaches_outside = false;
  double ring_higher_fraction = 0;  // of the occupied cells around it, those clearly higher
  bool ledge = false;               // no kPatchCoreCells core, a 3 x 3 one (kLedgeMissing)
};

// Large patches of the height map parallel to the table, and the ledges below
// them (kLedgeMissing). min_step_m: the smallest height step between two
// objects' tops (the segmenter's min_object_height_m).
std::vector<Patch> find_patches(const TopView& tv, double max_slope_rad, double min_step_m) {
  const int nx = tv.occ.nx, ny = tv.occ.ny;
  const double cell = tv.occ.cell;
  // Whether the raster's two outer rings are empty (make_top_view leaves a
  // 2-cell margin, which rounding at the low edge can shave to 1 cell): then
  // every cell within 2 of an occupied cell is inside, and the windows below
  // (3 x 3 around occupied cells, 5 x 5 around patch cells, all occupied) need
  // no bounds test. Checked, not assumed; when not, every test is made.
  bool border_empty = nx >= 5 && ny >= 5;
  for (int b = 0; b < ny && border_empty; ++b)
    for (int a = 0; a < nx; ++a) {
      if (b >= 2 && b < ny - 2 && a >= 2 && a < nx - 2) a = nx - 3;  // the inner cells of the row
      else if (tv.occ.at(a, b)) { border_empty = false; break; }
    }
  // The lambdas hold copies (flag, sizes, data pointers), not references: the
  // loops below store to unsigned char arrays, which may alias anything, so
  // values read through references would be reloaded after every store.
  const bool no_bounds = border_empty;
  // Whether the outer ring alone is empty (what a 3 x 3 window of an occupied
  // cell needs; the two-ring test above fails whenever rounding shaved the
  // margin to one cell).
  bool ring_empty = nx >= 3 && ny >= 3;
  for (int a = 0; a < nx && ring_empty; ++a) ring_empty = !tv.occ.at(a, 0) && !tv.occ.at(a, ny - 1);
  for (int b = 0; b < ny && ring_empty; ++b) ring_empty = !tv.occ.at(0, b) && !tv.occ.at(nx - 1, b);
  const unsigned char* const on_cells = tv.occ.on.data();
  const float* const hmax = tv.hmax.data();
  auto near_inside = [no_bounds, nx, ny](int a, int b) { return no_bounds || (a >= 0 && b >= 0 && a < nx && b < ny); };
  auto occupied = [near_inside, on_cells, nx](int a, int b) {
    return near_inside(a, b) && on_cells[static_cast<std::size_t>(b) * nx + a];
  };
  auto hm = [hmax, nx](int a, int b) { return static_cast<double>(hmax[static_cast<std::size_t>(b) * nx + a]); };

  // Height noise between neighbouring cells (flat tops dominate a top view; a
  // slope only makes this larger, i.e. the test more cautious).
  std::vector<double> diffs;
  for (int b = 0; b < ny; ++b)
    for (int a = 0; a + 1 < nx; ++a)
      if (on_cells[static_cast<std::size_t>(b) * nx + a] && on_cells[static_cast<std::size_t>(b) * nx + a + 1])
        diffs.push_back(std::abs(hm(a, b) - hm(a + 1, b)));  // (both inside: no bounds test)
  if (diffs.size() < 10) return {};
  const double neighbour_noise = 1.4826 * median(diffs);  // ~ sqrt(2) sigma of one cell
  const double tan_max = std::tan(max_slope_rad);
  // Neighbouring cells of one top: within 4 noise sigmas plus the allowed slope.
  const double grow_tol = 4.0 * neighbour_noise + cell * tan_max + 1e-4;

  // Flat cells: local least-squares plane of the 3x3 cell heights, slope below the limit.
  // The window's geometry (s, sx, sy, sxx, sxy, syy, hence A and its determinant)
  // depends only on which of its 9 cells are occupied: computed once per
  // occupancy mask, by the same additions in the same order as a per-cell sum
  // (each sum is its own chain of additions, so splitting the heights' sums off
  // leaves every bit as it was); only sh, sxh, syh are summed per cell.
  struct WindowGeometry {
    bool ready = false, usable = false;  // usable: s >= 5 and |det A| >= 1e-18
    Eigen::Matrix3d A;
  };
  std::array<WindowGeometry, 512> geometry;
  auto geometry_of = [&](unsigned mask) -> const WindowGeometry& {
    WindowGeometry& g = geometry[mask];
    if (g.ready) return g;
    g.ready = true;
    double s = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (int db = -1; db <= 1; ++db)
      for (int da = -1; da <= 1; ++da) {
        if (!(mask >> (da + 1 + 3 * (db + 1)) & 1u)) continue;
        const double x = da * cell, y = db * cell;
        s += 1; sx += x; sy += y; sxx += x * x; sxy += x * y; syy += y * y;
      }
    if (s < 5) return g;
    g.A << s, sx, sy, sx, sxx, sxy, sy, sxy, syy;
    g.usable = !(std::abs(g.A.determinant()) < 1e-18);
    return g;
  };
  std::vector<unsigned char> flat(tv.occ.on.size(), 0);
  if (ring_empty) {
    // The same windows through row pointers (every window of an occupied cell
    // is inside). A full window (all 9 cells, the inside of a top) is summed
    // written out: the same additions in the same order, less those of the
    // centre column's x = 0 and the centre row's y = 0 terms, which add +0 or
    // -0 to a sum that is never -0 (it starts at +0, and a round-to-nearest sum
    // is -0 only when both terms are), i.e. leave it unchanged.
    const double neg = -1 * cell;  // da * cell for da = -1, as the loop computes it
    for (int b = 1; b < ny - 1; ++b) {
      const std::size_t row = static_cast<std::size_t>(b) * nx;
      const unsigned char* const o1 = on_cells + row;
      const unsigned char* const o0 = o1 - nx;
      const unsigned char* const o2 = o1 + nx;
      const float* const h1 = hmax + row;
      const float* const h0 = h1 - nx;
      const float* const h2 = h1 + nx;
      for (int a = 1; a < nx - 1; ++a) {
        if (!o1[a]) continue;
        const unsigned mask = (o0[a - 1] ? 1u : 0u) | (o0[a] ? 2u : 0u) | (o0[a + 1] ? 4u : 0u) |
                              (o1[a - 1] ? 8u : 0u) | 16u | (o1[a + 1] ? 32u : 0u) | (o2[a - 1] ? 64u : 0u) |
                              (o2[a] ? 128u : 0u) | (o2[a + 1] ? 256u : 0u);
        double sh = 0, sxh = 0, syh = 0;
        if (mask == 511u) {
          const double z00 = h0[a - 1], z01 = h0[a], z02 = h0[a + 1];
          const double z10 = h1[a - 1], z11 = h1[a], z12 = h1[a + 1];
          const double z20 = h2[a - 1], z21 = h2[a], z22 = h2[a + 1];
          sh += z00; sh += z01; sh += z02; sh += z10; sh += z11; sh += z12; sh += z20; sh += z21; sh += z22;
          sxh += neg * z00; sxh += cell * z02; sxh += neg * z10; sxh += cell * z12; sxh += neg * z20; sxh += cell * z22;
          syh += neg * z00; syh += neg * z01; syh += neg * z02; syh += cell * z20; syh += cell * z21; syh += cell * z22;
        } else {
          const unsigned char* const o[3] = {o0, o1, o2};
          const float* const hr[3] = {h0, h1, h2};
          for (int db = -1; db <= 1; ++db)
            for (int da = -1; da <= 1; ++da) {
              if (!o[db + 1][a + da]) continue;
              const double x = da * cell, y = db * cell, z = hr[db + 1][a + da];
              sh += z; sxh += x * z; syh += y * z;
            }
        }
        const WindowGeometry& g = geometry_of(mask);
        if (!g.usable) continue;
        if (cell_slope_within(g.A, Eigen::Vector3d(sh, sxh, syh), tan_max)) flat[row + a] = 1;
      }
    }
  } else
  for (int b = 0; b < ny; ++b)
    for (int a = 0; a < nx; ++a) {
      if (!occupied(a, b)) continue;
      unsigned mask = 0;
      double sh = 0, sxh = 0, syh = 0;
      for (int db = -1; db <= 1; ++db)
        for (int da = -1; da <= 1; ++da) {
          if (!occupied(a + da, b + db)) continue;
          mask |= 1u << (da + 1 + 3 * (db + 1));
          const double x = da * cell, y = db * cell, z = hm(a + da, b + db);
          sh += z; sxh += x * z; syh += y * z;
        }
      const WindowGeometry& g = geometry_of(mask);
      if (!g.usable) continue;
      if (cell_slope_within(g.A, Eigen::Vector3d(sh, sxh, syh), tan_max)) flat[static_cast<std::size_t>(b) * nx + a] = 1;
    }

  // Connected flat cells with continuous heights.
  std::vector<int> label(flat.size(), -1);
  const int window_offsets[9] = {-nx - 1, -nx, -nx + 1, -1, 0, 1, nx - 1, nx, nx + 1};
  std::vector<Patch> patches;
  std::vector<int> stack;
  for (std::size_t k0 = 0; k0 < flat.size(); ++k0) {
    if (!flat[k0] || label[k0] >= 0) continue;
    Patch p;
    const int id = static_cast<int>(patches.size());
    label[k0] = id;
    stack.assign(1, static_cast<int>(k0));
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      p.cells.push_back(k);
      if (ring_empty) {
        // A flat cell is occupied, so its 3 x 3 window is inside: the same
        // neighbours in the same order, by offset.
        const double hk = hmax[k];
        for (const int off : window_offsets) {
          const int kk = k + off;
          if (!flat[kk] || label[kk] >= 0 || std::abs(static_cast<double>(hmax[kk]) - hk) > grow_tol) continue;
          label[kk] = id;
          stack.push_back(kk);
        }
        continue;
      }
      const int a = k % nx, b = k / nx;
      for (int db = -1; db <= 1; ++db)
        for (int da = -1; da <= 1; ++da) {
          const int aa = a + da, bb = b + db;
          if (!near_inside(aa, bb)) continue;
          const int kk = bb * nx + aa;
          if (!flat[kk] || label[kk] >= 0 || std::abs(hm(aa, bb) - hm(a, b)) > grow_tol) continue;
          label[kk] = id;
          stack.push_back(kk);
        }
    }
    patches.push_back(std::move(p));
  }

  // Keep the patches that hold a kPatchCoreCells square (all but 3 of its
  // cells: a few noisy cells inside a top do not disqualify it, but a strip one
  // cell narrower, e.g. the crest of a lying cylinder, does not pass).
  const int r = kPatchCoreCells / 2;
  std::vector<Patch> kept;
  for (std::size_t id = 0; id < patches.size(); ++id) {
    Patch& p = patches[id];
    if (p.cells.size() < 9) continue;  // fewer cells than a 3 x 3 square: neither a top nor a ledge
    auto holds_square = [&](int half, int min_in) {
      for (int k : p.cells) {
        const int a = k % nx, b = k / nx;
        int in = 0;
        for (int db = -half; db <= half; ++db)
          for (int da = -half; da <= half; ++da)
            if (near_inside(a + da, b + db) && label[static_cast<std::size_t>(b + db) * nx + a + da] == static_cast<int>(id)) ++in;
        if (in >= min_in) return true;
      }
      return false;
    };
    // The full core (all but 3 of a kPatchCoreCells square), else a ledge's.
    const bool core = static_cast<int>(p.cells.size()) >= kPatchCoreCells * kPatchCoreCells - 3 &&
                      holds_square(r, kPatchCoreCells * kPatchCoreCells - 3);
    if (!core) {
      if (!holds_square(1, 9 - kLedgeMissing)) continue;
      p.ledge = true;
    }
    // Height and noise: plane through the cell heights, robust residual.
    std::vector<Eigen::Vector3f> q;
    std::vector<double> hs;
    for (int k : p.cells) {
      q.emplace_back(static_cast<float>((k % nx) * cell), static_cast<float>((k / nx) * cell), tv.hmax[k]);
      hs.push_back(tv.hmax[k]);
    }
    p.height_m = median(hs);
    Plane fit;
    if (fit_plane(q, fit)) {
      std::vector<double> res;
      for (const auto& v : q) res.push_back(std::abs(fit.distance(v.cast<double>())));
      p.sigma_m = 1.4826 * median(res);
    }
    p.sigma_m = std::max(p.sigma_m, neighbour_noise / std::sqrt(2.0));
    // Its surroundings: empty cells (the outside of the footprint) and higher cells.
    int ring = 0, higher = 0;
    for (int k : p.cells) {
      const int a = k % nx, b = k / nx;
      for (int db = -1; db <= 1; ++db)
        for (int da = -1; da <= 1; ++da) {
          const int aa = a + da, bb = b + db;
          if (!ring_empty && !tv.occ.inside(aa, bb)) { p.reaches_outside = true; continue; }  // (a 3 x 3 window)
          const int kk = bb * nx + aa;
          if (label[kk] == static_cast<int>(id)) continue;
          if (!tv.occ.on[kk]) { p.reaches_outside = true; continue; }
          ++ring;
          if (tv.hmax[kk] > p.height_m + kStepSigmas * p.sigma_m) ++higher;
        }
    }
    p.ring_higher_fraction = ring > 0 ? static_cast<double>(higher) / ring : 0.0;
    kept.push_back(std::move(p));
  }
  // The inside of a container (a mug's or a bowl's bottom) is a flat patch
  // enclosed by higher cells (the rim): not the top of another object.
  kept.erase(std::remove_if(kept.begin(), kept.end(),
                            [](const Patch& p) { return !p.reaches_outside && p.ring_higher_fraction > 0.5; }),
             kept.end());
  // A ledge is kept only as the visible part of a lower object's top under a
  // full top: below the highest full patch by the step of the levels
  // (analyse_merge's step_of: more than the sensor blurs, at least the smallest
  // object), reaching the footprint's outside and with the top rising beside
  // it (kLedgeWallRings). Alone, or at a full top's
  // height, a small flat piece is the crest of a lying cylinder, a cap, a rim
  // or a bit of a top's edge: no evidence of a second object.
  bool full_top = false;
  double top_h = 0.0, top_sigma = 0.0;
  for (const Patch& p : kept)
    if (!p.ledge && (!full_top || p.height_m > top_h)) full_top = true, top_h = p.height_m, top_sigma = p.sigma_m;
  // Whether a cell above half the ledge's step lies within kLedgeWallRings
  // rings (8-neighbour, over occupied cells) of the ledge.
  auto top_rises_beside = [&](const Patch& p) {
    std::vector<unsigned char> seen(tv.occ.on.size(), 0);
    std::vector<int> cur = p.cells, nxt;
    for (int k : p.cells) seen[k] = 1;
    for (int d = 0; d < kLedgeWallRings && !cur.empty(); ++d) {
      nxt.clear();
      for (int k : cur)
        for (int db = -1; db <= 1; ++db)
          for (int da = -1; da <= 1; ++da) {
            const int aa = k % nx + da, bb = k / nx + db;
            if (!tv.occ.inside(aa, bb)) continue;
            const int kk = bb * nx + aa;
            if (seen[kk] || !tv.occ.on[kk]) continue;
            seen[kk] = 1;
            if (tv.hmax[kk] > p.height_m + 0.5 * (top_h - p.height_m)) return true;
            nxt.push_back(kk);
          }
      cur.swap(nxt);
    }
    return false;
  };
  kept.erase(std::remove_if(kept.begin(), kept.end(),
                            [&](const Patch& p) {
                              if (!p.ledge) return false;
                              if (!full_top || !p.reaches_outside) return true;
                              const double step = std::max(min_step_m, kStepSigmas * std::max(p.sigma_m, top_sigma));
                              if (p.height_m > top_h - step) return true;
                              return !top_rises_beside(p);
                            }),
             kept.end());
  return kept;
}

// Chamfer distance (in cells) from a set of seed cells over the whole raster.
std::vector<float> distance_from(const std::vector<int>& seeds, int nx, int ny) {
  std::vector<float> d(static_cast<std::size_t>(nx) * ny, 1e9f);
  for (int k : seeds) d[k] = 0;
  const float o = 1.0f, g = 1.41421356f;
  for (int b = 0; b < ny; ++b)
    for (int a = 0; a < nx; ++a) {
      float& v = d[static_cast<std::size_t>(b) * nx + a];
      if (a > 0) v = std::min(v, d[static_cast<std::size_t>(b) * nx + a - 1] + o);
      if (b > 0) {
        v = std::min(v, d[static_cast<std::size_t>(b - 1) * nx + a] + o);
        if (a > 0) v = std::min(v, d[static_cast<std::size_t>(b - 1) * nx + a - 1] + g);
        if (a + 1 < nx) v = std::min(v, d[static_cast<std::size_t>(b - 1) * nx + a + 1] + g);
      }
    }
  for (int b = ny - 1; b >= 0; --b)
    for (int a = nx - 1; a >= 0; --a) {
      float& v = d[static_cast<std::size_t>(b) * nx + a];
      if (a + 1 < nx) v = std::min(v, d[static_cast<std::size_t>(b) * nx + a + 1] + o);
      if (b + 1 < ny) {
        v = std::min(v, d[static_cast<std::size_t>(b + 1) * nx + a] + o);
        if (a + 1 < nx) v = std::min(v, d[static_cast<std::size_t>(b + 1) * nx + a + 1] + g);
        if (a > 0) v = std::min(v, d[static_cast<std::size_t>(b + 1) * nx + a - 1] + g);
      }
    }
  return d;
}

// The span [x_lo, x_hi] of a convex polygon on the line at y (one interval;
// empty, x_lo > x_hi, when the line misses it).
void hull_span(const std::vector<Vec2>& hull, double y, double& x_lo, double& x_hi) {
  x_lo = 1e300, x_hi = -1e300;
  for (std::size_t e = 0; e < hull.size(); ++e) {
    const Vec2& p = hull[e];
    const Vec2& q = hull[(e + 1) % hull.size()];
    if ((p.y() - y) * (q.y() - y) > 0 || p.y() == q.y()) continue;
    const double x = p.x() + (y - p.y()) / (q.y() - p.y()) * (q.x() - p.x());
    x_lo = std::min(x_lo, x);
    x_hi = std::max(x_hi, x);
  }
}

// Strongly non-convex footprint (L, T, U shapes): see kNotchMinFraction.
// notch_height_m: where the notch points are placed for the occlusion test
// (the cluster's top level: a part hidden by an occluder is hidden there).
bool non_convex_footprint(const TopView& tv, double notch_height_m, std::string* why,
                          std::vector<Eigen::Vector3f>* notch_ccs) {
  Raster occ = tv.occ;
  close_and_fill(occ, 1);
  const int nx = occ.nx, ny = occ.ny;
  // The hull of the solid part of the footprint: an opening (3x3) drops what is
  // thinner than three cells, i.e. the sparse rows a surface seen at a grazing
  // angle leaves (the back of a cylinder) and flying pixels, which would
  // otherwise inflate the hull of a convex object.
  std::vector<Vec2> solid;
  {
    auto on = [&](int a, int b) { return a >= 0 && b >= 0 && a < nx && b < ny && occ.on[static_cast<std::size_t>(b) * nx + a]; };
    // Erosion (3x3): only its first and last cell per row are needed, since
    // the dilation of the opening then spans one more cell each way and row.
    // Each row's first eroded cell is found scanning from the left, its last
    // from the right, each stopping at the first hit: the same two cells as
    // testing every cell of the row.
    auto eroded = [&](int a, int b) {
      if (!occ.on[static_cast<std::size_t>(b) * nx + a]) return false;
      for (int db = -1; db <= 1; ++db)
        for (int da = -1; da <= 1; ++da)
          if (!on(a + da, b + db)) return false;
      return true;
    };
    std::vector<int> eroded_first(ny, nx), eroded_last(ny, -1);
    for (int b = 0; b < ny; ++b) {
      int first = 0;
      while (first < nx && !eroded(first, b)) ++first;
      if (first == nx) continue;
      int last = nx - 1;
      while (last > first && !eroded(last, b)) --last;
      eroded_first[b] = first;
      eroded_last[b] = last;
    }
    std::vector<int> row_first(ny, nx), row_last(ny, -1);
    for (int b = 0; b < ny; ++b)
      for (int db = -1; db <= 1; ++db) {
        const int bb = b + db;
        if (bb < 0 || bb >= ny || eroded_last[bb] < 0) continue;
        row_first[b] = std::min(row_first[b], std::max(0, eroded_first[bb] - 1));
        row_last[b] = std::max(row_last[b], std::min(nx - 1, eroded_last[bb] + 1));
      }
    // The hull of the cells (their outer corners), from the ends of each row.
    for (int b = 0; b < ny; ++b) {
      if (row_last[b] < 0) continue;
      for (double x : {occ.origin_x + row_first[b] * occ.cell, occ.origin_x + (row_last[b] + 1) * occ.cell})
        for (double y : {occ.origin_y + b * occ.cell, occ.origin_y + (b + 1) * occ.cell}) solid.emplace_back(x, y);
    }
  }
  const std::vector<Vec2> hull = convex_hull(solid);
  if (hull.size() < 3) return false;
  std::vector<unsigned char> missing(occ.on.size(), 0);
  int hull_cells = 0, missing_cells = 0;
  for (int b = 0; b < ny; ++b) {
    const double y = occ.cell_center_y(b);
    double x_lo, x_hi;
    hull_span(hull, y, x_lo, x_hi);
    for (int a = 0; a < nx; ++a) {
      const double x = occ.cell_center_x(a);
      if (x < x_lo || x > x_hi) continue;
      ++hull_cells;
      if (!occ.at(a, b)) { missing[static_cast<std::size_t>(b) * nx + a] = 1; ++missing_cells; }
    }
  }
  if (hull_cells == 0 || missing_cells < kNotchMinFraction * hull_cells) return false;
  // A notch that could hold another object's top: a kPatchCoreCells square
  // entirely uncovered. The staircase of a slanted border and the unseen back
  // strip of a cylinder are long but thin; the missing arm of an L is not.
  const int r = kPatchCoreCells / 2;
  int largest = 0;
  for (int b = r; b + r < ny; ++b)
    for (int a = r; a + r < nx; ++a) {
      if (!missing[static_cast<std::size_t>(b) * nx + a]) continue;
      bool all = true;
      for (int db = -r; db <= r && all; ++db)
        for (int da = -r; da <= r && all; ++da) all = missing[static_cast<std::size_t>(b + db) * nx + a + da] != 0;
      largest += all ? 1 : 0;
      // The notch in CCS, at the cluster's top: what an occluder would hide.
      if (all && notch_ccs) notch_ccs->push_back(tv.to_ccs(occ.cell_center_x(a), occ.cell_center_y(b), notch_height_m));
    }
  if (largest == 0) return false;
  if (why) {
    std::ostringstream m;
    m << "footprint covers " << static_cast<int>(100.0 * (hull_cells - missing_cells) / hull_cells + 0.5)
      << " % of its convex hull (" << largest << " cells of " << occ.cell * 1000
      << " mm are centres of an uncovered " << kPatchCoreCells << "x" << kPatchCoreCells << " square)";
    *why = m.str();
  }
  return true;
}

}  // namespace

namespace {
// The cells between disjoint flat tops at one height (the cells of the convex
// hull of their cells that are in none of them), for the caller's occlusion
// test: an empty cell there is either seen through (the table between two
// objects) or hidden by a nearer object (one top with an object lying across
// it); a cell seen well below the tops is a valley between two objects; a cell
// at their height that is not flat says neither.
void tops_gap(const TopView& tv, const std::vector<Patch>& patches, const std::vector<int>& level, double step_m,
              MergeAnalysis& out) {
  const Raster& occ = tv.occ;
  std::vector<unsigned char> in_top(occ.on.size(), 0);
  std::vector<Vec2> centres;
  double height = 0;
  std::size_t cells = 0;
  for (int i : level) {
    for (int k : patches[i].cells) {
      in_top[static_cast<std::size_t>(k)] = 1;
      centres.emplace_back(occ.cell_center_x(k % occ.nx), occ.cell_center_y(k / occ.nx));
    }
    height += patches[i].height_m * static_cast<double>(patches[i].cells.size());
    cells += patches[i].cells.size();
  }
  if (cells == 0) return;
  height /= static_cast<double>(cells);
  const std::vector<Vec2> hull = convex_hull(std::move(centres));
  if (hull.size() < 3) return;
  for (int b = 0; b < occ.ny; ++b) {
    const double y = occ.cell_center_y(b);
    double x_lo, x_hi;
    hull_span(hull, y, x_lo, x_hi);
    for (int a = 0; a < occ.nx; ++a) {
      const double x = occ.cell_center_x(a);
      const std::size_t k = static_cast<std::size_t>(b) * occ.nx + a;
      if (x < x_lo || x > x_hi || in_top[k]) continue;
      if (!occ.on[k]) out.tops_gap_ccs.push_back(tv.to_ccs(x, y, height));
      else if (tv.hmax[k] < height - step_m) ++out.tops_gap_seen_cells;
    }
  }
}
}  // namespace

MergeAnalysis analyse_merge(const std::vector<Eigen::Vector3f>& points, const Plane& table, const SegmenterConfig& c,
                            bool allow_split, bool footprint_reliable) {
  MergeAnalysis out;
  out.part_of_point.assign(points.size(), 0);
  if (points.size() < 20) return out;
  const TopView tv = make_top_view(points, table, c.leaf_size_m, 0.008);
  const int nx = tv.occ.nx, ny = tv.occ.ny;
  out.cell_m = tv.occ.cell;
  std::vector<Patch> patches = find_patches(tv, 15.0 * M_PI / 180.0, c.min_object_height_m);
  std::sort(patches.begin(), patches.end(), [](const Patch& a, const Patch& b) { return a.height_m < b.height_m; });

  std::ostringstream why;
  // Height levels: patches closer than the step threshold are one level.
  auto step_of = [&](const Patch& a, const Patch& b) {
    return std::max(c.min_object_height_m, kStepSigmas * std::max(a.sigma_m, b.sigma_m));
  };
  std::vector<std::vector<int>> levels;  // patch indices, lowest level first
  for (std::size_t i = 0; i < patches.size(); ++i) {
    if (!levels.empty() && patches[i].height_m - patches[levels.back().back()].height_m < step_of(patches[i], patches[levels.back().back()]))
      levels.back().push_back(static_cast<int>(i));
    else
      levels.push_back({static_cast<int>(i)});
  }
  for (const auto& lv : levels)
    if (lv.size() > 1) {
      out.merged_suspected = true;
      why << lv.size() << " disjoint flat tops at " << static_cast<int>(patches[lv[0]].height_m * 1000 + 0.5) << " mm; ";
      tops_gap(tv, patches, lv, step_of(patches[lv[0]], patches[lv[0]]), out);
    }
  out.tops_only = out.merged_suspected;
  // Points well above the highest flat top, over a top-sized area: an object
  // without a flat top (a bottle, a lying cylinder) against one with.
  if (!patches.empty()) {
    const Patch& top = patches.back();
    const double above = top.height_m + step_of(top, top);
    std::vector<unsigned char> cell_above(tv.occ.on.size(), 0);
    int cells = 0;
    for (std::size_t i = 0; i < points.size(); ++i)
      if (tv.h[i] > above && tv.cell_of_point[i] >= 0 && !cell_above[tv.cell_of_point[i]]) {
        cell_above[tv.cell_of_point[i]] = 1;
        ++cells;
      }
    if (cells >= kPatchCoreCells * kPatchCoreCells) {
      out.merged_suspected = true;
      out.tops_only = false;
      why << cells << " cells higher than the highest flat top; ";
    }
  }

  // Strong evidence: flat tops at different heights, the lower reaching the
  // footprint's outside (not a container's inside). Split: each point goes to
  // the horizontally nearest level that is not below it.
  bool split = allow_split && levels.size() >= 2;
  if (split) {
    bool lower_reaches_outside = false;
    for (std::size_t l = 0; l + 1 < levels.size(); ++l)
      for (int i : levels[l]) lower_reaches_outside |= patches[i].reaches_outside;
    split = lower_reaches_outside;
  }
  if (split) {
    std::vector<std::vector<float>> dist;
    std::vector<double> level_top;
    for (const auto& lv : levels) {
      std::vector<int> seeds;
      double top = -1e300;
      for (int i : lv) {
        seeds.insert(seeds.end(), patches[i].cells.begin(), patches[i].cells.end());
        top = std::max(top, patches[i].height_m + kStepSigmas * 0.5 * patches[i].sigma_m);
      }
      dist.push_back(distance_from(seeds, nx, ny));
      level_top.push_back(top);
    }
    // A level whose top lies on a lower level's top stands on it (a stack): at
    // least half of its top's cells inside the minimum-area rectangle of the
    // lower level's flat tops (a box's top is a rectangle, seen around the
    // upper box in a U or an L, also where the upper box hides a strip of it
    // from the camera or cuts it in two; the split already takes the tops of
    // one level for one object). A tall box beside a low one, fronts flush,
    // has the low top on one side only, outside that rectangle. A stacked
    // object's walls end at the top it stands on, so a point at or below that
    // top is not the upper object's: in a flush stack the lower box's front
    // face lies under the upper box's front edge (nearest to the upper top in
    // the top view) and is the lower box's.
    std::vector<Rect2> level_rect;
    for (const auto& lv : levels) {
      std::vector<Vec2> cells;
      for (int i : lv)
        for (int k : patches[i].cells) cells.emplace_back(k % nx, k / nx);
      level_rect.push_back(min_area_rect(convex_hull(cells)));
    }
    std::vector<int> stands_on(levels.size(), -1);
    for (std::size_t u = 1; u < levels.size(); ++u)
      for (std::size_t l = u; l-- > 0 && stands_on[u] < 0;) {
        const Rect2& r = level_rect[l];
        std::size_t cells = 0, inside = 0;
        for (int i : levels[u])
          for (int k : patches[i].cells) {  // cell centres: the rectangle's cells reach half a cell beyond
            const Vec2 q(k % nx, k / nx);
            const double x = q.dot(r.axis_major), y = q.dot(r.axis_minor);
            ++cells;
            inside += x >= r.min_major - 0.5 && x <= r.max_major + 0.5 && y >= r.min_minor - 0.5 && y <= r.max_minor + 0.5;
          }
        if (2 * inside >= cells) stands_on[u] = static_cast<int>(l);
      }
    const double tol = std::max(0.5 * c.min_object_height_m, 3.0 * patches.back().sigma_m);
    std::vector<int> count(levels.size(), 0);
    std::size_t unexplained = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
      const int k = tv.cell_of_point[i];
      int best = -1;
      float best_d = 1e30f;
      for (std::size_t l = 0; l < levels.size(); ++l) {
        if (tv.h[i] > level_top[l] + tol) continue;  // a point cannot be above its object's top
        if (stands_on[l] >= 0 && tv.h[i] <= level_top[stands_on[l]]) continue;  // nor below what it stands on
        const float d = k >= 0 ? dist[l][k] : 1e9f;
        if (d < best_d) { best_d = d; best = static_cast<int>(l); }
      }
      if (best < 0) { ++unexplained; best = static_cast<int>(levels.size()) - 1; }
      out.part_of_point[i] = best;
      ++count[best];
    }
    // The split must explain the cluster: nearly every point below some top, every part an object.
    const bool parts_ok = std::all_of(count.begin(), count.end(), [&](int n) { return n >= c.cluster_min_points; });
    if (unexplained * 50 <= points.size() && parts_ok) {
      out.parts = static_cast<int>(levels.size());
      why << "split at flat tops of heights";
      for (const auto& lv : levels) why << " " << static_cast<int>(patches[lv[0]].height_m * 1000 + 0.5);
      why << " mm; ";
    } else {
      std::fill(out.part_of_point.begin(), out.part_of_point.end(), 0);
      out.merged_suspected = true;
      out.tops_only = false;
      why << "flat tops at " << levels.size() << " heights, not split (" << unexplained << " points above every top); ";
    }
  }
  if (out.parts == 1 && footprint_reliable) {
    std::string w;
    // The top level: the highest flat top, else the 90th percentile of the
    // heights (a few stray points of a neighbour must not lift it).
    double level = 0;
    if (!patches.empty()) {
      level = patches.back().height_m;
    } else {
      std::vector<double> hs = tv.h;
      std::nth_element(hs.begin(), hs.begin() + hs.size() * 9 / 10, hs.end());
      level = hs[hs.size() * 9 / 10];
    }
    if (non_convex_footprint(tv, level, &w, &out.notch_ccs)) {
      out.footprint_suspected = true;
      why << w << "; ";
    }
  }
  out.reason = why.str();
  return out;
}

double occluded_fraction(const std::vector<Eigen::Vector3f>& notch_ccs, const std::vector<const Cluster*>& others,
                         double cell_m) {
  if (notch_ccs.empty()) return 0.0;
  std::size_t hidden = 0;
  for (const Eigen::Vector3f& p : notch_ccs) {
    const float range = p.norm();
    const Eigen::Vector3f ray = p / range;
    bool behind = false;
    for (const Cluster* c : others) {
      for (const Eigen::Vector3f& q : c->points) {
        const float rq = q.norm();
        // Nearer by more than a cell, and on the ray within a cell at q's range.
        if (rq < range - cell_m && ray.cross(q).squaredNorm() < static_cast<float>(cell_m * cell_m)) { behind = true; break; }
      }
      if (behind) break;
    }
    hidden += behind ? 1 : 0;
  }
  return static_cast<double>(hidden) / static_cast<double>(notch_ccs.size());
}

namespace {
// The hidden-point test of occluded_fraction(), shared so both give the same bits.
inline bool hides(const Eigen::Vector3f& q, float range, const Eigen::Vector3f& ray, double cell_m) {
  const float rq = q.norm();
  // Nearer by more than a cell, and on the ray within a cell at q's range.
  return rq < range - cell_m && ray.cross(q).squaredNorm() < static_cast<float>(cell_m * cell_m);
}
int bin_of(double c, int bins) { return std::clamp(static_cast<int>(std::floor((c + 1.0) * 0.5 * bins)), 0, bins - 1); }
}  // namespace

OccluderIndex::OccluderIndex(const std::vector<Cluster>& clusters) {
  const std::size_t bins = 2u * kBins * kBins;
  std::vector<std::uint32_t> bin_of_entry;
  std::vector<Entry> all;
  min_range_ = std::numeric_limits<float>::infinity();
  for (std::size_t c = 0; c < clusters.size(); ++c)
    for (const Eigen::Vector3f& q : clusters[c].points) {
      const float r = q.norm();
      if (!(r > 0) || !std::isfinite(r)) {
        unbinned_.push_back({q, static_cast<std::uint32_t>(c)});
        continue;
      }
      min_range_ = std::min(min_range_, r);
      const Eigen::Vector3f u = q / r;
      const std::size_t b = (u.z() >= 0 ? 0u : 1u) * kBins * kBins +
                            static_cast<std::size_t>(bin_of(u.y(), kBins)) * kBins + bin_of(u.x(), kBins);
      bin_of_entry.push_back(static_cast<std::uint32_t>(b));
      all.push_back({q, static_cast<std::uint32_t>(c)});
    }
  start_.assign(bins + 1, 0);
  for (std::uint32_t b : bin_of_entry) ++start_[b + 1];
  for (std::size_t b = 0; b < bins; ++b) start_[b + 1] += start_[b];
  entries_.resize(all.size());
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < all.size(); ++i) entries_[fill[bin_of_entry[i]]++] = all[i];
}

double OccluderIndex::occluded_fraction(const std::vector<Eigen::Vector3f>& notch_ccs, std::size_t skip_cluster,
                                        double cell_m) const {
  if (notch_ccs.empty()) return 0.0;
  // A point q passes only when |ray x q| = |q| sin(angle) < cell, so sin(angle) <
  // cell / min_range_. Within 90 deg of the ray its unit vector is then within
  // sqrt(2) sin(angle) of the ray's (chord 2 sin(a/2) <= sqrt(2) sin(a)); beyond
  // 90 deg, within that of the opposite ray. Both neighbourhoods are visited, in
  // both hemispheres (a neighbourhood can straddle unit z = 0), with a margin
  // for float rounding.
  const double reach = std::sqrt(2.0) * cell_m / std::max(1e-9, static_cast<double>(min_range_)) * 1.01 + 1e-4;
  const int span = static_cast<int>(std::ceil(reach / kBin));
  std::size_t hidden = 0;
  for (const Eigen::Vector3f& p : notch_ccs) {
    const float range = p.norm();
    const Eigen::Vector3f ray = p / range;
    bool behind = false;
    for (const Entry& e : unbinned_)
      if (e.cluster != skip_cluster && hides(e.q, range, ray, cell_m)) { behind = true; break; }
    for (int sign = 0; sign < 2 && !behind && std::isfinite(ray.x()); ++sign) {
      const double cx = sign ? -ray.x() : ray.x(), cy = sign ? -ray.y() : ray.y();
      const int bx = bin_of(cx, kBins), by = bin_of(cy, kBins);
      const int x0 = std::max(0, bx - span), x1 = std::min(kBins - 1, bx + span);
      const int y0 = std::max(0, by - span), y1 = std::min(kBins - 1, by + span);
      for (int hemi = 0; hemi < 2 && !behind; ++hemi)
        for (int y = y0; y <= y1 && !behind; ++y) {
          const std::size_t row = static_cast<std::size_t>(hemi) * kBins * kBins + static_cast<std::size_t>(y) * kBins;
          for (std::uint32_t k = start_[row + x0]; k < start_[row + x1 + 1]; ++k) {
            const Entry& e = entries_[k];
            if (e.cluster != skip_cluster && hides(e.q, range, ray, cell_m)) { behind = true; break; }
          }
        }
    }
    if (!std::isfinite(ray.x()) && !behind) {
      // A notch point at the camera centre: no direction, test everything.
      for (const Entry& e : entries_)
        if (e.cluster != skip_cluster && hides(e.q, range, ray, cell_m)) { behind = true; break; }
    }
    hidden += behind ? 1 : 0;
  }
  return static_cast<double>(hidden) / static_cast<double>(notch_ccs.size());
}

}  // namespace vacgrasp::perception::detail
