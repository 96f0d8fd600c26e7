// Side-wall fragments (docs/perception.md, "Side-wall fragments").
//
// A depth camera looking down at a box sees its top and, at a slant, one or two
// of its side walls. Where a wall is seen at a grazing angle the spacing between
// neighbouring pixels on it grows as 1 / cos(incidence) (5 mm spacing becomes
// 29 mm at 80 deg) and passes the cluster tolerance, and the pixels nearest the
// ray direction are dropped as veil: the wall, or a piece of it, comes out as a
// cluster of its own, which is then reported as another object without a top
// (FEW_POINTS, NO_FLAT_TOP). The same happens to the end face of a lying
// cylinder and to the lower part of a can's side.
//
// A cluster F is such a fragment when it is a WALL: its surface is steep almost
// everywhere (at most kMaxFlatFraction of its points have a local surface
// within kFlatSlopeDeg of the table, the slope the estimator counts as a flat
// top), so it offers no place for a vacuum cup. A wall joins the cluster T
// whose side it is:
//  - F stands under T's top: seen from above, F's points lie on or next to T's
//    footprint (the median distance outside the convex hull of T's top view at
//    most cluster_tolerance_m, the segmenter's own "same surface" distance: a
//    vertical wall projects onto its top's edge, give or take the noise);
//  - F is not higher than T's top (its 98th-percentile height at most T's plus
//    ransac_distance_m, the sensor's noise band): a wall hangs from the top it
//    belongs to, it does not rise above it; and F reaches into T's own height
//    range (F's top above T's 2nd-percentile height by that band, or at T's
//    top level within it): a wall that
//    ends where T's points begin is what T stands on (the lower box of a
//    stack, a box with an object lying on it), not T's side;
//  - F touches T in the image: a pixel of F within kWindowPx working-grid pixels
//    of a pixel of T whose 3-D distance is at most kMaxGapTolerances x
//    cluster_tolerance_m (the dropped veil pixels between them).
// Of several such T the one with the nearest footprint wins. When none hosts
// F: the round rim below, then F CONTINUES A WALL T under it (one tall steep
// surface cut by a horizontal seam: T a wall too, F starting where T ends
// within the noise band and standing on T's footprint); something standing on
// an object rises from its flat top, so a T with a top is never taken that way.
// Last, F hangs under a HIDDEN part of T's top: an occluder O that F touches
// and that touches T lies in front of T's top plane along the camera rays, so
// T's footprint extends to where O's rays meet that plane (as far as O reaches)
// and F must stand on it and reach up to T's top (hidden_top_host below).
// A wall that no cluster hosts stays a cluster of its own: it may be a real
// object whose top is hidden (the lower box of a stack). Every length is the
// segmenter's own tolerance or band and every angle is a surface slope, so the
// rule holds for any depth camera and range.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "geometry2d.hpp"
#include "internal.hpp"

namespace vacgrasp::perception::detail {

namespace {

// The slope the estimator counts as a flat top (EstimatorConfig::top_surface_max_slope_deg default).
constexpr double kFlatSlopeDeg = 15.0;
// A wall: at most this share of its points on a flat (cup-holding) surface.
constexpr double kMaxFlatFraction = 0.1;
// Image neighbourhood searched for the host, in working-grid pixels (the veil
// pixels dropped at a grazing edge: one or two on each side).
constexpr int kWindowPx = 4;
constexpr double kMaxGapTolerances = 3.0;
constexpr int kHalfWindow = 2;  // local normals: PCA of 5 x 5 pixels of the same cluster

struct Stats {
  int points = 0;
  int flat = 0;
  double top_m = 0;                 // 98th-percentile height above the table
  double bottom_m = 0;              // 2nd-percentile height
  std::vector<Vec2> top_view;       // points in the table plane
  std::vector<double> height;       // of each point above the table
  std::vector<Vec2> hull;
  int u0 = std::numeric_limits<int>::max(), u1 = -1;  // the image box of its pixels (empty: u0 > u1)
  int v0 = std::numeric_limits<int>::max(), v1 = -1;
  bool wall() const { return points > 0 && flat <= kMaxFlatFraction * points; }
};

double outside_distance(const std::vector<Vec2>& hull, const Vec2& p) {
  if (hull.size() < 2) return hull.empty() ? INFINITY : (hull[0] - p).norm();
  // A hull of two points is a segment (a plane wall's collinear top view): its edges below.
  if (hull.size() >= 3 && in_convex(hull, p)) return 0;
  double d = INFINITY;
  for (std::size_t i = 0; i < hull.size(); ++i) {
    const Vec2& a = hull[i];
    const Vec2& b = hull[(i + 1) % hull.size()];
    const Vec2 ab = b - a;
    const double t = std::clamp((p - a).dot(ab) / std::max(1e-18, ab.squaredNorm()), 0.0, 1.0);
    d = std::min(d, (a + t * ab - p).norm());
  }
  return d;
}

// The pixels within kWindowPx (Chebyshev: the square window the passes below
// scan) of a pixel of `src` (an image box, inclusive) for which in(x, y) holds:
// over `src` grown by kWindowPx and clipped to the grid (`out`), row by row
// (out.x1 - out.x0 + 1 per row). A square window is a row window of a column
// window, so two passes of prefix counts give it at a few instructions per pixel
// of the box, where the window scan read 81 labels per pixel of the cluster.
struct Box {
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
};
template <class In>
std::vector<char> near_mask(int W, int H, const Box& src, In in, Box& out) {
  constexpr int r = kWindowPx;
  out = {std::max(0, src.x0 - r), std::min(W - 1, src.x1 + r), std::max(0, src.y0 - r), std::min(H - 1, src.y1 + r)};
  const int sw = src.x1 - src.x0 + 1, sh = src.y1 - src.y0 + 1, w = out.x1 - out.x0 + 1, h = out.y1 - out.y0 + 1;
  std::vector<char> mask(static_cast<std::size_t>(std::max(0, w)) * std::max(0, h), 0);
  if (sw <= 0 || sh <= 0) return mask;
  // Row pass: for each row of src and column x of out, whether in() holds within r columns.
  std::vector<int> prefix(static_cast<std::size_t>(sw) + 1);
  std::vector<int> column(static_cast<std::size_t>(sh + 1) * w, 0);  // column prefix counts over src's rows
  for (int j = 0; j < sh; ++j) {
    const int y = src.y0 + j;
    prefix[0] = 0;
    for (int i = 0; i < sw; ++i) prefix[i + 1] = prefix[i] + (in(src.x0 + i, y) ? 1 : 0);
    for (int i = 0; i < w; ++i) {
      const int x = out.x0 + i;
      const int a = std::max(src.x0, x - r) - src.x0, b = std::min(src.x1, x + r) - src.x0;
      const int row_hit = a <= b && prefix[b + 1] > prefix[a] ? 1 : 0;
      column[static_cast<std::size_t>(j + 1) * w + i] = column[static_cast<std::size_t>(j) * w + i] + row_hit;
    }
  }
  // Column pass: whether any row within r rows of y had a hit in that column.
  for (int k = 0; k < h; ++k) {
    const int y = out.y0 + k;
    const int a = std::max(src.y0, y - r) - src.y0, b = std::min(src.y1, y + r) - src.y0;
    if (a > b) continue;
    const int* hi = column.data() + static_cast<std::size_t>(b + 1) * w;
    const int* lo = column.data() + static_cast<std::size_t>(a) * w;
    char* m = mask.data() + static_cast<std::size_t>(k) * w;
    for (int i = 0; i < w; ++i) m[i] = hi[i] > lo[i];
  }
  return mask;
}

// The median distance of `points` outside `hull` (0 inside).
double median_outside(const std::vector<Vec2>& hull, const std::vector<Vec2>& points) {
  std::vector<double> out;
  out.reserve(points.size());
  for (const Vec2& p : points) out.push_back(outside_distance(hull, p));
  std::nth_element(out.begin(), out.begin() + static_cast<long>(out.size() / 2), out.end());
  return out[out.size() / 2];
}

// Algebraic least-squares circle (Kasa fit) through the points of `sets`.
bool fit_circle(const std::vector<const std::vector<Vec2>*>& sets, Vec2& centre, double& radius) {
  Vec2 mean = Vec2::Zero();
  std::size_t n = 0;
  for (const auto* set : sets)
    for (const Vec2& p : *set) mean += p, ++n;
  if (n < 3) return false;
  mean /= static_cast<double>(n);
  Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  for (const auto* set : sets)
    for (const Vec2& p0 : *set) {
      const Vec2 p = p0 - mean;
      const Eigen::Vector3d row(p.x(), p.y(), 1.0);
      M += row * row.transpose();
      y -= row * p.squaredNorm();
    }
  const Eigen::Vector3d sol = M.ldlt().solve(y);
  if (!sol.allFinite()) return false;
  const Vec2 c(-sol.x() / 2, -sol.y() / 2);
  const double r2 = c.squaredNorm() - sol.z();
  if (!(r2 > 0)) return false;
  radius = std::sqrt(r2);
  centre = c + mean;
  return true;
}

// Both rims on one circle: the circle through the rim points of both has a
// radius of kMinRimRadiusM..kMaxRimRadiusM (the containers of this cell), each
// set's median distance to it is within tol_m, and each set's own circle is
// that circle (centre and radius within match_m): two arcs of different
// circles (two round objects, one behind the other) can be threaded by one
// wider circle, but each keeps its own.
constexpr double kMinRimRadiusM = 0.02, kMaxRimRadiusM = 0.25;
constexpr std::size_t kMinRimPoints = 8;
constexpr double kMinOwnArcDeg = 60.0;
bool one_rim(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double tol_m, double match_m, Vec2& centre,
             double& radius) {
  if (a.size() < kMinRimPoints || b.size() < kMinRimPoints) return false;
  if (!fit_circle({&a, &b}, centre, radius)) return false;
  if (radius < kMinRimRadiusM || radius > kMaxRimRadiusM) return false;
  auto median_residual = [&](const std::vector<Vec2>& set) {
    std::vector<double> r;
    r.reserve(set.size());
    for (const Vec2& p : set) r.push_back(std::abs((p - centre).norm() - radius));
    std::nth_element(r.begin(), r.begin() + static_cast<long>(r.size() / 2), r.end());
    return r[r.size() / 2];
  };
  if (median_residual(a) > tol_m || median_residual(b) > tol_m) return false;
  for (const auto* set : {&a, &b}) {
    // A short arc's own circle is ill-defined (noise bends it): only arcs of at
    // least kMinOwnArcDeg around the common centre are held to it.
    double lo = INFINITY, hi = -INFINITY;
    const Vec2 mid = (std::accumulate(set->begin(), set->end(), Vec2(Vec2::Zero())) / static_cast<double>(set->size())) - centre;
    const double mid_angle = std::atan2(mid.y(), mid.x());
    for (const Vec2& p : *set) {
      const Vec2 d = p - centre;
      const double t = std::remainder(std::atan2(d.y(), d.x()) - mid_angle, 2 * M_PI);
      lo = std::min(lo, t), hi = std::max(hi, t);
    }
    if ((hi - lo) * 180.0 / M_PI < kMinOwnArcDeg) continue;
    Vec2 own_centre;
    double own_radius = 0;
    if (!fit_circle({set}, own_centre, own_radius)) return false;
    if ((own_centre - centre).norm() > match_m || std::abs(own_radius - radius) > match_m) return false;
  }
  return true;
}

}  // namespace

std::vector<int> attach_side_walls(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                   const std::vector<std::int32_t>& label, int clusters, const Plane& table,
                                   const SegmenterConfig& c, std::vector<std::string>* reasons) {
  std::vector<int> group(static_cast<std::size_t>(clusters));
  for (int i = 0; i < clusters; ++i) group[i] = i;
  if (clusters < 2 || W <= 0 || H <= 0) return group;
  const TableFrame f = table_frame(table);
  const double cos_flat = std::cos(kFlatSlopeDeg * M_PI / 180.0);
  const double tol2 = c.cluster_tolerance_m * c.cluster_tolerance_m;
  auto lab = [&](int u, int v) -> std::int32_t {
    if (u < 0 || v < 0 || u >= W || v >= H) return -1;
    return label[static_cast<std::size_t>(v) * W + u];
  };
  std::vector<Stats> s(static_cast<std::size_t>(clusters));
  std::vector<std::vector<double>> heights(static_cast<std::size_t>(clusters));
  // Points per cluster first: `flat` decides only wall() (and is printed only for
  // walls), so a cluster's local-surface PCAs stop once its flat count has passed
  // kMaxFlatFraction of its points: it is not a wall whatever the rest gives. The
  // PCAs were most of this function's cost on an object's flat top.
  // The labelled pixels' grid indices too, in the grid's order: the passes
  // below visit them (and only them) as the walks over the whole grid did; a
  // 640 x 480 frame of 20 objects has ~8,400 of its 307,200 (callgrind: each
  // whole-grid walk cost ~0.5-0.7 M instructions).
  std::vector<int> cluster_points(static_cast<std::size_t>(clusters), 0);
  std::vector<std::int32_t> labelled;
  for (int v = 0; v < H; ++v) {
    const std::int32_t* row = label.data() + static_cast<std::size_t>(v) * W;
    for (int u = skip_unlabelled(row, 0, W); u < W; u = skip_unlabelled(row, u + 1, W))
      if (row[u] >= 0) ++cluster_points[row[u]], labelled.push_back(v * W + u);
  }
  for (const std::int32_t at : labelled) {
    const int v = at / W, u = at % W;
    const std::int32_t l = label[at];
    const Eigen::Vector3d p = pts[at].cast<double>();
    Stats& st = s[l];
    ++st.points;
    if (st.flat > kMaxFlatFraction * cluster_points[l]) continue;  // not a wall already
    // Local surface: PCA of the 5 x 5 pixels of the same cluster within the
    // tolerance, in one pass: the moments of r - p (p is one of them: the
    // window's centre), the covariance from them: the same normal to
    // ~1e-13 rad (the window spans a few cm: the moments' rounding is ~1e-16
    // of its extent squared), without storing the points and reading them
    // twice; inside the grid the window's labels are read without bounds tests.
    int k = 0;
    double sx = 0, sy = 0, sz = 0, xx = 0, yx = 0, zx = 0, yy = 0, zy = 0, zz = 0;
    const bool inside = u >= kHalfWindow && v >= kHalfWindow && u + kHalfWindow < W && v + kHalfWindow < H;
    for (int dv = -kHalfWindow; dv <= kHalfWindow; ++dv)
      for (int du = -kHalfWindow; du <= kHalfWindow; ++du) {
        // Inside the grid the window needs no bounds tests (lab() gives -1 outside).
        const std::size_t w = static_cast<std::size_t>(v + dv) * W + u + du;
        if ((inside ? label[w] : lab(u + du, v + dv)) != l) continue;
        const Eigen::Vector3d d = pts[w].cast<double>() - p;
        if (d.squaredNorm() > 4 * tol2) continue;
        ++k;
        sx += d.x(), sy += d.y(), sz += d.z();
        xx += d.x() * d.x(), yx += d.y() * d.x(), zx += d.z() * d.x();
        yy += d.y() * d.y(), zy += d.z() * d.y(), zz += d.z() * d.z();
      }
    if (k < 6) continue;
    const double inv = 1.0 / k;
    Eigen::Matrix3d cov;  // the lower triangle: all the solver reads
    cov(0, 0) = xx - sx * sx * inv, cov(1, 0) = yx - sy * sx * inv, cov(2, 0) = zx - sz * sx * inv;
    cov(1, 1) = yy - sy * sy * inv, cov(2, 1) = zy - sz * sy * inv, cov(2, 2) = zz - sz * sz * inv;
    cov(0, 1) = cov(1, 0), cov(0, 2) = cov(2, 0), cov(1, 2) = cov(2, 1);
    // The closed form (internal.hpp): within 1e-8 rad of the iterative
    // solver, so only a surface within that of kFlatSlopeDeg can count otherwise.
    Eigen::Vector3d normal;
    if (!smallest_eigenvector(cov, normal)) continue;
    if (std::abs(normal.dot(f.Z)) >= cos_flat) ++st.flat;
  }
  // Every join below is of a wall (touches[l] is filled for walls only): with
  // none, every cluster is its own group, and the heights, top views and hulls
  // (most of this function's cost when no cluster is steep) are not needed.
  if (std::none_of(s.begin(), s.end(), [](const Stats& st) { return st.wall(); })) return group;
  // The heights, top views and image boxes, in the grid order (as the clusters' points).
  // Each list's size is its cluster's point count: reserved, not grown by doubling.
  for (int l = 0; l < clusters; ++l) {
    const std::size_t n = static_cast<std::size_t>(cluster_points[l]);
    heights[l].reserve(n), s[l].height.reserve(n), s[l].top_view.reserve(n);
  }
  for (const std::int32_t at : labelled) {
    const int v = at / W, u = at % W;
    const std::int32_t l = label[at];
    const Eigen::Vector3d p = pts[at].cast<double>();
    Stats& st = s[l];
    heights[l].push_back(table.distance(p));
    st.height.push_back(heights[l].back());
    st.top_view.emplace_back((p - f.p0).dot(f.e1), (p - f.p0).dot(f.e2));
    st.u0 = std::min(st.u0, u), st.u1 = std::max(st.u1, u), st.v0 = std::min(st.v0, v), st.v1 = std::max(st.v1, v);
  }
  for (int l = 0; l < clusters; ++l) {
    std::vector<double>& h = heights[l];
    if (h.empty()) continue;
    const std::size_t at = static_cast<std::size_t>(0.98 * static_cast<double>(h.size() - 1));
    std::nth_element(h.begin(), h.begin() + static_cast<long>(at), h.end());
    s[l].top_m = h[at];
    const std::size_t low = static_cast<std::size_t>(0.02 * static_cast<double>(h.size() - 1));
    std::nth_element(h.begin(), h.begin() + static_cast<long>(low), h.end());
    s[l].bottom_m = h[low];
  }
  // Each cluster's top-view hull, built when a wall first tests it as its host
  // (the same hull of the same points): most clusters of a real clutter frame
  // are no wall's candidate, and the hulls were ~1.5 M instructions there.
  std::vector<char> hull_built(static_cast<std::size_t>(clusters), 0);
  auto hull_of = [&](int t) -> const std::vector<Vec2>& {
    if (!hull_built[t]) s[t].hull = convex_hull(s[t].top_view), hull_built[t] = 1;
    return s[t].hull;
  };
  // Hosts in the image neighbourhood of each wall, within the gap in 3-D.
  const double gap2 = kMaxGapTolerances * kMaxGapTolerances * tol2;
  // 1: image neighbours; 2: image neighbours within the gap in 3-D.
  std::vector<std::vector<char>> touches(static_cast<std::size_t>(clusters));
  for (int l = 0; l < clusters; ++l)
    if (s[l].wall()) touches[l].assign(static_cast<std::size_t>(clusters), 0);
  // A wall pixel whose window holds no other cluster's pixel adds nothing: most
  // of a wall's pixels. Which do, from the wall's box (near_mask), before the scan.
  std::vector<std::vector<char>> foreign_near(static_cast<std::size_t>(clusters));
  std::vector<Box> foreign_box(static_cast<std::size_t>(clusters));
  for (int l = 0; l < clusters; ++l) {
    if (touches[l].empty()) continue;
    const Box src{std::max(0, s[l].u0 - kWindowPx), std::min(W - 1, s[l].u1 + kWindowPx), std::max(0, s[l].v0 - kWindowPx),
                  std::min(H - 1, s[l].v1 + kWindowPx)};
    // The mask costs a few instructions per pixel of the box grown by the window
    // twice, the scan it saves ~81 label reads per wall pixel: only where the
    // box is not mostly empty (a small or thin diagonal wall scans as before).
    const long box_px = static_cast<long>(src.x1 - src.x0 + 1 + 2 * kWindowPx) * (src.y1 - src.y0 + 1 + 2 * kWindowPx);
    if (box_px > 8L * s[l].points) continue;
    foreign_near[l] = near_mask(W, H, src, [&](int x, int y) {
      const std::int32_t t = label[static_cast<std::size_t>(y) * W + x];
      return t >= 0 && t != l;
    }, foreign_box[l]);
  }
  for (const std::int32_t at : labelled) {
    const int v = at / W, u = at % W;
    const std::int32_t l = label[at];
    if (touches[l].empty()) continue;
    const Box& fb = foreign_box[l];
    if (!foreign_near[l].empty() && !foreign_near[l][static_cast<std::size_t>(v - fb.y0) * (fb.x1 - fb.x0 + 1) + (u - fb.x0)])
      continue;
    const Eigen::Vector3f& p = pts[at];
    // The window clipped to the grid by its bounds (lab() gave -1 outside it).
    for (int y = std::max(0, v - kWindowPx); y <= std::min(H - 1, v + kWindowPx); ++y)
      for (int x = std::max(0, u - kWindowPx); x <= std::min(W - 1, u + kWindowPx); ++x) {
        const std::int32_t t = label[static_cast<std::size_t>(y) * W + x];
        if (t < 0 || t == l || touches[l][t] == 2) continue;
        touches[l][t] = (pts[static_cast<std::size_t>(y) * W + x] - p).squaredNorm() <= gap2 ? 2 : 1;
      }
  }
  // The last fallback: a wall under a HIDDEN part of its host's top. An object
  // O stacked on T (or standing in front of it) hides the part of T's top
  // behind it, so T's visible footprint stops short of the wall F that hangs
  // from that hidden edge, and F touches O, not T, in the image. Where O's
  // points are in front of T's top plane along their camera rays (the ray
  // meets the plane at T's top height beyond the point), T's top may continue
  // behind them: those meeting points count as possibly T's top, so T's
  // footprint extends under O, as far as O's image reaches and no farther. F
  // joins T when it stands on that extended footprint (median outside distance
  // at most cluster_tolerance_m), hangs from T's top (its top not above T's
  // plus the noise band and within the contact gap below it: it reaches T's
  // hidden top edge), touches O (the pass's window and 3-D gap) and O touches T
  // in the image. T must have a top (a plane that could continue hidden).
  // Occlusion is decided along the rays (the points are in the camera frame,
  // the camera at the origin), so it holds for any depth camera and pose.
  const double camera_height_m = table.distance(Eigen::Vector3d::Zero());
  std::vector<std::vector<char>> image_adjacent(static_cast<std::size_t>(clusters));  // [o][t], computed on demand
  auto adjacent = [&](int o) -> const std::vector<char>& {
    std::vector<char>& a = image_adjacent[o];
    if (!a.empty()) return a;
    a.assign(static_cast<std::size_t>(clusters), 0);
    // The clusters with a pixel within the window of one of O's: over O's box
    // grown by the window, from near_mask (the window scan around each of O's
    // pixels cost ~4 M instructions on a real clutter frame).
    Box box;
    const std::vector<char> near = near_mask(W, H, Box{s[o].u0, s[o].u1, s[o].v0, s[o].v1}, [&](int x, int y) {
      return label[static_cast<std::size_t>(y) * W + x] == o;
    }, box);
    const int w = box.x1 - box.x0 + 1;
    for (int y = box.y0; y <= box.y1; ++y)
      for (int x = box.x0; x <= box.x1; ++x) {
        if (!near[static_cast<std::size_t>(y - box.y0) * w + (x - box.x0)]) continue;
        const std::int32_t t = label[static_cast<std::size_t>(y) * W + x];
        if (t >= 0 && t != o) a[t] = 1;
      }
    return a;
  };
  // The top view of the points where the rays through O's pixels meet the plane
  // at height_m above the table, for O's points in front of that plane.
  auto hidden_plane_points = [&](int o, double height_m) {
    std::vector<Vec2> out;
    if (!(camera_height_m > height_m)) return out;  // the camera must look down on the plane
    for (int v = s[o].v0; v <= s[o].v1; ++v)  // O's image box, in the grid's order
      for (int u = s[o].u0; u <= s[o].u1; ++u) {
        if (label[static_cast<std::size_t>(v) * W + u] != o) continue;
        const Eigen::Vector3d p = pts[static_cast<std::size_t>(v) * W + u].cast<double>();
        const double h = table.distance(p);
        // On the ray x = t p the height is camera_height + t (h - camera_height):
        // the plane is met at t > 1 (behind the point) iff the point is above it.
        if (!(h > height_m) || !(h < camera_height_m)) continue;
        const Eigen::Vector3d q = p * ((camera_height_m - height_m) / (camera_height_m - h));
        out.emplace_back((q - f.p0).dot(f.e1), (q - f.p0).dot(f.e2));
      }
    return out;
  };
  const double gap_m = kMaxGapTolerances * c.cluster_tolerance_m;
  auto hidden_top_host = [&](int l, std::string& why) {
    int best = -1, best_occluder = -1;
    double best_out = INFINITY;
    for (int o = 0; o < clusters; ++o) {
      if (touches[l][o] != 2) continue;
      const std::vector<char>& next_to_o = adjacent(o);
      for (int t = 0; t < clusters; ++t) {
        if (t == l || t == o || !next_to_o[t] || s[t].wall()) continue;
        if (s[l].top_m > s[t].top_m + c.ransac_distance_m || s[l].top_m < s[t].top_m - gap_m) continue;
        std::vector<Vec2> under = hidden_plane_points(o, s[t].top_m);
        if (under.empty()) continue;
        const std::vector<Vec2>& hull_t = hull_of(t);
        under.insert(under.end(), hull_t.begin(), hull_t.end());
        const double median_out = median_outside(convex_hull(std::move(under)), s[l].top_view);
        if (median_out <= c.cluster_tolerance_m && median_out < best_out) best = t, best_occluder = o, best_out = median_out;
      }
    }
    if (best >= 0) {
      std::ostringstream r;
      r.precision(3);
      r << "side wall joined under a hidden top (" << s[l].points << " points, top " << s[l].top_m << " m under the host's "
        << s[best].top_m << " m, " << 1000 * best_out << " mm outside its footprint extended under occluder cluster "
        << best_occluder << ", " << 1000 * median_outside(hull_of(best), s[l].top_view) << " mm outside the visible one); ";
      why = r.str();
    }
    return best;
  };
  // Union of each wall with its host (a host may itself be a wall: the inside
  // of a mug seen over its rim lies within the mug's outer wall).
  std::vector<int> parent(static_cast<std::size_t>(clusters));
  for (int i = 0; i < clusters; ++i) parent[i] = i;
  std::function<int(int)> find = [&](int a) { return parent[a] == a ? a : parent[a] = find(parent[a]); };
  for (int l = 0; l < clusters; ++l) {
    if (touches[l].empty()) continue;
    int best = -1;
    double best_out = INFINITY;
    std::string why;
    for (int t = 0; t < clusters; ++t) {
      if (touches[l][t] != 2) continue;
      // Under T's top, and reaching into T's own height range: a wall that
      // ends where T begins is what T stands on (the lower box of a stack, a
      // box with an object lying on it), not T's side.
      // (A wall reaching T's top level within the band is T's side even when T's
      // cluster is its top face alone.)
      if (s[l].top_m > s[t].top_m + c.ransac_distance_m) continue;
      if (s[l].top_m < s[t].bottom_m + c.ransac_distance_m && s[l].top_m < s[t].top_m - c.ransac_distance_m) continue;
      const double median_out = median_outside(hull_of(t), s[l].top_view);
      if (median_out <= c.cluster_tolerance_m && median_out < best_out) {
        best = t;
        best_out = median_out;
      }
    }
    if (best >= 0) {
      std::ostringstream r;
      r.precision(3);
      r << "side wall joined (" << s[l].points << " points, " << (100 * s[l].flat / std::max(1, s[l].points))
        << " % flat, top " << s[l].top_m << " m under the host's " << s[best].top_m << " m, " << 1000 * best_out
        << " mm outside its footprint); ";
      why = r.str();
    } else {
      // The rim of a round container (bowl, mug, ring) seen over its near wall:
      // the outer near wall and the inside beyond the rim are apart in depth,
      // but both reach one rim height and their rim points lie on one circle.
      for (int t = 0; t < clusters && best < 0; ++t) {
        if (!touches[l][t] || std::abs(s[l].top_m - s[t].top_m) > c.ransac_distance_m) continue;
        const double top = std::max(s[l].top_m, s[t].top_m);
        std::vector<Vec2> rim_l, rim_t;
        for (std::size_t i = 0; i < s[l].height.size(); ++i)
          if (s[l].height[i] >= top - c.ransac_distance_m) rim_l.push_back(s[l].top_view[i]);
        for (std::size_t i = 0; i < s[t].height.size(); ++i)
          if (s[t].height[i] >= top - c.ransac_distance_m) rim_t.push_back(s[t].top_view[i]);
        Vec2 centre;
        double radius = 0;
        if (!one_rim(rim_l, rim_t, c.ransac_distance_m, c.cluster_tolerance_m, centre, radius)) continue;
        best = t;
        std::ostringstream r;
        r.precision(3);
        r << "side wall joined over a round rim (" << s[l].points << " points, " << (100 * s[l].flat / std::max(1, s[l].points))
          << " % flat, rims of both on one circle of radius " << radius << " m at " << top << " m); ";
        why = r.str();
      }
    }
    if (best < 0) {
      // One steep surface cut by a horizontal seam (a printed band, a
      // disparity step on a tall bottle or can seen from the side): F starts
      // where the wall T under it ends (F's 2nd-percentile height within the
      // noise band of T's 98th) and stands on T's footprint. T must be a wall
      // too: an object standing on a top rises from a flat surface, which a
      // wall does not offer; and this is only a fallback, so a cluster with a
      // top that F hangs from wins.
      double best_out_cont = INFINITY;
      for (int t = 0; t < clusters; ++t) {
        if (touches[l][t] != 2 || !s[t].wall()) continue;
        if (std::abs(s[l].bottom_m - s[t].top_m) > c.ransac_distance_m || s[l].top_m <= s[t].top_m) continue;
        const double median_out = median_outside(hull_of(t), s[l].top_view);
        if (median_out <= c.cluster_tolerance_m && median_out < best_out_cont) best = t, best_out_cont = median_out;
      }
      if (best >= 0) {
        std::ostringstream r;
        r.precision(3);
        r << "wall continued above a wall (" << s[l].points << " points, from " << s[l].bottom_m << " m where the lower wall's "
          << s[best].top_m << " m top ends, " << 1000 * best_out_cont << " mm outside its footprint); ";
        why = r.str();
      }
    }
    if (best < 0) best = hidden_top_host(l, why);
    if (best < 0) continue;
    const int a = find(l), b = find(best);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
    if (reasons) (*reasons)[l] += why;
  }
  for (int i = 0; i < clusters; ++i) group[i] = find(i);
  return group;
}

}  // namespace vacgrasp::perception::detail
