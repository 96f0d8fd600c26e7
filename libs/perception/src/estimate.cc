// Per-object estimation (MODEL.md 2.5-2.6): top and side views, G1, G2, G_obj,
// OCS, top surface and SCS, MVOBB, filling rate, volume, mass, COM.
//
// Silhouettes are rasters (cell raster_cell_m) closed morphologically and
// hole-filled: the "concave hull" of the paper without PCL's ConcaveHull
// (alpha-shape via qhull: slow, and its alpha must follow the point density).
// Point-in-silhouette for the K_T samples is then one lookup.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <random>
#include <utility>
#include <cstdio>
#include <cstdlib>
#include <cstdio>
#include <cstdlib>

#include "cluster_geometry.hpp"
#include "geometry2d.hpp"
#include "internal.hpp"
#include "vacgrasp/perception/worker_pool.hpp"

namespace vacgrasp::perception {

using detail::Raster;
using detail::Vec2;

namespace {

Pose transform_pose(const Eigen::Matrix4d& T, const Pose& p) {
  Pose out;
  out.rotation = T.topLeftCorner<3, 3>() * p.rotation;
  out.position = T.topLeftCorner<3, 3>() * p.position + T.topRightCorner<3, 1>();
  return out;
}

double kth_largest(std::vector<double> v, std::size_t k) {
  if (v.empty()) return 0;
  k = std::min(k, v.size() - 1);
  std::nth_element(v.begin(), v.begin() + k, v.end(), std::greater<double>());
  return v[k];
}

using detail::AxisExtent;

// The along-axis extent of a lying cylinder's crest: its points at or above
// crest_floor_m (the top band), their dense run along the axis
// (detail::dense_axis_extent, so that a few mixed pixels do not stretch it),
// within the body's [x0, x1]. Why: the grasp origin belongs on the top where a
// cup seals, and a lying bottle's neck and cap, narrower than its body, lie
// below the crest band: the middle of the body's length is then on the
// shoulder side of the crest's middle (31 mm on mOSD test62's bottle). For a
// cylinder of one diameter the crest spans the body and nothing moves.
// Returns {x0, x1} when the crest has too few points to say (fewer than 10).
AxisExtent crest_extent(const std::vector<Vec2>& oxy, const std::vector<double>& h, double crest_floor_m, double x0,
                        double x1, double bin_m) {
  std::vector<double> along;
  double lo = 1e300, hi = -1e300;
  for (std::size_t i = 0; i < oxy.size(); ++i) {
    if (h[i] < crest_floor_m || oxy[i].x() < x0 || oxy[i].x() > x1) continue;
    along.push_back(oxy[i].x());
    lo = std::min(lo, oxy[i].x());
    hi = std::max(hi, oxy[i].x());
  }
  if (along.size() < 10) return {x0, x1};
  return detail::dense_axis_extent(along, lo, hi, bin_m);
}

// Circle through 2-D points (Kasa algebraic fit). Returns rms residual.
bool fit_circle(const std::vector<Vec2>& pts, Vec2& center, double& radius, double& rms) {
  if (pts.size() < 10) return false;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (const Vec2& p : pts) {
    const Eigen::Vector3d row(p.x(), p.y(), 1.0);
    const double rhs = -(p.x() * p.x() + p.y() * p.y());
    A += row * row.transpose();
    b += row * rhs;
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  center = Vec2(-s(0) / 2, -s(1) / 2);
  const double r2 = center.squaredNorm() - s(2);
  if (!(r2 > 0)) return false;
  radius = std::sqrt(r2);
  double e2 = 0;
  for (const Vec2& p : pts) {
    const double e = (p - center).norm() - radius;
    e2 += e * e;
  }
  rms = std::sqrt(e2 / pts.size());
  return true;
}

}  // namespace

ObjectEstimate estimate_object(const Cluster& cluster, const Plane& table, const EstimatorConfig& config,
                               std::uint32_t id) {
  const detail::FillPoints fill_points(config.fill_seed, config.fill_samples);
  return detail::estimate_object(cluster, table, config, id, fill_points);
}

detail::FillPoints::FillPoints(std::uint32_t seed, int count) : seed_(seed), points_(static_cast<std::size_t>(std::max(0, count))) {
  UniformSampler uniform(seed);
  const double shift[3] = {uniform(0.0, 1.0), uniform(0.0, 1.0), uniform(0.0, 1.0)};
  for (std::size_t k = 0; k < points_.size(); ++k) {
    const unsigned q = static_cast<unsigned>(k) + 1;
    points_[k] = {halton_unit(q, 2, shift[0]), halton_unit(q, 3, shift[1]), halton_unit(q, 5, shift[2])};
  }
}

ObjectEstimate detail::estimate_object(const Cluster& cluster, const Plane& table, const EstimatorConfig& config,
                                       std::uint32_t id, const FillPoints& fill_points) {
  ObjectEstimate est;
  est.id = id;
  est.point_count = static_cast<std::uint32_t>(cluster.points.size());
  est.indices = cluster.indices;
  if (cluster.touches_border) est.quality_flags |= kCutByBorder;
  if (cluster.merged_suspected) est.quality_flags |= kMergedSuspected;
  if (static_cast<int>(cluster.points.size()) < config.min_reliable_points) est.quality_flags |= kFewPoints;
  est.material = config.default_material;
  if (cluster.points.size() < 3) {
    est.quality_flags |= kFewPoints | kNoFlatTop;
    return est;
  }

  // Table frame: Z = table normal (up); e1, e2 span the plane; origin p0 on the plane.
  const detail::TableFrame frame = detail::table_frame(table);
  const Eigen::Vector3d Z = frame.Z, e1 = frame.e1, e2 = frame.e2, p0 = frame.p0;

  const std::size_t n = cluster.points.size();
  std::vector<Vec2> xy(n);
  std::vector<double> h(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d q = cluster.points[i].cast<double>() - p0;
    xy[i] = Vec2(q.dot(e1), q.dot(e2));
    h[i] = q.dot(Z);
  }

  // Robust top level: the k-th highest point (ignores a few flying pixels).
  double top_level = std::max(1e-4, kth_largest(h, std::max<std::size_t>(2, n / 200)));

  // ---- Footprint axes: min-area rectangle of the hull (default) or PCA.
  const std::vector<Vec2> hull = detail::convex_hull(xy);
  Vec2 ax_major, ax_minor;
  if (config.footprint_method == "pca") {
    Vec2 mean = Vec2::Zero();
    for (const Vec2& p : xy) mean += p;
    mean /= static_cast<double>(n);
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const Vec2& p : xy) cov += (p - mean) * (p - mean).transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
    ax_major = es.eigenvectors().col(1);
  } else {
    const detail::Rect2 rect = detail::min_area_rect(hull);
    ax_major = rect.axis_major;
    // Long thin objects (a stick, a rolling pin): the hull's few extreme points
    // leave the rectangle's angle a fraction of a degree loose, which over half a
    // metre smears the end view. The top band of such an object is a line; its
    // PCA gives the axis from hundreds of points (the walls do not enter it).
    const double len = rect.max_major - rect.min_major, wid = rect.max_minor - rect.min_minor;
    if (len > 1.5 * wid) {
      std::vector<Vec2> band;
      for (std::size_t i = 0; i < n; ++i)
        if (h[i] >= top_level - config.top_surface_tolerance_m) band.push_back(xy[i]);
      if (band.size() >= 20) {
        Vec2 mean = Vec2::Zero();
        for (const Vec2& p : band) mean += p;
        mean /= static_cast<double>(band.size());
        Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
        for (const Vec2& p : band) cov += (p - mean) * (p - mean).transpose();
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
        if (es.eigenvalues()(1) > 25.0 * std::max(1e-12, es.eigenvalues()(0))) ax_major = es.eigenvectors().col(1);
      }
    }
  }
  // Deterministic sign: OCS X points to the camera's right (CCS +x) when it can.
  Eigen::Vector3d X = (ax_major.x() * e1 + ax_major.y() * e2).normalized();
  if (X.x() < 0 || (std::abs(X.x()) < 1e-9 && X.y() < 0)) X = -X;
  Eigen::Vector3d Y = Z.cross(X);
  ax_major = Vec2(X.dot(e1), X.dot(e2));
  ax_minor = Vec2(Y.dot(e1), Y.dot(e2));

  // Object-aligned 2-D coordinates (x along X, y along Y).
  std::vector<Vec2> oxy(n);
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (std::size_t i = 0; i < n; ++i) {
    oxy[i] = Vec2(xy[i].dot(ax_major), xy[i].dot(ax_minor));
    x0 = std::min(x0, oxy[i].x()); x1 = std::max(x1, oxy[i].x());
    y0 = std::min(y0, oxy[i].y()); y1 = std::max(y1, oxy[i].y());
  }

  // Raster cell: at least the point spacing of the top view, so closing fills the gaps.
  const double hull_area = std::max(1e-8, detail::polygon_area(hull));
  double spacing = std::sqrt(hull_area / static_cast<double>(n));
  {
    // The top is sampled more sparsely than the walls seen edge-on: take its own spacing.
    std::vector<Vec2> band;
    for (std::size_t i = 0; i < n; ++i)
      if (h[i] >= top_level - config.top_surface_tolerance_m) band.push_back(xy[i]);
    if (band.size() >= 10) {
      // The point vectors go into convex_hull (which sorts its own copy) by
      // move here and below: no copy and no allocation per hull.
      const std::size_t band_n = band.size();
      const double band_area = detail::polygon_area(detail::convex_hull(std::move(band)));
      spacing = std::max(spacing, std::sqrt(std::max(0.0, band_area) / static_cast<double>(band_n)));
    }
  }
  const double cell = std::max(config.raster_cell_m, 1.2 * spacing);
  const int radius = config.silhouette_close_cells;
  const int margin = radius + 1;

  // ---- Top-view silhouette and height map.
  Raster top;
  top.init(x0, y0, x1, y1, cell, margin);
  std::vector<float> hmax(top.on.size(), -1e9f);
  // Each point's top-view cell (-1: outside the raster), once: the raster's
  // window and the points' oxy do not change below, and five loops over the
  // points need the cell (the same ix/iy/inside each time).
  std::vector<std::ptrdiff_t> top_cell(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const int a = top.ix(oxy[i].x()), b = top.iy(oxy[i].y());
    if (!top.inside(a, b)) continue;
    top_cell[i] = static_cast<std::ptrdiff_t>(b) * top.nx + a;
    top.at(a, b) = 1;
    float& m = hmax[static_cast<std::size_t>(b) * top.nx + a];
    m = std::max(m, static_cast<float>(h[i]));
  }
  detail::close_and_fill(top, radius);
  // Empty cells inside the silhouette take the highest neighbouring height
  // (one pass), so the top surface has no pinholes.
  {
    std::vector<float> filled = hmax;
    for (int b = 0; b < top.ny; ++b)
      for (int a = 0; a < top.nx; ++a) {
        const std::size_t k = static_cast<std::size_t>(b) * top.nx + a;
        if (hmax[k] > -1e8f || !top.at(a, b)) continue;
        for (int db = -1; db <= 1; ++db)
          for (int da = -1; da <= 1; ++da)
            if (top.inside(a + da, b + db)) filled[k] = std::max(filled[k], hmax[static_cast<std::size_t>(b + db) * top.nx + a + da]);
      }
    hmax.swap(filled);
  }

  // ---- Side view (eq. 1): n = the footprint axis more parallel to the viewing direction.
  const Eigen::Vector3d view = Eigen::Vector3d::UnitZ();
  const bool n_is_major = std::abs(X.dot(view)) > std::abs(Y.dot(view));
  est.side_view_normal_ccs = n_is_major ? X : Y;
  // Side coordinate u along the other axis; v = height above the table.
  double u0 = n_is_major ? y0 : x0, u1 = n_is_major ? y1 : x1;
  Raster side;
  std::vector<Vec2> side_hull;
  side.init(u0, 0.0, u1, top_level, cell, margin);
  {
    std::vector<float> col_max(side.nx, -1.0f);
    // The silhouette rasters over-cover by up to a cell at their border; the
    // convex hulls below trim that (exact for convex shapes, the raster keeps
    // the concavities).
    // Per column: its lowest and highest u and its highest point, plus the
    // feet on the table: the same hull as all points closed down, from a few.
    std::vector<double> cu0(side.nx, 1e300), cu1(side.nx, -1e300), ch(side.nx, -1.0);
    for (std::size_t i = 0; i < n; ++i) {
      const double u = n_is_major ? oxy[i].y() : oxy[i].x();
      const int a = side.ix(u);
      if (a < 0 || a >= side.nx) continue;
      // One pass for both: the column's highest point as float, for the raster.
      col_max[a] = std::max(col_max[a], static_cast<float>(std::min(h[i], top_level)));
      cu0[a] = std::min(cu0[a], u);
      cu1[a] = std::max(cu1[a], u);
      ch[a] = std::max(ch[a], std::min(h[i], top_level));
    }
    std::vector<Vec2> side_pts;
    for (int a = 0; a < side.nx; ++a) {
      if (ch[a] < 0) continue;
      for (double u : {cu0[a], cu1[a]}) {
        side_pts.emplace_back(u, ch[a]);
        side_pts.emplace_back(u, 0.0);  // closed down to the table
      }
    }
    side_hull = detail::convex_hull(std::move(side_pts));
    // Closed down to the table: every column filled from the table to its highest point.
    for (int a = 0; a < side.nx; ++a)
      for (int b = 0; b < side.ny; ++b)
        if (col_max[a] >= 0 && side.cell_center_y(b) <= col_max[a] + 0.5 * cell && side.cell_center_y(b) >= 0) side.at(a, b) = 1;
    detail::close_and_fill(side, radius);
  }

  // ---- Lying-cylinder refinement: the end-view section (along X) a circle arc on the table?
  bool cylinder = false;
  bool square = false;  // a lying object of square section (cyl_c: its middle, cyl_r: half its width)
  const double top_level_seen = top_level;
  Vec2 cyl_c = Vec2::Zero();
  double cyl_r = 0;
  if (config.cylinder_refinement && (x1 - x0) > 1.5 * (y1 - y0)) {
    std::vector<Vec2> sec(n);
    for (std::size_t i = 0; i < n; ++i) sec[i] = Vec2(oxy[i].y(), h[i]);
    // Start: the free circle (Kasa) when it rests on the table. A thin cylinder
    // (a 2 cm stick) keeps only a short arc above the object height cut, on
    // which the free fit has no conditioning in r; then start from the circle
    // resting on the table whose crest is the top level (r = top / 2) under
    // the top band's middle: on the table, the height fixes the radius.
    double rms = 0;
    Vec2 kc;
    double kr = 0;
    double c0 = 0, r0 = 0;
    if (fit_circle(sec, kc, kr, rms) && std::abs(kc.y() - kr) < 0.25 * kr + 0.003) {
      c0 = kc.x();
      r0 = 0.5 * (kr + kc.y());
    } else {
      std::vector<double> band_y;
      for (std::size_t i = 0; i < n; ++i)
        if (h[i] >= top_level - config.top_surface_tolerance_m) band_y.push_back(oxy[i].y());
      c0 = band_y.empty() ? 0.5 * (y0 + y1) : kth_largest(band_y, band_y.size() / 2);
      r0 = 0.5 * top_level;
    }
    const detail::TableCircle fit = detail::fit_circle_on_table(sec, c0, r0, spacing);
    if (fit.ok && fit.rms < std::max(0.0025, 0.1 * fit.r) && std::abs(2 * fit.r - top_level) < 0.2 * top_level + 0.004 &&
        2 * fit.r < 1.6 * (y1 - y0) + 0.01) {
      cylinder = true;
      // The ends along the axis where the points' density is the body's, not
      // the extent of every point (mixed pixels past an end).
      std::vector<double> along(n);
      for (std::size_t i = 0; i < n; ++i) along[i] = oxy[i].x();
      const detail::AxisExtent ends = detail::dense_axis_extent(along, x0, x1, cell);
      x0 = ends.lo;
      x1 = ends.hi;
      cyl_c = Vec2(fit.c, fit.r);
      cyl_r = fit.r;
      top_level = 2 * fit.r;  // the crest of the fitted circle, not the noisiest point
      y0 = fit.c - fit.r;
      y1 = fit.c + fit.r;
      // A square section (a batten) passes the circle's gate at 2 cm: its top
      // face and visible wall explain the end view better than the circle.
      // Both on the upper half (h >= r), which the circle was fitted on: the
      // lower flank carries a ToF camera's multipath, which no line fits.
      std::vector<Vec2> upper;
      for (const Vec2& p : sec)
        if (p.y() >= fit.r) upper.push_back(p);
      const detail::SquareSection sq = detail::fit_square_section(upper, top_level_seen, config.top_surface_tolerance_m);
      if (sq.ok && sq.rms < detail::kSquareOverRoundRms * detail::table_circle_rms(upper, fit.c, fit.r) &&
          detail::square_matches_circle(sq, fit.r)) {
        square = true;
        top_level = sq.top;
        // Across the axis the origin stays at the circle's centre: the section's
        // middle from its wall and far edge carries a ToF camera's multipath on
        // the wall and mixed pixels at the far edge (4 mm off), the circle not.
        const double half = 0.5 * std::abs(sq.far - sq.wall);
        y0 = fit.c - half;
        y1 = fit.c + half;
        cyl_r = half;  // half the width, for the length row below
      }
    }
  }

  // ---- G1: area centroid of the top-view silhouette (on the table plane).
  Vec2 g1 = Vec2::Zero();
  {
    double cnt = 0;
    for (int b = 0; b < top.ny; ++b)
      for (int a = 0; a < top.nx; ++a)
        if (top.at(a, b)) { g1 += Vec2(top.cell_center_x(a), top.cell_center_y(b)); cnt += 1; }
    g1 = cnt > 0 ? Vec2(g1 / cnt) : Vec2(0.5 * (x0 + x1), 0.5 * (y0 + y1));
    if (cylinder) g1.y() = cyl_c.x();
  }
  // ---- G2: centroid of the side silhouette; its height gives G_obj's height.
  double g2_u = 0, g2_h = 0;
  {
    double cnt = 0;
    for (int b = 0; b < side.ny; ++b)
      for (int a = 0; a < side.nx; ++a)
        if (side.at(a, b)) { g2_u += side.cell_center_x(a); g2_h += side.cell_center_y(b); cnt += 1; }
    if (cnt > 0) { g2_u /= cnt; g2_h /= cnt; } else { g2_u = n_is_major ? g1.y() : g1.x(); g2_h = 0.5 * top_level; }
    g2_h = std::clamp(g2_h, 0.0, top_level);
    if (cylinder) g2_h = square ? 0.5 * top_level : cyl_r;
  }
  auto to_ccs = [&](double x, double y, double z) { return Eigen::Vector3d(p0 + (x * ax_major.x() + y * ax_minor.x()) * e1 + (x * ax_major.y() + y * ax_minor.y()) * e2 + z * Z); };
  est.g1_ccs = to_ccs(g1.x(), g1.y(), 0.0);
  est.g2_ccs = n_is_major ? to_ccs(g1.x(), g2_u, g2_h) : to_ccs(g2_u, g1.y(), g2_h);
  est.g_obj_ccs = to_ccs(g1.x(), g1.y(), g2_h);
  est.ocs_in_ccs.position = est.g_obj_ccs;
  est.ocs_in_ccs.rotation.col(0) = X;
  est.ocs_in_ccs.rotation.col(1) = Y;
  est.ocs_in_ccs.rotation.col(2) = Z;

  // ---- MVOBB.
  est.dimensions_m = Eigen::Vector3d(x1 - x0, y1 - y0, top_level);
  est.mvobb_center_ccs = to_ccs(0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * top_level);

  // ---- Top planar surface: points near the top level whose local surface is
  // parallel to the table (slope from a local plane fit on the height map).
  const double tan_max = std::tan(config.top_surface_max_slope_deg * M_PI / 180.0);
  std::vector<unsigned char> flat(top.on.size(), 0);
  // Local slope from a least-squares plane through the POINTS of the top band in
  // a window of cells (moments per cell, summed over the window): far less
  // noisy than a height map of per-cell maxima.
  const int w = std::max(1, static_cast<int>(std::ceil(0.006 / cell)));
  struct Moments { double n = 0, x = 0, y = 0, h = 0, xx = 0, xy = 0, yy = 0, xh = 0, yh = 0; };
  std::vector<Moments> mom(top.on.size());
  for (std::size_t i = 0; i < n; ++i) {
    if (h[i] < top_level - config.top_surface_tolerance_m) continue;
    if (top_cell[i] < 0) continue;
    Moments& m = mom[static_cast<std::size_t>(top_cell[i])];
    const double x = oxy[i].x() - x0, y = oxy[i].y() - y0, z = h[i];
    m.n += 1; m.x += x; m.y += y; m.h += z; m.xx += x * x; m.xy += x * y; m.yy += y * y; m.xh += x * z; m.yh += y * z;
  }
  // Per row, for each column a, the first column >= a whose cell holds band
  // points (nx when none): nx + 1 entries a row (the last nx), row b's at
  // b * (nx + 1). The window sums below visit those cells only, in the same
  // order (ascending rows, ascending columns), so the same sums.
  std::vector<int> next_full(static_cast<std::size_t>(top.ny) * (top.nx + 1));
  for (int b = 0; b < top.ny; ++b) {
    int* next = next_full.data() + static_cast<std::size_t>(b) * (top.nx + 1);
    const Moments* row = mom.data() + static_cast<std::size_t>(b) * top.nx;
    next[top.nx] = top.nx;
    for (int a = top.nx - 1; a >= 0; --a) next[a] = row[a].n != 0 ? a : next[a + 1];
  }
  for (int b = 0; b < top.ny; ++b)
    for (int a = 0; a < top.nx; ++a) {
      // Every silhouette cell, with or without its own points: an exact sensor
      // samples a plane in rows that can leave whole rows of cells empty.
      if (!top.at(a, b)) continue;
      // The window clipped to the raster by its loop bounds (the cells the old
      // per-cell inside() test kept, in the same order), and cells without a
      // band point skipped: their moments are all +0.0, and s + (+0.0) == s for
      // every s the sum can hold (it starts at +0.0, so never -0.0). The same
      // sums, bit for bit, in a fraction of the instructions.
      // The row's next cell with band points (next_full) steps over the empty ones.
      Moments s;
      const int b_lo = std::max(-w, -b), b_hi = std::min(w, top.ny - 1 - b);
      const int a_lo = std::max(-w, -a), a_hi = std::min(w, top.nx - 1 - a);
      for (int db = b_lo; db <= b_hi; ++db) {
        const std::size_t row0 = static_cast<std::size_t>(b + db) * top.nx;
        const Moments* row = mom.data() + row0;
        const int* next = next_full.data() + row0 + (b + db);  // nx + 1 entries per row
        for (int x = next[a + a_lo]; x <= a + a_hi; x = next[x + 1]) {
          const Moments& m = row[x];
          s.n += m.n; s.x += m.x; s.y += m.y; s.h += m.h; s.xx += m.xx; s.xy += m.xy; s.yy += m.yy; s.xh += m.xh; s.yh += m.yh;
        }
      }
      if (s.n < 4) continue;
      Eigen::Matrix3d A;
      A << s.n, s.x, s.y, s.x, s.xx, s.xy, s.y, s.xy, s.yy;
      const Eigen::Vector3d r(s.h, s.xh, s.yh);
      if (std::abs(A.determinant()) < 1e-18) continue;
      // A.ldlt().solve(r) and std::hypot(...) <= tan_max, bit for bit, at a
      // fraction of their instructions (detail::ldlt_solve3, hypot_at_most).
      const Eigen::Vector3d coef = detail::ldlt_solve3(A, r);
      if (detail::hypot_at_most(coef(1), coef(2), tan_max)) flat[static_cast<std::size_t>(b) * top.nx + a] = 1;
    }
  // Largest 8-connected flat region.
  std::vector<int> region(flat.size(), -1);
  int best_region = -1, regions = 0;
  std::size_t best_size = 0;
  {
    int next = 0;
    std::vector<int> stack;
    for (std::size_t k = 0; k < flat.size(); ++k) {
      if (!flat[k] || region[k] >= 0) continue;
      std::size_t size = 0;
      region[k] = next;
      stack.push_back(static_cast<int>(k));
      while (!stack.empty()) {
        const int q = stack.back();
        stack.pop_back();
        ++size;
        const int qa = q % top.nx, qb = q / top.nx;
        for (int db = -1; db <= 1; ++db)
          for (int da = -1; da <= 1; ++da) {
            const int aa = qa + da, bb = qb + db;
            if (!top.inside(aa, bb)) continue;
            const std::size_t kk = static_cast<std::size_t>(bb) * top.nx + aa;
            if (flat[kk] && region[kk] < 0) { region[kk] = next; stack.push_back(static_cast<int>(kk)); }
          }
      }
      if (size > best_size) { best_size = size; best_region = next; }
      ++next;
    }
    regions = next;
  }
  // The region loses its border cells: visible side walls project onto the
  // silhouette border, so their upper few millimetres would otherwise join the
  // top and tilt it towards the camera. Erosion is symmetric: the midpoint stays.
  std::vector<unsigned char> inner(region.size(), 0);
  std::size_t inner_count = 0;
  for (int b = 0; b < top.ny; ++b)
    for (int a = 0; a < top.nx; ++a) {
      const std::size_t k = static_cast<std::size_t>(b) * top.nx + a;
      if (best_region < 0 || region[k] != best_region) continue;
      bool interior = true;
      for (int db = -1; db <= 1 && interior; ++db)
        for (int da = -1; da <= 1; ++da) {
          const int aa = a + da, bb = b + db;
          if (!top.inside(aa, bb) || region[static_cast<std::size_t>(bb) * top.nx + aa] != best_region) { interior = false; break; }
        }
      if (interior) { inner[k] = 1; ++inner_count; }
    }
  const bool use_inner = inner_count >= 4 && !cylinder;
  std::vector<Eigen::Vector3f> top_pts;
  for (std::size_t i = 0; i < n; ++i) {
    if (h[i] < top_level - config.top_surface_tolerance_m) continue;
    if (top_cell[i] < 0) continue;
    const std::size_t k = static_cast<std::size_t>(top_cell[i]);
    if (use_inner ? !inner[k] : region[k] != best_region) continue;
    top_pts.push_back(cluster.points[i]);
  }

  Eigen::Vector3d sz = Z;
  Plane top_plane{Z, -Z.dot(to_ccs(0, 0, top_level))};
  if (top_pts.size() >= 6 && best_region >= 0) {
    Plane fitted;
    // A narrow strip (lying cylinder crest) does not define a tilt across it; keep the table normal then.
    if (detail::fit_plane(top_pts, fitted)) {
      // One trimmed refit: drop points beyond 2.5 sigma of the first fit.
      double var = 0;
      for (const auto& p : top_pts) var += std::pow(fitted.distance(p.cast<double>()), 2);
      const double lim = 2.5 * std::sqrt(var / top_pts.size()) + 1e-4;
      std::vector<Eigen::Vector3f> kept;
      for (const auto& p : top_pts) if (std::abs(fitted.distance(p.cast<double>())) <= lim) kept.push_back(p);
      Plane refit;
      const bool trimmed = kept.size() >= 6 && detail::fit_plane(kept, refit);
      if (trimmed) fitted = refit;
      if (fitted.normal.dot(Z) < 0) { fitted.normal = -fitted.normal; fitted.d = -fitted.d; }
      // A top whose tilt from the table its points do not resolve (within
      // detail::kTiltSigmas jackknife standard errors over blocks of the top,
      // which count the sensor's correlated noise) is parallel to the table:
      // the table's normal, from thousands of points, then beats the top's.
      bool flat_top = false;
      if (!cylinder) {
        std::vector<Eigen::Vector3d> xyh;
        for (const auto& p : trimmed ? kept : top_pts) {
          const Eigen::Vector3d q = p.cast<double>() - p0;
          xyh.emplace_back(q.dot(X), q.dot(Y), q.dot(Z));
        }
        const detail::TopTilt tilt = detail::top_tilt(xyh);
        flat_top = tilt.ok && !tilt.resolved;
      }
      if (!cylinder && !flat_top) { sz = fitted.normal; top_plane = fitted; }
      else {
        // Through the points the tilt was judged on (the trimmed ones for a flat top).
        const std::vector<Eigen::Vector3f>& through = flat_top && trimmed ? kept : top_pts;
        Eigen::Vector3d m = Eigen::Vector3d::Zero();
        for (const auto& p : through) m += p.cast<double>();
        m /= static_cast<double>(through.size());
        top_plane.d = -Z.dot(m);
      }
    }
    if (std::acos(std::clamp(sz.dot(Z), -1.0, 1.0)) > config.max_top_tilt_deg * M_PI / 180.0) est.quality_flags |= kTiltedTop;
  } else {
    est.quality_flags |= kNoFlatTop;
    top_pts.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (h[i] >= top_level - config.top_surface_tolerance_m) top_pts.push_back(cluster.points[i]);
  }
  // SCS axes: X = OCS X in the top plane.
  Eigen::Vector3d sx = (X - sz * sz.dot(X)).normalized();
  Eigen::Vector3d sy = sz.cross(sx);
  // SCS origin: area centroid of the top surface's convex polygon, on the fitted top plane.
  std::vector<Vec2> poly_pts;
  poly_pts.reserve(top_pts.size());
  const Eigen::Vector3d ref = to_ccs(0, 0, top_level);
  for (const auto& p : top_pts) {
    const Eigen::Vector3d q = p.cast<double>() - ref;
    poly_pts.emplace_back(q.dot(sx), q.dot(sy));
  }
  std::vector<Vec2> poly = detail::convex_hull(std::move(poly_pts));
  Vec2 mid = Vec2::Zero();
  if (poly.size() >= 3) detail::polygon_area(poly, &mid);
  else if (!poly.empty()) { for (auto& p : poly) mid += p; mid /= static_cast<double>(poly.size()); }
  Eigen::Vector3d origin = ref + mid.x() * sx + mid.y() * sy;
  origin -= sz * (top_plane.distance(origin) / std::max(1e-6, sz.dot(top_plane.normal)));  // onto the top plane
  if (cylinder) {
    // The crest line of the fitted cylinder: y at the circle centre, z at the
    // diameter, x at the middle of the crest's length (crest_extent): a lying
    // bottle's neck and cap are part of the body's length but not of its top.
    const AxisExtent crest = crest_extent(oxy, h, top_level - config.top_surface_tolerance_m, x0, x1, cell);
    origin = to_ccs(0.5 * (crest.lo + crest.hi), cyl_c.x(), top_level);
    mid = Vec2((origin - ref).dot(sx), (origin - ref).dot(sy));
  }
  est.scs_in_ccs.position = origin;
  est.scs_in_ccs.rotation.col(0) = sx;
  est.scs_in_ccs.rotation.col(1) = sy;
  est.scs_in_ccs.rotation.col(2) = sz;
  // The published surface: every point of the flat region (border cells too)
  // that lies on the fitted top plane, so the cups get the whole top, not the
  // eroded core used for the fit and the midpoint.
  if (use_inner) {
    std::vector<Vec2> full;
    for (std::size_t i = 0; i < n; ++i) {
      if (h[i] < top_level - config.top_surface_tolerance_m) continue;
      if (top_cell[i] < 0 || region[static_cast<std::size_t>(top_cell[i])] != best_region) continue;
      const Eigen::Vector3d q = cluster.points[i].cast<double>();
      if (std::abs(top_plane.distance(q)) > 0.5 * config.top_surface_tolerance_m) continue;
      full.emplace_back((q - ref).dot(sx), (q - ref).dot(sy));
    }
    std::vector<Vec2> full_hull = detail::convex_hull(std::move(full));
    if (full_hull.size() >= 3) {
      // Its area centroid is the midpoint: the wall points kept by the band lie
      // on the rim, so they do not bias it (they would bias a point mean).
      poly.swap(full_hull);
      Vec2 full_mid;
      detail::polygon_area(poly, &full_mid);
      const Eigen::Vector3d o = ref + full_mid.x() * sx + full_mid.y() * sy;
      origin = o - sz * (top_plane.distance(o) / std::max(1e-6, sz.dot(top_plane.normal)));
      mid = Vec2((origin - ref).dot(sx), (origin - ref).dot(sy));
      est.scs_in_ccs.position = origin;
    }
  }
  // ---- The visible top (issue 13, docs/perception.md "Partly visible tops"):
  // an object cut by a nearer one shows its top as several flat pieces, a
  // container's top is a rim, and an occluded, border-cut or concave top covers
  // only part of its convex hull, whose centroid then lies in a guessed extent.
  // The origin goes to the centroid of the visible top (detail::visible_top)
  // when the top has more than one piece or is a rim; a top of one plate keeps
  // the midpoint of its visible points' hull (a border-cut top: the middle of
  // what is seen). Not done: moving a one-plate top's origin to its visible
  // centroid when that differs from the hull's by more than a raster cell; it
  // changed nothing on the mOSD scans and moved a stacked box's origin (its
  // top partly under the box on it) 16 mm off the top's middle.
  if (!cylinder && best_region >= 0) {
    std::vector<detail::TopBandPoint> band;
    std::vector<std::size_t> band_point;
    for (std::size_t i = 0; i < n; ++i) {
      if (h[i] < top_level - config.top_surface_tolerance_m) continue;
      if (top_cell[i] < 0) continue;
      const std::size_t k = static_cast<std::size_t>(top_cell[i]);
      const Eigen::Vector3d q = cluster.points[i].cast<double>();
      // In the table plane's axes: the top-view centroid, whatever the top plane's tilt.
      band.push_back({region[k], static_cast<int>(k), Vec2((q - ref).dot(X), (q - ref).dot(Y))});
      band_point.push_back(i);
    }
    // A piece needs as many cells as the eroded core the top plane is fitted on.
    constexpr std::size_t kMinPieceCells = 4;
    detail::VisibleTop visible = detail::visible_top(band, regions, best_region, kMinPieceCells, !cluster.merged_suspected);
    if (cluster.merged_suspected) {
      // A cluster that may hold several objects keeps its largest flat region
      // as its top, unless the flat regions together hold less than half the
      // top band: then no region is a plate (a rim, or a top whose slope test
      // passes only in specks), the largest is a speck, and the band is the top.
      detail::VisibleTop joined = detail::visible_top(band, regions, best_region, kMinPieceCells, true);
      if (joined.rim) visible = std::move(joined);
    }
    if (visible.cells > 0 && (visible.pieces > 1 || visible.rim)) {
      if (visible.rim) {
        // A rim's plane is the table's (a container stands on its base); a
        // plane fitted to the few flat cells of a rim is noise.
        sz = Z;
        sx = (X - sz * sz.dot(X)).normalized();
        sy = sz.cross(sx);
        top_plane = Plane{Z, -Z.dot(ref)};
        est.quality_flags &= ~static_cast<std::uint32_t>(kTiltedTop);
      }
      std::vector<Vec2> visible_xy;
      std::vector<Eigen::Vector3f> visible_pts;
      for (std::size_t j = 0; j < band.size(); ++j) {
        const bool piece = band[j].region >= 0 && visible.region_in_top[band[j].region];
        if (!visible.rim && !piece) continue;
        const Eigen::Vector3d q = cluster.points[band_point[j]].cast<double>() - ref;
        visible_xy.emplace_back(q.dot(sx), q.dot(sy));
        // The other pieces' points join the published surface (the seal check
        // then finds cups on either piece, and none over the hidden gap).
        if (visible.rim || band[j].region != best_region) visible_pts.push_back(cluster.points[band_point[j]]);
      }
      if (visible.rim) top_pts.swap(visible_pts);
      else top_pts.insert(top_pts.end(), visible_pts.begin(), visible_pts.end());
      std::vector<Vec2> visible_hull = detail::convex_hull(std::move(visible_xy));
      if (visible_hull.size() >= 3) poly.swap(visible_hull);
      // The centroid seen from above, onto the top plane along the table normal.
      const Eigen::Vector3d o = ref + visible.centroid.x() * X + visible.centroid.y() * Y;
      origin = o - Z * (top_plane.distance(o) / std::max(1e-6, Z.dot(top_plane.normal)));
      mid = Vec2((origin - ref).dot(sx), (origin - ref).dot(sy));
      est.scs_in_ccs.position = origin;
      est.scs_in_ccs.rotation.col(0) = sx;
      est.scs_in_ccs.rotation.col(1) = sy;
      est.scs_in_ccs.rotation.col(2) = sz;
    }
  }
  for (Vec2& p : poly) p -= mid;
  est.top_surface_polygon_scs = poly;
  const Eigen::Matrix3d Rs = est.scs_in_ccs.rotation;
  est.top_surface_points_scs.reserve(top_pts.size());
  for (const auto& p : top_pts) est.top_surface_points_scs.push_back((Rs.transpose() * (p.cast<double>() - origin)).cast<float>());

  // ---- Filling rate (eq. 3): K_T uniform samples of the MVOBB.
  // The hull of the object-aligned points is the table-frame hull, rotated.
  std::vector<Vec2> top_hull;
  top_hull.reserve(hull.size());
  for (const Vec2& p : hull) top_hull.emplace_back(p.dot(ax_major), p.dot(ax_minor));
  if (detail::polygon_area(top_hull) < 0) std::reverse(top_hull.begin(), top_hull.end());
  // Cells whose 8 neighbours are all on: inside both the raster and the hull.
  // Separably: per row the AND of the three rows' cells (column by column),
  // then of three neighbouring columns of that; the same 3 x 3 AND per cell
  // (a cell's "on" is any non-zero byte) without the nine lookups each.
  auto core_of = [](const Raster& r) {
    std::vector<unsigned char> core(r.on.size(), 0);
    if (r.nx < 3 || r.ny < 3) return core;
    std::vector<unsigned char> col(static_cast<std::size_t>(r.nx));
    for (int b = 1; b + 1 < r.ny; ++b) {
      const unsigned char* up = r.on.data() + static_cast<std::size_t>(b - 1) * r.nx;
      const unsigned char* mid = up + r.nx;
      const unsigned char* down = mid + r.nx;
      for (int a = 0; a < r.nx; ++a) col[a] = (up[a] != 0) & (mid[a] != 0) & (down[a] != 0);
      unsigned char* out = core.data() + static_cast<std::size_t>(b) * r.nx;
      for (int a = 1; a + 1 < r.nx; ++a) out[a] = col[a - 1] & col[a] & col[a + 1];
    }
    return core;
  };
  const std::vector<unsigned char> top_core = core_of(top), side_core = core_of(side);
  int matched = 0;
  const int K = std::min(config.fill_samples, fill_points.size());
  // The hulls' edges once per object, not per sample (detail::ConvexEdges).
  const detail::ConvexEdges top_edges(top_hull), side_edges(side_hull);
  // The edges that decide a whole raster cell judged once per cell (detail::CellConvexTest): the same answers.
  detail::CellConvexTest top_cells(top_edges, top), side_cells(side_edges, side);
  // A lying cylinder: its fill rate in closed form, the section's share of its
  // box (a disc in its square: pi/4; a square section: 1) times the share of the
  // length its body covers (detail::cylinder_length_fraction). The K_T draws
  // would estimate the same product with a sampling error of their own, and the
  // draws are the same every frame (one seed): their error on the disc was a
  // fixed +1.9 % on every lying cylinder (fill 0.800 for pi/4 = 0.785).
  double cylinder_fill = 0;
  if (cylinder) {
    const double section_fill = square ? 1.0 : M_PI / 4.0;
    cylinder_fill = section_fill * detail::cylinder_length_fraction(top.on, top.nx, top.ny, top.origin_x, top.cell, top.iy(cyl_c.x()),
                                                                    static_cast<int>(std::floor(cyl_r / cell)), x0, x1);
  }
  // The K_T points: a Halton sequence (bases 2, 3, 5) shifted by three of the
  // seed's draws (Cranley-Patterson), not K_T independent draws: the draws are
  // the same every frame, so their sampling error is a fixed bias of every
  // estimate of one shape (a disc in its square: +0.9 % from the (x, y) pairs,
  // +1.9 % from the (y, z) pairs of std::mt19937(7)); the sequence's error on
  // such a shape is ~(log K)^3 / K, under 0.5 % at K = 4000. The frame's
  // FillPoints hold them (the same for every object).
  {
    // The loop's invariants as fresh locals (the rasters' windows, the box, the
    // core maps): the hull tests' out-of-line calls would otherwise make the
    // compiler reload them per sample (x0, x1, ... are captured by reference
    // above). The same values, the same arithmetic.
    const detail::RasterLookup top_l(top), side_l(side);
    const double bx0 = x0, bdx = x1 - x0, by0 = y0, bdy = y1 - y0, bz = top_level;
    const bool side_from_y = n_is_major;
    const unsigned char* const top_core_p = top_core.data();
    const unsigned char* const side_core_p = side_core.data();
    const std::array<double, 3>* const units = K > 0 ? &fill_points[0] : nullptr;
    for (int k = 0; k < (cylinder ? 0 : K); ++k) {
      const std::array<double, 3>& unit = units[k];
      const double sx_ = bx0 + bdx * unit[0], sy_ = by0 + bdy * unit[1];
      // Rasters first (one lookup each, both views); the hull tests (a cross
      // product per edge) only near a raster's border and only for a sample both
      // rasters hold. The tests have no side effects: any order counts the same.
      int ta, tb, sa, sb;
      if (!top_l.locate(sx_, sy_, ta, tb) || !top_l.at(ta, tb)) continue;
      const double sz_ = bz * unit[2];  // only for the samples the top view holds
      const Vec2 side_p(side_from_y ? sy_ : sx_, sz_);
      if (!side_l.locate(side_p.x(), side_p.y(), sa, sb) || !side_l.at(sa, sb)) continue;
      if (!top_core_p[static_cast<std::size_t>(tb) * top_l.nx + ta] && !top_cells.contains(ta, tb, Vec2(sx_, sy_))) continue;
      if (!side_core_p[static_cast<std::size_t>(sb) * side_l.nx + sa] && !side_cells.contains(sa, sb, side_p)) continue;
      ++matched;
    }
  }
  est.fill_rate = cylinder ? cylinder_fill : K > 0 ? static_cast<double>(matched) / K : 0.0;
  const double box_volume = est.dimensions_m.prod();
  const double solid_volume = box_volume * est.fill_rate;

  // ---- Mass.
  for (const auto& part : config.catalogue) {
    if ((est.dimensions_m - part.dimensions_m).cwiseAbs().maxCoeff() <= part.tolerance_m) {
      est.material = part.material;
      break;
    }
  }
  const auto mat_it = config.materials.find(est.material);
  const Material mat = mat_it != config.materials.end() ? mat_it->second : Material{est.material, 1000.0, false, 0.0};
  if (config.known_mass_kg > 0) {
    est.volume_m3 = solid_volume;
    est.mass_kg = config.known_mass_kg;
    est.mass_source = MassSource::kGiven;
  } else if (mat.hollow && mat.wall_thickness_m > 0) {
    // Shell = filled volume minus the same shape shrunk by the wall on every side
    // (exact for boxes and for cylinders; an open pipe's ends count as walls: 2t/L).
    double inner = 1.0;
    // A hollow lying cylinder (or square tube) is a pipe: open at its ends, so
    // no wall across its length (counting them overstated the PVC pipe's shell
    // by 2t/L x inner/shell = 11 %).
    for (int a = cylinder ? 1 : 0; a < 3; ++a)
      inner *= std::max(0.0, 1.0 - 2.0 * mat.wall_thickness_m / std::max(1e-9, est.dimensions_m[a]));
    est.volume_m3 = solid_volume * (1.0 - inner);
    est.mass_kg = mat.density_kg_m3 * est.volume_m3;
    est.mass_source = MassSource::kHollowWall;
  } else {
    est.volume_m3 = solid_volume;
    est.mass_kg = mat.density_kg_m3 * solid_volume;
    est.mass_source = MassSource::kSolidFillRate;
  }

  // ---- COM in SCS; robot-frame poses.
  est.com_scs_m = Rs.transpose() * (est.g_obj_ccs - origin);
  est.ocs_in_rcs = transform_pose(config.T_rcs_ccs, est.ocs_in_ccs);
  est.scs_in_rcs = transform_pose(config.T_rcs_ccs, est.scs_in_ccs);
  return est;
}

PerceptionWorkspace::PerceptionWorkspace() = default;
PerceptionWorkspace::~PerceptionWorkspace() = default;
PerceptionWorkspace::PerceptionWorkspace(PerceptionWorkspace&&) noexcept = default;
PerceptionWorkspace& PerceptionWorkspace::operator=(PerceptionWorkspace&&) noexcept = default;

const detail::FillPoints& PerceptionWorkspace::fill_points(std::uint32_t seed, int count) {
  if (!fill_points_ || seed != seed_ || count != count_) {
    fill_points_ = std::make_unique<detail::FillPoints>(seed, count);
    seed_ = seed;
    count_ = count;
  }
  return *fill_points_;
}

std::vector<ObjectEstimate> estimate_objects(const Segmentation& segmentation, const CloudView& /*cloud*/,
                                             const EstimatorConfig& config, WorkerPool* pool,
                                             PerceptionWorkspace* workspace) {
  validate(config);
  std::vector<ObjectEstimate> out;
  if (!segmentation.table_found) return out;
  // One set of filling-rate points for the frame (every object uses the same),
  // or for every frame of this configuration when the caller keeps a workspace.
  std::unique_ptr<detail::FillPoints> own;
  if (!workspace) own = std::make_unique<detail::FillPoints>(config.fill_seed, config.fill_samples);
  const detail::FillPoints& fill_points = workspace ? workspace->fill_points(config.fill_seed, config.fill_samples) : *own;
  // Clusters are independent: each estimate goes to its own slot, so the order
  // (and every value) is the sequential one whatever the thread count.
  out.resize(segmentation.clusters.size());
  for_each_index(pool, out.size(), [&](std::size_t i) {
    out[i] = detail::estimate_object(segmentation.clusters[i], segmentation.table, config, static_cast<std::uint32_t>(i), fill_points);
  });
  return out;
}

SceneEstimate perceive(const CloudView& input, const PerceptionConfig& config, WorkerPool* pool,
                       PerceptionWorkspace* workspace) {
  SceneEstimate scene;
  detail::Stopwatch total;
  // Mixed pixels out first (a copy of the cloud only when there are any); the
  // paper's classic chain stays as published, for comparison, and a cloud too
  // large for the work bound is strided by segment() instead.
  // An unorganized cloud gets its image grid first (regrid.hpp), so the
  // mixed-pixel filter and the organized path both see it as an image.
  detail::Stopwatch regrid_sw;
  RegriddedCloud grid;
  const bool regrid = detail::wants_regrid(input, config.segmenter);
  if (regrid) {
    validate(config.segmenter);
    RegridOptions options;
    options.max_points = config.segmenter.max_input_points;
    grid = regrid_unorganized(input, options);
  }
  const CloudView source = regrid && grid.ok ? grid.cloud.view() : input;
  std::vector<float> filtered;
  const bool filter = config.segmenter.method != "pcl_classic" && source.size() <= config.segmenter.max_input_points;
  const CloudView cloud =
      filter ? without_mixed_pixels(source, config.mixed_pixels, filtered, scene.mixed_pixels_rejected) : source;
  const double regrid_ms = regrid_sw.lap_ms();
  Segmentation seg;
  if (regrid && !grid.ok) {
    SegmenterConfig voxel_path = config.segmenter;
    voxel_path.regrid_unorganized = false;  // refused once: not again
    seg = segment(cloud, voxel_path, &scene.timing, pool);
    seg.regrid = grid.stats;
    detail::note_refusal(grid.stats, seg.warnings);
  } else {
    seg = segment(cloud, config.segmenter, &scene.timing, pool);
    if (regrid) detail::map_to_input(grid, seg);
  }
  if (regrid) scene.timing.crop_ms += regrid_ms;  // the pass is part of reading the input
  detail::Stopwatch sw;
  scene.objects = estimate_objects(seg, cloud, config.estimator, pool, workspace);
  scene.timing.estimate_ms = sw.lap_ms();
  scene.timing.total_ms = total.lap_ms();
  scene.table_found = seg.table_found;
  scene.table = seg.table;
  scene.status = seg.status;
  scene.warnings = seg.warnings;
  scene.regrid = seg.regrid;
  return scene;
}

}  // namespace vacgrasp::perception
