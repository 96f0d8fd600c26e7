// Small 2-D geometry used by the estimator (internal header).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>
#include <vector>

#include <Eigen/Core>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vacgrasp::perception::detail {

using Vec2 = Eigen::Vector2d;

inline double cross2(const Vec2& o, const Vec2& a, const Vec2& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// Drops the points that lie deep inside a convex octagon whose corners are
// points of the set (the extreme points, in eight directions, of every 4th
// point: x, x + y, y, y - x and their opposites; Akl and Toussaint's throw-away
// step): more than 1e-9 of the set's scale (its extent plus its largest
// coordinate: ~1 nm on a metre) inside every edge. Such a point is no vertex of
// the hull: the octagon's corners are points of the set, so the octagon lies in
// the hull. The margin keeps every point rounding could place on the hull's
// boundary (the chain's cross products err by ~1e-16 of the scale). Most points
// are decided by an axis-aligned box inside the octagon (its four corners
// checked deep inside every edge by twice the margin, so every point of the box
// is deep by the margin), the rest by the eight edges. A set with a coordinate
// beyond 1e300, inf or NaN, or whose octagon has under 3 corners, is kept
// whole. The order of the kept points is the input's.
inline void drop_deep_interior(std::vector<Vec2>& pts) {
  const std::size_t n = pts.size();
  bool finite = true;
  for (const Vec2& p : pts) finite &= std::abs(p.x()) <= 1e300 && std::abs(p.y()) <= 1e300;
  if (!finite) return;
  // Corners: 0 max x, 1 max x+y, 2 max y, 3 max y-x, 4 min x, 5 min x+y, 6 min y, 7 max x-y (CCW).
  std::size_t v[8] = {0, 0, 0, 0, 0, 0, 0, 0};
  double best[8];
  {
    const double x = pts[0].x(), y = pts[0].y();
    best[0] = x; best[1] = x + y; best[2] = y; best[3] = y - x;
    best[4] = -x; best[5] = -(x + y); best[6] = -y; best[7] = x - y;
  }
  constexpr std::size_t kStride = 4;  // the corners from a quarter of the points: a slightly smaller octagon
  for (std::size_t i = 0; i < n; i += kStride) {
    const double x = pts[i].x(), y = pts[i].y();
    const double key[8] = {x, x + y, y, y - x, -x, -(x + y), -y, x - y};
    for (int d = 0; d < 8; ++d)
      if (key[d] > best[d]) { best[d] = key[d]; v[d] = i; }
  }
  double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
  for (const std::size_t i : v) {
    lo_x = std::min(lo_x, pts[i].x()); hi_x = std::max(hi_x, pts[i].x());
    lo_y = std::min(lo_y, pts[i].y()); hi_y = std::max(hi_y, pts[i].y());
  }
  const double scale = (hi_x - lo_x) + (hi_y - lo_y) +
                       std::max(std::max(std::abs(lo_x), std::abs(hi_x)), std::max(std::abs(lo_y), std::abs(hi_y)));
  const double margin = 1e-9 * scale;
  // The octagon's edges, a zero-length one (a corner extreme in two directions) left out.
  struct Edge { double ox, oy, dx, dy, limit; };
  Edge edges[8];
  int m = 0;
  for (int d = 0; d < 8; ++d) {
    const Vec2& o = pts[v[d]];
    const Vec2& a = pts[v[(d + 1) % 8]];
    const double dx = a.x() - o.x(), dy = a.y() - o.y();
    if (dx == 0 && dy == 0) continue;
    // cross / |edge| is the distance inside; |dx| + |dy| >= |edge|.
    edges[m++] = {o.x(), o.y(), dx, dy, margin * (std::abs(dx) + std::abs(dy))};
  }
  if (m < 3) return;
  auto deep = [&](double x, double y, double times) {
    bool in = true;
    for (int j = 0; j < m; ++j) {
      const Edge& e = edges[j];
      in &= e.dx * (y - e.oy) - e.dy * (x - e.ox) > times * e.limit;
    }
    return in;
  };
  // The box: x between the left corners' largest x and the right corners' least, y likewise,
  // shrunk about its middle until its corners are deep (a tilted octagon holds less of it).
  const double cx0 = std::max({pts[v[3]].x(), pts[v[4]].x(), pts[v[5]].x()}), cx1 = std::min({pts[v[7]].x(), pts[v[0]].x(), pts[v[1]].x()});
  const double cy0 = std::max({pts[v[5]].y(), pts[v[6]].y(), pts[v[7]].y()}), cy1 = std::min({pts[v[1]].y(), pts[v[2]].y(), pts[v[3]].y()});
  double bx0 = 1e300, bx1 = -1e300, by0 = 1e300, by1 = -1e300;  // no box: every point to the edges
  if (cx0 < cx1 && cy0 < cy1) {
    const double mx = 0.5 * (cx0 + cx1), my = 0.5 * (cy0 + cy1), hx = 0.5 * (cx1 - cx0), hy = 0.5 * (cy1 - cy0);
    for (const double f : {1.0, 0.85, 0.7, 0.55, 0.4}) {
      const double x0 = mx - f * hx, x1 = mx + f * hx, y0 = my - f * hy, y1 = my + f * hy;
      if (deep(x0, y0, 2) && deep(x1, y0, 2) && deep(x1, y1, 2) && deep(x0, y1, 2)) {
        bx0 = x0, bx1 = x1, by0 = y0, by1 = y1;
        break;
      }
    }
  }
  // A point beside the box (right of it with y in the box's closed y range,
  // or left, above, below) needs only the edges its side faces: with q the
  // box's point at p's y (or x), an edge's f(p) = f(q) + (the edge's slope
  // term) x (p's distance from the box), and where that term is >= 0, f(p) >=
  // f(q) > twice the margin (the box's corners are deep by twice it, so all
  // of the box is): that edge passes, computed or exact (rounding ~1e-16 of
  // the scale, the margin 1e-9). Right (x >= bx1): the edges with dy > 0; left:
  // dy < 0; above: dx < 0; below: dx > 0. The kept set is the one the eight
  // tests give (an edge left out passes them), at fewer tests per point; a
  // corner point, or no box, tests every edge.
  int side_edges[4][8];
  int side_count[4] = {0, 0, 0, 0};
  for (int j = 0; j < m; ++j) {
    if (edges[j].dy > 0) side_edges[0][side_count[0]++] = j;
    if (edges[j].dy < 0) side_edges[1][side_count[1]++] = j;
    if (edges[j].dx < 0) side_edges[2][side_count[2]++] = j;
    if (edges[j].dx > 0) side_edges[3][side_count[3]++] = j;
  }
  int all_edges[8];
  for (int j = 0; j < m; ++j) all_edges[j] = j;
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 p = pts[i];
    if (p.x() > bx0 && p.x() < bx1 && p.y() > by0 && p.y() < by1) continue;
    const bool in_x = p.x() >= bx0 && p.x() <= bx1, in_y = p.y() >= by0 && p.y() <= by1;
    const int* list = all_edges;
    int count = m;
    if (in_y && p.x() >= bx1) { list = side_edges[0]; count = side_count[0]; }
    else if (in_y && p.x() <= bx0) { list = side_edges[1]; count = side_count[1]; }
    else if (in_x && p.y() >= by1) { list = side_edges[2]; count = side_count[2]; }
    else if (in_x && p.y() <= by0) { list = side_edges[3]; count = side_count[3]; }
    // Kept at the first edge it is not deep inside (most points left here lie near the border).
    for (int j = 0; j < count; ++j) {
      const Edge& e = edges[list[j]];
      if (!(e.dx * (p.y() - e.oy) - e.dy * (p.x() - e.ox) > e.limit)) {
        pts[kept++] = p;
        break;
      }
    }
  }
  pts.resize(kept);
}

// Andrew's monotone chain on every point given; counter-clockwise, no repeated
// last point. convex_hull() below is what callers use.
inline std::vector<Vec2> monotone_chain(std::vector<Vec2> pts) {
  if (pts.size() < 3) return pts;
  std::sort(pts.begin(), pts.end(), [](const Vec2& a, const Vec2& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  std::vector<Vec2> hull(2 * pts.size());
  std::size_t k = 0;
  for (const Vec2& p : pts) {
    while (k >= 2 && cross2(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    const Vec2& p = pts[i - 1];
    while (k >= t && cross2(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  hull.resize(k - 1);
  return hull;
}

// The convex hull: sets of 32 points or more lose their deep interior first
// (drop_deep_interior), since the chain's sort of every point was most of the
// estimator's hull cost. Test Internals.ConvexHullIsTheWholeSetsHull (the same
// hull, bit for bit, as monotone_chain on every point).
inline std::vector<Vec2> convex_hull(std::vector<Vec2> pts) {
  if (pts.size() >= 32) drop_deep_interior(pts);
  return monotone_chain(std::move(pts));
}

// Area (positive for CCW) and area centroid of a simple polygon.
inline double polygon_area(const std::vector<Vec2>& poly, Vec2* centroid = nullptr) {
  double a2 = 0.0;
  Vec2 c = Vec2::Zero();
  // The next vertex without `% size` (a 64-bit division per edge); the same sums in the same order.
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2& p = poly[i];
    const Vec2& q = i + 1 < poly.size() ? poly[i + 1] : poly[0];
    const double w = p.x() * q.y() - q.x() * p.y();
    a2 += w;
    c += (p + q) * w;
  }
  if (centroid) {
    if (std::abs(a2) > 1e-18) {
      *centroid = c / (3.0 * a2);
    } else {
      Vec2 mean = Vec2::Zero();
      for (const Vec2& p : poly) mean += p;
      *centroid = poly.empty() ? mean : Vec2(mean / static_cast<double>(poly.size()));
    }
  }
  return 0.5 * a2;
}

// Point in a counter-clockwise convex polygon (boundary included).
// The filling-rate samples near a silhouette's border test this (tens of thousands
// per frame): the closing edge apart instead of `(i + 1) % size` per edge, which
// cost a 64-bit division each; the same tests in the same order.
inline bool in_convex(const std::vector<Vec2>& poly, const Vec2& p) {
  const std::size_t n = poly.size();
  if (n < 3) return false;
  for (std::size_t i = 0; i + 1 < n; ++i)
    if (cross2(poly[i], poly[i + 1], p) < 0) return false;
  return !(cross2(poly[n - 1], poly[0], p) < 0);  // not `>= 0`: a NaN passes, as before
}

// A counter-clockwise convex polygon prepared for many in_convex tests: per
// edge its start o and its vector a - o, computed once (the same doubles
// cross2 computes per call), so a test costs two subtractions fewer per edge.
// contains(p) == in_convex(poly, p) for every p, bit for bit: the same
// products and differences, the same `< 0` tests (the order of an AND of pure
// tests does not change it). The filling-rate samples of a silhouette's border
// cells test every edge of the hull (tens of thousands of tests per frame).
class ConvexEdges {
 public:
  explicit ConvexEdges(const std::vector<Vec2>& poly) {
    const std::size_t n = poly.size();
    if (n < 3) return;
    edges_.reserve(n);
    for (std::size_t i = 0; i < n; ++i) {
      const Vec2& o = poly[i];
      const Vec2& a = i + 1 < n ? poly[i + 1] : poly[0];
      edges_.push_back({o.x(), o.y(), a.x() - o.x(), a.y() - o.y()});
    }
  }
  bool contains(const Vec2& p) const {
    if (edges_.empty()) return false;
    for (const Edge& e : edges_)
      if (e.dx * (p.y() - e.oy) - e.dy * (p.x() - e.ox) < 0) return false;
    return true;
  }
  // Edge i's test alone: contains(p) is the AND of passes(i, p) over every i.
  bool passes(std::size_t i, const Vec2& p) const {
    const Edge& e = edges_[i];
    return !(e.dx * (p.y() - e.oy) - e.dy * (p.x() - e.ox) < 0);
  }
  struct Edge {
    double ox, oy, dx, dy;
  };
  const std::vector<Edge>& edges() const { return edges_; }

 private:
  std::vector<Edge> edges_;
};

struct Rect2 {
  Vec2 axis_major = Vec2::UnitX();  // unit direction of the longer side
  Vec2 axis_minor = Vec2::UnitY();
  double min_major = 0, max_major = 0, min_minor = 0, max_minor = 0;  // extents along the axes
  double area() const { return (max_major - min_major) * (max_minor - min_minor); }
};

// Minimum-area enclosing rectangle of a convex polygon (rotating calipers: one
// side of the optimum is collinear with a hull edge).
inline Rect2 min_area_rect(const std::vector<Vec2>& hull) {
  Rect2 best;
  double best_area = std::numeric_limits<double>::infinity();
  const std::size_t n = hull.size();
  if (n == 0) return best;
  for (std::size_t i = 0; i < n; ++i) {
    Vec2 e = hull[(i + 1) % n] - hull[i];
    if (e.norm() < 1e-12) continue;
    e.normalize();
    const Vec2 f(-e.y(), e.x());
    double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
    for (const Vec2& p : hull) {
      const double a = p.dot(e), b = p.dot(f);
      a0 = std::min(a0, a); a1 = std::max(a1, a);
      b0 = std::min(b0, b); b1 = std::max(b1, b);
    }
    const double area = (a1 - a0) * (b1 - b0);
    if (area < best_area - 1e-15) {
      best_area = area;
      if (a1 - a0 >= b1 - b0) {
        best.axis_major = e; best.axis_minor = f;
        best.min_major = a0; best.max_major = a1; best.min_minor = b0; best.max_minor = b1;
      } else {
        best.axis_major = f; best.axis_minor = -e;
        best.min_major = b0; best.max_major = b1; best.min_minor = -a1; best.max_minor = -a0;
      }
    }
  }
  if (!std::isfinite(best_area)) {  // degenerate (all points equal)
    best.min_major = best.max_major = hull[0].x();
    best.min_minor = best.max_minor = hull[0].y();
  }
  return best;
}

// A binary raster over an axis-aligned window, row-major.
struct Raster {
  double origin_x = 0, origin_y = 0, cell = 0.003;
  int nx = 0, ny = 0;
  std::vector<unsigned char> on;
  void init(double x0, double y0, double x1, double y1, double cell_m, int margin) {
    cell = cell_m;
    origin_x = x0 - margin * cell;
    origin_y = y0 - margin * cell;
    nx = std::max(1, static_cast<int>(std::ceil((x1 - x0) / cell)) + 1 + 2 * margin);
    ny = std::max(1, static_cast<int>(std::ceil((y1 - y0) / cell)) + 1 + 2 * margin);
    on.assign(static_cast<std::size_t>(nx) * ny, 0);
  }
  int ix(double x) const { return floor_to_int((x - origin_x) / cell); }
  int iy(double y) const { return floor_to_int((y - origin_y) / cell); }
  // static_cast<int>(std::floor(t)) for every t whose floor fits an int (outside
  // that range both conversions are undefined; on x86-64 both give INT_MIN), in a
  // third of the instructions: the estimator and the merge check call ix/iy for
  // every point and every filling-rate sample (4 per sample, 80 000 samples per
  // 20-object frame). Test Internals.RasterFloorToIntIsTheIntegerFloor.
  static int floor_to_int(double t) {
    const int i = static_cast<int>(t);  // toward zero
    return i > t && i != std::numeric_limits<int>::min() ? i - 1 : i;
  }
  bool inside(int i, int j) const { return i >= 0 && j >= 0 && i < nx && j < ny; }
  unsigned char& at(int i, int j) { return on[static_cast<std::size_t>(j) * nx + i]; }
  unsigned char at(int i, int j) const { return on[static_cast<std::size_t>(j) * nx + i]; }
  bool test(double x, double y) const {
    const int i = ix(x), j = iy(y);
    return inside(i, j) && at(i, j) != 0;
  }
  void set(double x, double y) {
    const int i = ix(x), j = iy(y);
    if (inside(i, j)) at(i, j) = 1;
  }
  double cell_center_x(int i) const { return origin_x + (i + 0.5) * cell; }
  double cell_center_y(int j) const { return origin_y + (j + 0.5) * cell; }
};

// A raster's locate() and at() for a hot loop, its window copied into the
// object: the filling-rate loop calls out-of-line code (CellConvexTest's
// classify), after which the compiler reloads every field of a Raster it cannot
// prove unchanged (origin, cell, nx, ny, on's data: ~10 loads and an int to
// double conversion per sample); the copy's fields stay in registers. The same
// locate(x, y, i, j) is inside(ix(x), iy(y)) and then i = ix(x), j = iy(y), in
// fewer instructions (the filling rate asks it twice for each of its 80 000
// samples a frame): t = (x - origin_x) / cell, the same double as ix's, lies in
// [0, nx) exactly when floor(t) does (nx is an integer), and for t >= 0 the
// truncation is the floor. NaN or inf: false. Test Internals.RasterLocateIsIxIyInside.
struct RasterLookup {
  explicit RasterLookup(const Raster& r)
      : origin_x(r.origin_x), origin_y(r.origin_y), cell(r.cell), nx_d(r.nx), ny_d(r.ny), nx(r.nx), on(r.on.data()) {}
  bool locate(double x, double y, int& i, int& j) const {
    const double tx = (x - origin_x) / cell;
    if (!(tx >= 0 && tx < nx_d)) return false;
    const double ty = (y - origin_y) / cell;
    if (!(ty >= 0 && ty < ny_d)) return false;
    i = static_cast<int>(tx);
    j = static_cast<int>(ty);
    return true;
  }
  unsigned char at(int i, int j) const { return on[static_cast<std::size_t>(j) * nx + i]; }
  double origin_x, origin_y, cell, nx_d, ny_d;  // nx_d, ny_d: nx, ny as doubles, exact
  int nx;
  const unsigned char* on;
};

// ConvexEdges::contains(p) for points p known to fall in one cell of a raster
// (r.ix(p.x()) == a, r.iy(p.y()) == b), the same answer for every such p, with
// the edges that decide the whole cell judged once per cell, not per point.
// Why: the filling rate tests its samples of a silhouette's border cells
// against every hull edge (~15 edges, ~29 000 tests per 20-object frame, 4 M
// instructions); a cell a few millimetres wide is crossed by one or two of them.
// Per cell (on its first test): an edge whose value is >= 0 at every point of
// the cell is dropped, an edge < 0 at every point makes the cell out; the rest
// (the undecided) are tested per point as contains() tests them, so the answer
// is contains()'s bit for bit. "Every point": the edge's linear function
// f = dx (y - oy) - dy (x - ox) at the cell rectangle's corner where it is
// least (by dx's and dy's signs: A b + B a + C, the coefficients per edge once)
// and its range over the rectangle (R = |dx| h + |dy| w), the rectangle widened
// by 1e-6 cell plus 1e-12 of the raster's coordinates (a point's computed ix/iy
// put it in the cell, its true place is within rounding of it: ~1e-16
// relative), and a decision needs a margin of 1e-10 of the magnitudes the sums
// hold (both this value and the one contains() computes at the point are within
// ~10 ulps of that magnitude of the true one: 1e5 times over; as a distance,
// 1e-10 of the coordinates: sub-nanometre). NaN or inf anywhere: the edge stays
// undecided (every comparison with NaN is false). Test
// Internals.CellConvexTestIsContainsForEveryPoint.
class CellConvexTest {
 public:
  CellConvexTest(const ConvexEdges& edges, const Raster& r)
      : edges_(edges), nx_(r.nx), first_(static_cast<std::size_t>(r.nx) * r.ny, kUnknown) {
    const double wx = 1e-6 * r.cell + 1e-12 * (std::abs(r.origin_x) + (r.nx + 1) * r.cell);
    const double wy = 1e-6 * r.cell + 1e-12 * (std::abs(r.origin_y) + (r.ny + 1) * r.cell);
    const double ax = std::abs(r.origin_x) + (r.nx + 1) * r.cell + wx, ay = std::abs(r.origin_y) + (r.ny + 1) * r.cell + wy;
    for (const ConvexEdges::Edge& e : edges.edges()) {
      // Least f over cell (a, b): y at its bottom (dx >= 0) or top, x at its right (dy >= 0) or left.
      const double yoff = e.dx >= 0 ? -wy : r.cell + wy, xoff = e.dy >= 0 ? r.cell + wx : -wx;
      CellEdge c;
      c.A = e.dx * r.cell;
      c.B = -e.dy * r.cell;
      c.C = e.dx * (r.origin_y + yoff - e.oy) - e.dy * (r.origin_x + xoff - e.ox);
      c.R = std::abs(e.dx) * (r.cell + 2 * wy) + std::abs(e.dy) * (r.cell + 2 * wx);
      c.tol = 1e-10 * (std::abs(e.dx) * (ay + std::abs(e.oy)) + std::abs(e.dy) * (ax + std::abs(e.ox)) + c.R) + 1e-290;
      cell_edges_.push_back(c);
    }
  }
  // contains(p) of the edges, for p in cell (a, b) of the raster (inside it).
  // Small, to be inlined into the sample loop; the cell's first test classifies it.
  bool contains(int a, int b, const Vec2& p) {
    int& f = first_[static_cast<std::size_t>(b) * nx_ + a];
    if (f < 0) {
      if (f == kOut) return false;
      f = classify(a, b);
      if (f == kOut) return false;
    }
    const int* undecided = pool_.data() + f;
    for (int j = 1, count = undecided[0]; j <= count; ++j)
      if (!edges_.passes(static_cast<std::size_t>(undecided[j]), p)) return false;
    return true;
  }

 private:
  static constexpr int kUnknown = -2, kOut = -1;
  struct CellEdge {
    double A, B, C, R, tol;
  };
  // Out of line: the few thousand first tests of a cell only; contains() stays small enough to inline.
  [[gnu::noinline]] int classify(int a, int b) {
    if (cell_edges_.empty()) return kOut;  // under 3 vertices: contains() is false
    const int start = static_cast<int>(pool_.size());
    pool_.push_back(0);
    int count = 0;
    const double da = a, db = b;
    for (std::size_t i = 0; i < cell_edges_.size(); ++i) {
      const CellEdge& e = cell_edges_[i];
      const double lo = e.A * db + e.B * da + e.C;
      if (lo > e.tol) continue;  // every point of the cell passes this edge
      if (lo + e.R < -e.tol) {   // every point fails it: the cell is out
        pool_.resize(static_cast<std::size_t>(start));
        return kOut;
      }
      pool_.push_back(static_cast<int>(i));
      ++count;
    }
    pool_[static_cast<std::size_t>(start)] = count;
    return start;
  }
  const ConvexEdges& edges_;
  int nx_;
  std::vector<CellEdge> cell_edges_;
  std::vector<int> first_;  // per cell: kUnknown, kOut, or its entry in pool_ (count, then edge indices)
  std::vector<int> pool_;
};

// Morphological closing (square structuring element of radius r) then hole filling.
inline void close_and_fill(Raster& r, int radius) {
  const int nx = r.nx, ny = r.ny;
  // Separable max (dilate) / min (erode) filter; cells beyond the raster count
  // as 0. Written as whole-row operations (contiguous, vectorisable) instead of
  // a window loop per cell: the same values, a fraction of the instructions
  // (the closing was 7 % of a 20-object frame's).
  auto morph = [&](bool dilate) {
    // 16 cells at a time (SSE2's unsigned byte max/min: the same bytes as
    // std::max/std::min per cell; -O2 left the byte loops scalar, ~4
    // instructions a cell), the row's rest one by one. d and s never overlap.
    auto combine = [dilate](unsigned char* d, const unsigned char* s, int count) {
      int i = 0;
      if (dilate) {
#if defined(__SSE2__)
        for (; i + 16 <= count; i += 16)
          _mm_storeu_si128(reinterpret_cast<__m128i*>(d + i),
                           _mm_max_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(d + i)),
                                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i))));
#endif
        for (; i < count; ++i) d[i] = std::max(d[i], s[i]);
      } else {
#if defined(__SSE2__)
        for (; i + 16 <= count; i += 16)
          _mm_storeu_si128(reinterpret_cast<__m128i*>(d + i),
                           _mm_min_epu8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(d + i)),
                                        _mm_loadu_si128(reinterpret_cast<const __m128i*>(s + i))));
#endif
        for (; i < count; ++i) d[i] = std::min(d[i], s[i]);
      }
    };
    std::vector<unsigned char> tmp(r.on.size());
    for (int j = 0; j < ny; ++j) {
      const unsigned char* src = r.on.data() + static_cast<std::size_t>(j) * nx;
      unsigned char* dst = tmp.data() + static_cast<std::size_t>(j) * nx;
      std::copy(src, src + nx, dst);  // k = 0
      for (int k = 1; k <= radius; ++k) {
        if (k >= nx) {
          if (!dilate) std::fill(dst, dst + nx, 0);
          continue;
        }
        combine(dst, src + k, nx - k);  // neighbour i + k, inside for i < nx - k
        combine(dst + k, src, nx - k);  // neighbour i - k, inside for i >= k
        if (!dilate) {
          std::fill(dst + nx - k, dst + nx, 0);  // i + k beyond the raster
          std::fill(dst, dst + k, 0);            // i - k beyond the raster
        }
      }
    }
    for (int j = 0; j < ny; ++j) {
      unsigned char* dst = r.on.data() + static_cast<std::size_t>(j) * nx;
      if (!dilate && (j - radius < 0 || j + radius >= ny)) {
        std::fill(dst, dst + nx, 0);
        continue;
      }
      const int j0 = std::max(0, j - radius), j1 = std::min(ny - 1, j + radius);
      std::copy(tmp.data() + static_cast<std::size_t>(j0) * nx, tmp.data() + static_cast<std::size_t>(j0 + 1) * nx, dst);
      for (int jj = j0 + 1; jj <= j1; ++jj) combine(dst, tmp.data() + static_cast<std::size_t>(jj) * nx, nx);
    }
  };
  if (radius > 0) {
    morph(true);
    morph(false);
  }
  // Hole filling: flood the outside from the border; whatever is not reached is inside.
  // The stack holds (i, j), not the cell index: no division per visited cell. The
  // flooded set does not depend on the visiting order. A cell is pushed at most
  // once (marked when pushed), so the stack is one array of the raster's size with
  // a top index: no growth and no out-of-line emplace_back per cell.
  std::vector<unsigned char> outside(r.on.size(), 0);
  // Not value-initialised (a vector of pairs zeroed 8 bytes a cell, every one
  // written before it is read): two ints a cell, i then j.
  const std::unique_ptr<int[]> stack(new int[2 * r.on.size()]);
  std::size_t top = 0;
  auto push = [&](int i, int j) {
    const std::size_t k = static_cast<std::size_t>(j) * nx + i;
    if (!r.on[k] && !outside[k]) {
      outside[k] = 1;
      stack[2 * top] = i;
      stack[2 * top + 1] = j;
      ++top;
    }
  };
  for (int i = 0; i < nx; ++i) { push(i, 0); push(i, ny - 1); }
  for (int j = 0; j < ny; ++j) { push(0, j); push(nx - 1, j); }
  while (top > 0) {
    --top;
    const int i = stack[2 * top], j = stack[2 * top + 1];
    if (i > 0) push(i - 1, j);
    if (i + 1 < nx) push(i + 1, j);
    if (j > 0) push(i, j - 1);
    if (j + 1 < ny) push(i, j + 1);
  }
  for (std::size_t k = 0; k < r.on.size(); ++k) r.on[k] = outside[k] ? 0 : 1;
}

// x = A.ldlt().solve(r) for a symmetric 3x3 A, bit for bit as Eigen 3.4
// computes it (Cholesky/LDLT.h: ldlt_inplace<Lower>::unblocked, then
// _solve_impl_transposed with the completely unrolled triangular solves of a
// fixed-size vector): the same pivots, the same products, sums and divisions
// in the same order (no FMA: the build targets baseline x86-64, and every sum
// here has at most two terms, so no reordering question arises), on the
// permuted entries instead of swapped storage. A must be symmetric, both
// triangles equal (the moment matrix is): Eigen reads the lower one, this the
// one the permutation names. Why: the top-flat test solves one 3x3 system per
// silhouette cell (~4000 per 20-object frame; the generic LDLT path cost ~600
// instructions each: the l1 norm it keeps for rcond(), the sign bookkeeping,
// dynamic-size blocks, swaps in memory), and the slope decides a flat cell at
// a threshold, so the answer must not move by one bit. Test
// Internals.LdltSolve3IsEigensLdltBitForBit.
inline Eigen::Vector3d ldlt_solve3(const Eigen::Matrix3d& A, const Eigen::Vector3d& r) {
  // Eigen's pivot search compares the trailing corner's diagonal before that
  // step's update, i.e. the original diagonal entries: the symmetric
  // permutation q (position -> row of A) is known before any arithmetic, and
  // B = A[q][q] (symmetric: B(i, j) = A(q_i, q_j)) is what Eigen's swaps leave
  // in place. The first on a tie, a NaN never wins (Eigen's maxCoeff: `>`).
  int q[3] = {0, 1, 2};
  {
    int big = 0;
    if (std::abs(A(1, 1)) > std::abs(A(0, 0))) big = 1;
    if (std::abs(A(2, 2)) > std::abs(A(big, big))) big = 2;
    std::swap(q[0], q[big]);
    if (std::abs(A(q[2], q[2])) > std::abs(A(q[1], q[1]))) std::swap(q[1], q[2]);
  }
  double d0 = A(q[0], q[0]), d1 = A(q[1], q[1]), d2 = A(q[2], q[2]);
  double l10 = A(q[1], q[0]), l20 = A(q[2], q[0]), l21 = A(q[2], q[1]);
  if (!(std::abs(d0) > 0.0)) {
    // A zero (or NaN) first pivot: then no swap was made (any other diagonal
    // would have won), and Eigen stops with the matrix as it is.
    // (the second step's swap above not made either).
    q[0] = 0; q[1] = 1; q[2] = 2;
    d1 = A(1, 1);
    d2 = A(2, 2);
    l10 = A(1, 0);
    l20 = A(2, 0);
    l21 = A(2, 1);
  } else {
    l10 /= d0;
    l20 /= d0;
    // Step 1: temp = d0 * l10; d1 -= l10 * temp; A21 -= A20 * temp; A21 /= d1.
    const double t10 = d0 * l10;
    d1 -= l10 * t10;
    l21 -= l20 * t10;
    if (std::abs(d1) > 0.0) l21 /= d1;
    // Step 2: temp = (d0 * l20, d1 * l21); d2 -= l20 * temp0 + l21 * temp1.
    const double t20 = d0 * l20, t21 = d1 * l21;
    d2 -= l20 * t20 + l21 * t21;
  }
  // x = P r; L (unit lower) row by row; D's pseudo-inverse; L^T from the last row; P^T.
  const double x0 = r(q[0]);
  const double x1 = r(q[1]) - l10 * x0;
  const double x2 = r(q[2]) - (l20 * x0 + l21 * x1);
  constexpr double tiny = std::numeric_limits<double>::min();
  const double z0 = std::abs(d0) > tiny ? x0 / d0 : 0.0;
  const double z1 = std::abs(d1) > tiny ? x1 / d1 : 0.0;
  const double z2 = std::abs(d2) > tiny ? x2 / d2 : 0.0;
  const double w1 = z1 - l21 * z2;
  const double w0 = z0 - (l10 * w1 + l20 * z2);
  Eigen::Vector3d out;
  out(q[0]) = w0;
  out(q[1]) = w1;
  out(q[2]) = z2;
  return out;
}

// std::hypot(a, b) <= limit, with hypot called only where a cheaper test
// cannot be sure. For a limit in [1e-100, 1e100], a * a + b * b is within a
// few units in the last place of the true sum of squares (or overflows to
// inf: then hypot > 1e154 > limit; or is subnormal: then hypot < 1e-153 <
// limit), and hypot is within one, so a sum of squares below limit^2
// (1 - 1e-9) or above limit^2 (1 + 1e-9) gives hypot's answer; NaN, the band
// between and any other limit go to hypot. Test Internals.HypotAtMostIsHypotsAnswer.
inline bool hypot_at_most(double a, double b, double limit) {
  if (!(limit >= 1e-100 && limit <= 1e100)) return std::hypot(a, b) <= limit;
  const double s = a * a + b * b, l2 = limit * limit;
  if (s < l2 * (1.0 - 1e-9)) return true;
  if (s > l2 * (1.0 + 1e-9)) return false;
  return std::hypot(a, b) <= limit;
}

}  // namespace vacgrasp::perception::detail
