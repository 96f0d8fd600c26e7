// Occluded objects seen in pieces (docs/perception.md, "Occluded objects").
//
// An object partly hidden by a nearer one is often seen as two (or more)
// disjoint pieces: a box or a lying cylinder with a bottle in front of it.
// Depth clustering cannot join them (nothing connects them in 3-D), yet they are
// one object to pick. The evidence that two clusters A and B are the pieces of
// one surface, and not two objects:
//  - an OCCLUSION GAP, not a depth gap: walking through the image from a pixel
//    of A to a pixel of B, every pixel between them is nearer to the camera than
//    the straight line from A's pixel to B's (by more than cluster_tolerance_m,
//    the depth step that separates clusters) or invalid (the occluder's shadow),
//    and at least one of them is a real nearer point (the occluder itself). A
//    table pixel or a farther surface between them means they are apart.
//    "Farther" is measured against A's range on the walk's pixel or, where
//    A's end is a top (its normal within kMaxNormalAngleDeg of the table's),
//    against the plane through A's edge parallel to the table: a top seen
//    obliquely recedes from the camera, so a walk across a tall occluder onto
//    the same top meets pixels beyond A's range (the occluder's own far top,
//    the top's hidden rest) that are no depth gap. Such lines admit B on or
//    behind that plane, which a separate object beyond A's hidden far edge is
//    too; a join that only they support must pass the see-through test with
//    the noise of one object (kMaxSeenThroughFractionTopPlane), not a majority.
//  - the SAME SURFACE on both ends, a few pixels in from the occlusion edge
//    (7 x 7 pixels of their own cluster): one plane (normals within
//    kMaxNormalAngleDeg, the ends on their mean plane within the table's inlier
//    band ransac_distance_m plus the slope the normal error allows over the
//    gap: a box face, a lying cylinder along its axis; two ends parallel to
//    the table when their heights above it agree within ransac_distance_m) or one convex cylinder
//    (the ends' normals meet its axis at one radius of 1-25 cm: a standing can
//    seen on both sides of a bottle). Two objects rarely pass along many lines.
//  - enough lines: at least kMinLines such walks, and a clear majority
//    (kMinConsistentFraction) of the walks that reach B across an occluder, so
//    one lucky line of noise does not join.
//  - NOT SEEN THROUGH: a convex object (a box, a can, a lying cylinder) holds
//    the straight segment between any two of its points, so every pixel on the
//    image line between them sees that object or something nearer. When most
//    lines between the two pieces' pixels see a surface farther than that
//    segment (the table between two boxes the occluder only partly hides), the
//    pieces are two objects whatever their surfaces have in common (two boxes
//    of one height and one print beside a taller one pass every test above).
//  - where the cloud has colour: no clear colour difference. Chromaticity
//    (r, g, b) / (r + g + b) ignores the light's intensity (the occluder's
//    shadow darkens one piece); pieces whose mean chromaticities differ by more
//    than kChromaSpreads times their own spread are two objects. On the mOSD
//    scans (Kinect v1 colour, printed cartons) the spreads are large and this
//    never fires; it separates plain objects of different colours.
// Every length is in metres (the cluster tolerance, the inlier band, the
// longest gap), every angle in degrees, so they hold for any depth camera.
#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>
#include <numeric>
#include <sstream>
#include <tuple>

#include <Eigen/Eigenvalues>

#include "internal.hpp"

namespace vacgrasp::perception::detail {

namespace {

// The widest occluder a gap may be: projected onto the hidden surface. Objects
// of this cell are at most ~0.3 m across; a longer gap is two objects far apart.
constexpr double kMaxGapM = 0.30;
// Normals, line counts and colour: the shared same-surface test (internal.hpp).
using same_surface::kChromaSpreads;
using same_surface::kMaxNormalAngleDeg;
using same_surface::kMinConsistentFraction;
using same_surface::kMinLines;
// The slope a normal error of this angle adds over the gap, on top of the noise band.
constexpr double kSlopeDeg = 5.0;
// The surfaces are compared a few pixels away from the occlusion edge (whose
// pixels mix the two depths), on 7 x 7 pixel patches.
constexpr int kEdgeInset = 2;
constexpr int kHalfWindow = 3;

struct Grid {
  int W = 0, H = 0;
  const std::vector<Eigen::Vector3f>* pts = nullptr;
  const std::vector<std::int32_t>* label = nullptr;
  bool valid(int u, int v) const {
    return u >= 0 && v >= 0 && u < W && v < H && std::isfinite((*pts)[static_cast<std::size_t>(v) * W + u].x());
  }
  const Eigen::Vector3f& at(int u, int v) const { return (*pts)[static_cast<std::size_t>(v) * W + u]; }
  std::int32_t lab(int u, int v) const { return (*label)[static_cast<std::size_t>(v) * W + u]; }
};

// Local plane normal (PCA of the 7 x 7 pixels of the same cluster), oriented to the camera.
// One pass: the first and second moments of the points about the window's
// centre point (the patch spans a few cm: their rounding is ~1e-16 of its
// extent squared, far below the noise-level smallest eigenvalue), the
// covariance from them; the two-pass form stored the points and read them twice.
struct Moments {
  Eigen::Vector3d o = Eigen::Vector3d::Zero();  // the origin of the moments
  double sx = 0, sy = 0, sz = 0, xx = 0, yx = 0, zx = 0, yy = 0, zy = 0, zz = 0;
  int k = 0;
  void add(const Eigen::Vector3f& p) {
    const double x = p.x() - o.x(), y = p.y() - o.y(), z = p.z() - o.z();
    ++k;
    sx += x, sy += y, sz += z;
    xx += x * x, yx += y * x, zx += z * x, yy += y * y, zy += z * y, zz += z * z;
  }
};
bool local_normal(const Grid& g, int u, int v, std::int32_t l, Eigen::Vector3d& n) {
  Moments m;
  if (g.valid(u, v)) m.o = g.at(u, v).cast<double>();  // else about the camera: still ~1e-12 rad in double
  if (u >= kHalfWindow && v >= kHalfWindow && u + kHalfWindow < g.W && v + kHalfWindow < g.H) {
    // The patch inside the grid: the same pixels in the same order, without the bounds tests.
    for (int dv = -kHalfWindow; dv <= kHalfWindow; ++dv) {
      const std::size_t row = static_cast<std::size_t>(v + dv) * g.W + u;
      for (int du = -kHalfWindow; du <= kHalfWindow; ++du) {
        const Eigen::Vector3f& p = (*g.pts)[row + du];
        if ((*g.label)[row + du] == l && std::isfinite(p.x())) m.add(p);
      }
    }
  } else {
    for (int dv = -kHalfWindow; dv <= kHalfWindow; ++dv)
      for (int du = -kHalfWindow; du <= kHalfWindow; ++du)
        if (g.valid(u + du, v + dv) && g.lab(u + du, v + dv) == l) m.add(g.at(u + du, v + dv));
  }
  if (m.k < 12) return false;
  const double inv = 1.0 / m.k;
  Eigen::Matrix3d cov;  // the lower triangle: all the solver reads; the upper mirrors it
  cov(0, 0) = m.xx - m.sx * m.sx * inv, cov(1, 0) = m.yx - m.sy * m.sx * inv, cov(2, 0) = m.zx - m.sz * m.sx * inv;
  cov(1, 1) = m.yy - m.sy * m.sy * inv, cov(2, 1) = m.zy - m.sz * m.sy * inv, cov(2, 2) = m.zz - m.sz * m.sz * inv;
  cov(0, 1) = cov(1, 0), cov(0, 2) = cov(2, 0), cov(1, 2) = cov(2, 1);
  if (!smallest_eigenvector(cov, n)) return false;
  const Eigen::Vector3d mean = m.o + Eigen::Vector3d(m.sx, m.sy, m.sz) * inv;
  if (n.dot(mean) > 0) n = -n;
  return true;
}

// The two ends on ONE convex round surface (a standing can seen left and right
// of a bottle in front of it): their normals meet the cylinder's axis at the
// same point, p - r na = q - r nb across the axis, for a radius r between
// kMinRadiusM and kMaxRadiusM; the mismatch across the axis within tol_m.
constexpr double kMinRadiusM = 0.01, kMaxRadiusM = 0.25;
bool cocylindrical(const Eigen::Vector3d& p, const Eigen::Vector3d& na, const Eigen::Vector3d& q,
                   const Eigen::Vector3d& nb, double tol_m) {
  const Eigen::Vector3d axis = na.cross(nb);
  if (axis.norm() < std::sin(kMaxNormalAngleDeg * M_PI / 180.0)) return false;  // parallel normals: the plane test
  const Eigen::Vector3d a = axis.normalized();
  auto across = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(v - a * a.dot(v)); };
  const Eigen::Vector3d dp = across(p - q), dn = across(na - nb);
  const double r = dp.dot(dn) / dn.squaredNorm();
  if (r < kMinRadiusM || r > kMaxRadiusM) return false;
  return (dp - r * dn).norm() <= tol_m;
}

// Both ends' normals within the normal angle of the table's (either sign: the
// table's normal need not point to the camera).
bool parallel_to_table(const Eigen::Vector3d& na, const Eigen::Vector3d& nb, const Plane& table, double cos_normal) {
  return std::abs(na.dot(table.normal)) >= cos_normal && std::abs(nb.dot(table.normal)) >= cos_normal;
}

// The image line's pixels: x_s = u0 + round(s d / n) for s = 1 .. n - 1 (|d| <=
// n), rounded half away from zero as std::lround(double(s) * d / n) rounds
// (that quotient is exact where it is a half, and elsewhere at least 1 / (2 n)
// from one, far beyond its rounding), stepped in integers: floor((2 s |d| + n)
// / (2 n)), its remainder carried from step to step (the line's major axis, |d|
// = n, steps every time). The two lround calls were ~50 of the ~110
// instructions per pixel of the see-through test.
struct LineStep {
  int d2, n2, rem;
  LineStep(int d, int n) : d2(2 * std::abs(d)), n2(2 * n), rem(n) {}
  bool next() {  // whether round(s |d| / n) went up by one at this step
    rem += d2;
    if (rem < n2) return false;
    rem -= n2;
    return true;
  }
};
// Seen through (the fourth test above): pixel a and pixel b on one convex
// object see no surface farther than the segment between their points on the
// image line between them. A pixel whose point lies behind the segment by more
// than margin_m (the depth step that separates clusters) proves them apart. The
// segment's point on that pixel's ray: p + t (q - p) nearest the ray (the ray
// lies in the plane of the camera centre, p and q, up to the pixel's rounding).
// Pixels without a point (shadows, holes) say nothing.
bool seen_through(const Grid& g, int ua, int va, int ub, int vb, double margin_m) {
  const Eigen::Vector3d p = g.at(ua, va).cast<double>(), q = g.at(ub, vb).cast<double>(), pq = q - p;
  const int du = ub - ua, dv = vb - va, n = std::max(std::abs(du), std::abs(dv));
  // The grid index walked along the line: the major axis steps each time, the
  // minor one when its rounded coordinate goes up.
  const bool along_u = std::abs(du) >= std::abs(dv);
  const std::ptrdiff_t step_u = du < 0 ? -1 : 1, step_v = dv < 0 ? -g.W : g.W;
  const std::ptrdiff_t major = along_u ? step_u : step_v, minor = along_u ? step_v : step_u;
  LineStep minor_axis(along_u ? dv : du, n);
  std::ptrdiff_t k = static_cast<std::ptrdiff_t>(va) * g.W + ua;
  for (int s = 1; s < n; ++s) {
    // Between two grid pixels: inside the grid, only the point's validity to test.
    k += major;
    if (minor_axis.next()) k += minor;
    const Eigen::Vector3f& at = (*g.pts)[static_cast<std::size_t>(k)];
    if (!std::isfinite(at.x())) continue;
    const double sx = at.x(), sy = at.y(), sz = at.z();
    const double range2 = sx * sx + sy * sy + sz * sz;
    if (!(range2 > 0)) continue;
    // The segment's point's depth along the ray, (p + t pq) . ray for t in [0, 1],
    // lies between p's and q's: a point nearer than both plus the margin (the
    // occluder, most pixels of a line) cannot be behind it; the exact point is
    // found only for the others. In scalars, times the range (no division):
    // range^2 <= min(p . seen, q . seen) + margin range.
    const double range_s = std::sqrt(range2);
    if (range2 <= std::min(p.x() * sx + p.y() * sy + p.z() * sz, q.x() * sx + q.y() * sy + q.z() * sz) + margin_m * range_s)
      continue;
    const Eigen::Vector3d seen = at.cast<double>();
    const double range = seen.norm();
    if (!(range > 0)) continue;
    const Eigen::Vector3d ray = seen / range;
    const Eigen::Vector3d across = pq.cross(ray);
    if (!(across.squaredNorm() > 0)) continue;  // the segment along the ray: no point to compare
    const double t = std::clamp(-p.cross(ray).dot(across) / across.squaredNorm(), 0.0, 1.0);
    if (range > (p + t * pq).dot(ray) + margin_m) return true;
  }
  return false;
}

// Pixels of one convex object give no line that sees through, apart from a few
// of noise or of a cluster that is not quite convex (a mixed edge pixel, a
// notch): on the 31 mOSD scenes at 9 phases every right join had at most 41 %,
// every join of two objects at least 61 %. Two pieces more than half of whose
// lines see through are two objects. Up to kSeenThroughSamples pixels of each
// piece (spread over it in scan order), every pair of them a line.
constexpr double kMaxSeenThroughFraction = 0.5;
// A join whose lines only the top-plane reference admits (B lower than A's
// edge or beyond A's range: where a separate object standing past A's hidden
// far edge is seen, as well as the receding rest of A's top) has no depth
// evidence that the surface continues across the occluder; it rests on
// convexity alone, so the hull between the pieces must be hidden up to noise.
// The noise of right joins of the range walk on the 31 mOSD scenes x 9 phases
// was at most 0.141 (learn38's table-range row aside); top-plane-only joins
// measured 0.000-0.047 (right: test46, test59, test61) and 0.201-0.976
// (refused: test56's boxes beyond the leaning carton's far edge among them);
// every limit between 0.047 and 0.201 gives the same output there.
constexpr double kMaxSeenThroughFractionTopPlane = 0.15;
constexpr std::size_t kSeenThroughSamples = 24;
using Pixels = std::vector<std::pair<int, int>>;  // (u, v)
// Stops once more than `limit` of all its lines have seen through: the pair is
// refused then whatever the rest show (the value returned is above limit).
double seen_through_fraction(const Grid& g, const Pixels& a, const Pixels& b, double margin_m, double limit) {
  auto pick = [](const Pixels& all) {
    Pixels some;
    const std::size_t n = std::min(all.size(), kSeenThroughSamples);
    for (std::size_t i = 0; i < n; ++i) some.push_back(all[(2 * i + 1) * all.size() / (2 * n)]);
    return some;
  };
  const Pixels sa = pick(a), sb = pick(b);
  const int all_lines = static_cast<int>(sa.size() * sb.size());
  int lines = 0, through = 0;
  for (const auto& [ua, va] : sa)
    for (const auto& [ub, vb] : sb) {
      ++lines;
      if (!seen_through(g, ua, va, ub, vb, margin_m)) continue;
      if (static_cast<double>(++through) / all_lines > limit) return static_cast<double>(through) / all_lines;
    }
  return lines > 0 ? static_cast<double>(through) / lines : 0.0;
}

struct PairEvidence {
  int lines = 0;       // walks from A that reached B across an occluder
  int consistent = 0;  // of those, with the same surface on both ends
  int lines_top = 0, consistent_top = 0;  // the same with the top-plane reference where A is a top
};

}  // namespace

// The closed form (internal.hpp). Eigen's iterative solver (Householder
// tridiagonalisation and implicit QR) cost ~1,700 instructions per 3 x 3
// covariance (callgrind, 640x480 seed 1), most of the patch normals' cost in
// this join and the side walls; this ~210. With the trace scaled to 1 the
// eigenvalues l0 <= l1 <= l2 are the roots of f(x) = x^3 - x^2 + m x - d (m
// the sum of the principal 2 x 2
// minors, d the determinant), all in [0, 1]. Newton's method from x = 0 (left
// of the smallest root) converges to l0 monotonically: f is real-rooted. The
// cofactor columns of M = cov - l0 I (the cross products of its rows) are each
// (l1 - l0)(l2 - l0) v0 v0_k plus an error of the rounding of M (~1e-16 per
// entry) and of l0's error delta along v1 and v2 (delta / (l1 - l0) in angle):
// the largest of them is v0 to within ~1e-9 rad where l1 - l0 >= kMinGap and
// delta <= kMaxRootError (l1 - l0). Elsewhere (two near-equal small
// eigenvalues: v0 hardly defined, the iterative solver's answer is as
// arbitrary) it is the iterative solver, so those patches keep their normal.
bool smallest_eigenvector(const Eigen::Matrix3d& cov, Eigen::Vector3d& n) {
  // The relative gap (l1 - l0) / trace below which the iterative solver decides.
  constexpr double kMinGap = 1e-3;
  // l0's error allowed, a fraction of the gap: its angle error in radians.
  constexpr double kMaxRootError = 1e-11;
  constexpr int kMaxNewtonSteps = 24;
  auto iterative = [&] {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    if (es.info() != Eigen::Success) return false;
    n = es.eigenvectors().col(0).normalized();
    return true;
  };
  const double t = cov(0, 0) + cov(1, 1) + cov(2, 2);
  if (!(t > 0) || !std::isfinite(t)) return iterative();
  const double s = 1.0 / t;
  const double a00 = cov(0, 0) * s, a11 = cov(1, 1) * s, a22 = cov(2, 2) * s;
  const double a10 = cov(1, 0) * s, a20 = cov(2, 0) * s, a21 = cov(2, 1) * s;
  if (!std::isfinite(a10 + a20 + a21)) return iterative();
  const double m = a00 * a11 - a10 * a10 + a00 * a22 - a20 * a20 + a11 * a22 - a21 * a21;
  const double d = a00 * (a11 * a22 - a21 * a21) - a10 * (a10 * a22 - a21 * a20) + a20 * (a10 * a21 - a11 * a20);
  double x = 0, step = INFINITY;
  for (int i = 0; i < kMaxNewtonSteps; ++i) {
    const double f = ((x - 1) * x + m) * x - d, df = (3 * x - 2) * x + m;
    if (!(df > 0)) return iterative();  // f' > 0 left of a simple smallest root
    step = f / df;
    x -= step;
    if (std::abs(step) <= 1e-16) break;
  }
  // l1 and l2 are the roots of y^2 - (1 - l0) y + (m - l0 (1 - l0)).
  const double rest = 1 - x, prod = m - x * rest;
  const double l1 = 2 * prod / (rest + std::sqrt(std::max(0.0, rest * rest - 4 * prod)));
  const double gap = l1 - x;
  if (!(gap >= kMinGap) || !(std::abs(step) <= kMaxRootError * gap)) return iterative();
  const Eigen::Vector3d r0(a00 - x, a10, a20), r1(a10, a11 - x, a21), r2(a20, a21, a22 - x);
  const Eigen::Vector3d c01 = r0.cross(r1), c02 = r0.cross(r2), c12 = r1.cross(r2);
  const double n01 = c01.squaredNorm(), n02 = c02.squaredNorm(), n12 = c12.squaredNorm();
  if (n01 >= n02 && n01 >= n12) n = c01 / std::sqrt(n01);
  else if (n02 >= n12) n = c02 / std::sqrt(n02);
  else n = c12 / std::sqrt(n12);
  return n.allFinite() ? true : iterative();
}

// Mean chromaticity (r, g, b) / (r + g + b) of each cluster: independent of
// the light's intensity (a shadow scales r, g and b alike), and its spread (RMS
// distance to the mean): a printed carton spreads widely, a plain one hardly
// (sensor noise). Pixels too dark for a chromaticity (r + g + b < 30) are skipped.
void cluster_chromaticity(const std::vector<std::int32_t>& label, int clusters, const std::vector<std::uint8_t>& rgb,
                          std::vector<Eigen::Vector3d>& chroma_of, std::vector<int>& chroma_n, std::vector<double>& spread) {
  chroma_of.assign(static_cast<std::size_t>(clusters), Eigen::Vector3d::Zero());
  chroma_n.assign(static_cast<std::size_t>(clusters), 0);
  spread.assign(static_cast<std::size_t>(clusters), 0.0);
  if (rgb.size() != 3 * label.size()) return;
  // The unlabelled pixels (most of a frame) are skipped 8 at a time (internal.hpp).
  const int n = static_cast<int>(label.size());
  for (int k = skip_unlabelled(label.data(), 0, n); k < n; k = skip_unlabelled(label.data(), k + 1, n)) {
    const std::int32_t l = label[k];
    const double sum = 1.0 * rgb[3 * k] + rgb[3 * k + 1] + rgb[3 * k + 2];
    if (l < 0 || sum < 30) continue;  // too dark for a chromaticity
    chroma_of[l] += Eigen::Vector3d(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]) / sum;
    ++chroma_n[l];
  }
  for (int l = 0; l < clusters; ++l)
    if (chroma_n[l] > 0) chroma_of[l] /= chroma_n[l];
  for (int k = skip_unlabelled(label.data(), 0, n); k < n; k = skip_unlabelled(label.data(), k + 1, n)) {
    const std::int32_t l = label[k];
    const double sum = 1.0 * rgb[3 * k] + rgb[3 * k + 1] + rgb[3 * k + 2];
    if (l < 0 || sum < 30) continue;
    spread[l] += (Eigen::Vector3d(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]) / sum - chroma_of[l]).squaredNorm();
  }
  for (int l = 0; l < clusters; ++l)
    if (chroma_n[l] > 0) spread[l] = std::sqrt(spread[l] / chroma_n[l]);
}

bool grid_patch_normal(int W, int H, const std::vector<Eigen::Vector3f>& pts, const std::vector<std::int32_t>& label,
                       int u, int v, std::int32_t l, Eigen::Vector3d& n) {
  return local_normal(Grid{W, H, &pts, &label}, u, v, l, n);
}

std::vector<int> join_occluded_parts(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                     const std::vector<std::int32_t>& label, int clusters,
                                     const std::vector<std::uint8_t>& rgb, const SegmenterConfig& c,
                                     std::vector<std::string>* reasons, const Plane* table) {
  std::vector<int> group(static_cast<std::size_t>(clusters));
  std::iota(group.begin(), group.end(), 0);
  if (clusters < 2 || W <= 0 || H <= 0) return group;
  const Grid g{W, H, &pts, &label};
  const bool colour = rgb.size() == 3 * pts.size();
  const double cos_normal = std::cos(kMaxNormalAngleDeg * M_PI / 180.0);
  const double slope = std::tan(kSlopeDeg * M_PI / 180.0);
  const double margin = c.cluster_tolerance_m;
  auto range = [&](int u, int v) { return static_cast<double>(g.at(u, v).norm()); };
  std::map<std::pair<int, int>, PairEvidence> evidence;
  // Each pixel's patch normal (of its own cluster's pixels), computed the first
  // time a walk needs it: the top test and the same-surface test of many walks
  // ask for the same inset pixels. 0 not known, 1 a normal, 2 none.
  std::vector<std::uint8_t> normal_state(pts.size(), 0);
  std::vector<Eigen::Vector3d> normal_of(pts.size());
  auto pixel_normal = [&](int u, int v, Eigen::Vector3d& n) {
    const std::size_t k = static_cast<std::size_t>(v) * W + u;
    if (normal_state[k] == 0) normal_state[k] = local_normal(g, u, v, g.lab(u, v), normal_of[k]) ? 1 : 2;
    if (normal_state[k] != 1) return false;
    n = normal_of[k];
    return true;
  };
  const int dirs[8][2] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}, {-1, 0}, {0, -1}, {-1, -1}, {1, -1}};
  // One walk from A's boundary pixel (u, v) along d; `hidden_range` is the
  // range the hidden surface has on a pixel's ray. Returns B's label (or -1)
  // and whether the ends are the same surface.
  std::vector<std::pair<int, double>> nearer;  // a walk's gap pixels with a point: (step, range)
  // The same surface on both ends of a line from A's (u, v) along d to B's hit pixel.
  auto same_surface = [&](int u, int v, const int* d, std::int32_t a, std::int32_t b, int hit_u, int hit_v) {
    Eigen::Vector3d na, nb;
    const int pu = u - kEdgeInset * d[0], pv = v - kEdgeInset * d[1];
    const int qu = hit_u + kEdgeInset * d[0], qv = hit_v + kEdgeInset * d[1];
    if (!g.valid(pu, pv) || g.lab(pu, pv) != a || !g.valid(qu, qv) || g.lab(qu, qv) != b) return false;
    if (!pixel_normal(pu, pv, na) || !pixel_normal(qu, qv, nb)) return false;
    const Eigen::Vector3d p = g.at(pu, pv).cast<double>(), q = g.at(qu, qv).cast<double>();
    const Eigen::Vector3d nm = (na + nb).normalized();
    const double len = (q - p).norm();
    const double tol = c.ransac_distance_m + slope * len;
    bool coplanar = na.dot(nb) >= cos_normal && std::abs(nm.dot(q - p)) <= tol;
    // Two ends parallel to the table (a top): their offset is their height
    // difference above it. The table is a plane of thousands of points; the
    // mean of two 7 x 7 patch normals is a few degrees off on real sensor
    // noise, which over a 0.1-0.2 m gap tilts the offset by 10-30 mm.
    if (!coplanar && table && na.dot(nb) >= cos_normal && parallel_to_table(na, nb, *table, cos_normal))
      coplanar = std::abs(table->distance(q) - table->distance(p)) <= c.ransac_distance_m;
    return coplanar || cocylindrical(p, na, q, nb, tol);
  };
  // The two walks from A's boundary pixel (u, v) along d: against A's range
  // (the hidden surface at range rp on every ray) and, where A is a top,
  // against the plane through p parallel to the table (`plane_range`), in ONE
  // pass over the line's pixels. They read the same pixels (the same point,
  // label and range at each step) and differ only in the hidden range each
  // compares with and where each stops; the pass goes on while either walks.
  // Each walk's gap pixels are the pass's first ones up to where it stopped
  // (both record every pixel with a point that stops neither), so one list
  // serves both. Exact: each walk sees the same pixels in the same order and
  // decides as when walked alone. Were two walks over the same pixels (the
  // range walk 4.6 M, the top-plane walk 4.0 M on test59).
  // `range_walk` / `plane_walk`: whether each walks (the caller has made each
  // one's first-pixel test). Each end: B's label (or -1) and its hit pixel.
  struct WalkEnd {
    std::int32_t b = -1;
    int hit_u = -1, hit_v = -1, hit_step = 0;
    std::size_t gap = 0;  // its gap pixels: the first `gap` of `nearer`
  };
  auto walks = [&](int u, int v, const int* d, std::int32_t a, double rp, bool range_walk, bool plane_walk,
                   const auto& plane_range, WalkEnd& er, WalkEnd& ep) {
    er = WalkEnd{}, ep = WalkEnd{};
    // Angle of one pixel step: the gap in metres on A's surface is about steps x rp x angle.
    const double step_rad =
        std::acos(std::clamp(static_cast<double>(g.at(u, v).normalized().dot(g.at(u - d[0], v - d[1]).normalized())), -1.0, 1.0));
    if (!(step_rad > 0)) return;
    const int max_steps = static_cast<int>(kMaxGapM / (rp * step_rad));
    nearer.clear();
    // The walk ends at the grid's edge: the steps to it bound the loop, so the
    // pixels inside need no bounds tests.
    int last = max_steps;
    if (d[0] > 0) last = std::min(last, W - 1 - u);
    if (d[0] < 0) last = std::min(last, u);
    if (d[1] > 0) last = std::min(last, H - 1 - v);
    if (d[1] < 0) last = std::min(last, v);
    bool on_r = range_walk, on_p = plane_walk;
    // One walk's step at a pixel with a point: whether it goes on.
    auto step = [&](WalkEnd& e, std::int32_t l, double rq, double rh, int x, int y, int s) {
      if (l >= 0 && l != a && rq > rh - margin) {
        e.hit_u = x, e.hit_v = y, e.hit_step = s;
        e.gap = nearer.size();
        return false;
      }
      // A surface as far as A's that is no cluster (a depth gap), or back on A
      // (a hole in A, not a gap between pieces): no hit.
      return !(rq > rh - margin) && l != a;
    };
    for (int s = 1; s <= last && (on_r || on_p); ++s) {
      const int x = u + s * d[0], y = v + s * d[1];
      if (!std::isfinite(g.at(x, y).x())) continue;  // shadow or hole: part of the gap
      const std::int32_t l = g.lab(x, y);
      const double rq = range(x, y);
      if (on_r) on_r = step(er, l, rq, rp, x, y, s);
      if (on_p) on_p = step(ep, l, rq, plane_range(x, y), x, y, s);
      if (on_r || on_p) nearer.emplace_back(s, rq);
    }
    auto finish = [&](WalkEnd& e) {
      if (e.hit_u < 0 || e.gap == 0) return;
      const std::int32_t b = g.lab(e.hit_u, e.hit_v);
      // The hit pixel must be inside B (its next pixel along d is B too), not B's edge grazing.
      if (!g.valid(e.hit_u + d[0], e.hit_v + d[1]) || g.lab(e.hit_u + d[0], e.hit_v + d[1]) != b) return;
      const double rb = range(e.hit_u, e.hit_v);
      // Every point in the gap is in front of the line from p to b (the hidden surface).
      for (std::size_t i = 0; i < e.gap; ++i) {
        const double t = static_cast<double>(nearer[i].first) / e.hit_step;
        if (nearer[i].second > (1 - t) * rp + t * rb - margin) return;
      }
      e.b = b;
    };
    if (range_walk) finish(er);
    if (plane_walk) finish(ep);
  };
  for (int v = 0; v < H; ++v)
    for (int u = skip_unlabelled(label.data() + static_cast<std::size_t>(v) * W, 0, W); u < W;
         u = skip_unlabelled(label.data() + static_cast<std::size_t>(v) * W, u + 1, W)) {
      const std::int32_t a = g.lab(u, v);
      if (a < 0) continue;
      // A pixel inside the grid whose 8 neighbours are all A's is no boundary
      // pixel along any direction (each direction's first test below skips it):
      // the eight labels tested at once, without the bounds tests. Exact: the
      // same pixels skipped, the same walks in the same order (the validity
      // test after it: both only skip the pixel).
      if (u > 0 && v > 0 && u + 1 < W && v + 1 < H) {
        const std::int32_t* up = label.data() + static_cast<std::size_t>(v - 1) * W + u;
        const std::int32_t* row = up + W;
        const std::int32_t* dn = row + W;
        if (((up[-1] == a) & (up[0] == a) & (up[1] == a) & (row[-1] == a) & (row[1] == a) & (dn[-1] == a) &
             (dn[0] == a) & (dn[1] == a)))
          continue;
      }
      if (!g.valid(u, v)) continue;
      for (const auto& d : dirs) {
        // A boundary pixel of A whose next pixel along d is an occluder or invalid.
        const int u1 = u + d[0], v1 = v + d[1];
        if (u1 < 0 || v1 < 0 || u1 >= W || v1 >= H || g.lab(u1, v1) == a) continue;
        if (!g.valid(u - d[0], v - d[1]) || g.lab(u - d[0], v - d[1]) != a) continue;  // A continues behind p
        const double rp = range(u, v);
        const bool next_valid = g.valid(u1, v1);
        const double r1 = next_valid ? range(u1, v1) : 0.0;
        // Each walk starts only where the next pixel is nearer than its hidden
        // surface (an occluder) or has no point: otherwise a depth gap or a neighbour.
        const bool range_walk = !(next_valid && r1 > rp - margin);
        // Where A is a top (its patch within the normal angle of the table),
        // the hidden surface is the plane through p parallel to the table.
        const double plane_dot = table ? table->normal.dot(g.at(u, v).cast<double>()) : 0.0;
        auto plane_range = [&](int x, int y) {
          const double along = table->normal.dot(g.at(x, y).cast<double>().normalized());
          const double t = plane_dot / along;  // the ray meets the plane at range t
          return std::abs(along) > 0.1 && t > 0 ? t : rp;  // grazing: A's range
        };
        const bool plane_start = table && !(next_valid && r1 > plane_range(u1, v1) - margin);
        // Whether A's end is a top: its inset patch's normal (asked only where
        // the answer is used: the plane walk starts, or the range walk found B).
        const int iu = u - kEdgeInset * d[0], iv = v - kEdgeInset * d[1];
        auto is_top = [&] {
          Eigen::Vector3d na_walk;
          return g.valid(iu, iv) && g.lab(iu, iv) == a && pixel_normal(iu, iv, na_walk) &&
                 std::abs(na_walk.dot(table->normal)) >= cos_normal;
        };
        const bool top = plane_start && is_top();
        if (!range_walk && !top) continue;  // neither walks: nothing found, nothing to count
        WalkEnd er, ep;
        walks(u, v, d, a, rp, range_walk, top, plane_range, er, ep);
        const std::int32_t b = er.b;
        const bool same = b >= 0 && same_surface(u, v, d, a, b, er.hit_u, er.hit_v);
        if (b >= 0) {
          PairEvidence& e = evidence[{std::min(a, b), std::max(a, b)}];
          ++e.lines;
          e.consistent += same ? 1 : 0;
        }
        if (!table) continue;
        // Not a top (a top whose plane walk does not start counts nothing more):
        // the range walk's line counts for the top-plane figures too.
        if (!top) {
          if (b >= 0 && (plane_start || !is_top())) {
            PairEvidence& e = evidence[{std::min(a, b), std::max(a, b)}];
            ++e.lines_top;
            e.consistent_top += same ? 1 : 0;
          }
          continue;
        }
        const std::int32_t bt = ep.b;
        if (bt >= 0) {
          // The same hit pixel as the range walk's: the same ends, the same answer.
          const bool same_top =
              ep.hit_u == er.hit_u && ep.hit_v == er.hit_v ? same : same_surface(u, v, d, a, bt, ep.hit_u, ep.hit_v);
          PairEvidence& e = evidence[{std::min(a, bt), std::max(a, bt)}];
          ++e.lines_top;
          e.consistent_top += same_top ? 1 : 0;
        }
      }
    }

  // Each cluster's pixels in scan order, built for the first pair that passes
  // the line counts (real clutter has hundreds of pairs; few pass).
  std::vector<Pixels> pixels_of;
  bool all_valid = true;  // every labelled pixel has a point (the clusters are of points)
  auto build_pixels = [&] {
    if (!pixels_of.empty()) return;
    pixels_of.resize(static_cast<std::size_t>(clusters));
    for (int v = 0; v < H; ++v) {
      const std::int32_t* row = label.data() + static_cast<std::size_t>(v) * W;
      for (int u = skip_unlabelled(row, 0, W); u < W; u = skip_unlabelled(row, u + 1, W)) {
        if (row[u] < 0) continue;
        if (g.valid(u, v)) pixels_of[row[u]].emplace_back(u, v);
        else all_valid = false;
      }
    }
  };
  // Each cluster's chromaticity (cluster_chromaticity's figures: the same sums in
  // the same grid order over its own pixels), computed for the clusters of the
  // pairs that pass the line counts only; two whole-grid passes did every
  // cluster's before (~6 M instructions on a real clutter frame).
  std::vector<Eigen::Vector3d> chroma_of(static_cast<std::size_t>(clusters), Eigen::Vector3d::Zero());
  std::vector<int> chroma_n(static_cast<std::size_t>(clusters), 0);
  std::vector<double> spread(static_cast<std::size_t>(clusters), 0.0);
  std::vector<char> chroma_known(static_cast<std::size_t>(clusters), 0);
  auto chroma = [&](int l) {
    if (!colour || chroma_known[l]) return;
    chroma_known[l] = 1;
    build_pixels();
    if (!all_valid) {  // a labelled pixel without a point: the whole-grid figures, as before
      cluster_chromaticity(label, clusters, rgb, chroma_of, chroma_n, spread);
      std::fill(chroma_known.begin(), chroma_known.end(), 1);
      return;
    }
    auto chromaticity = [&](const std::pair<int, int>& px, Eigen::Vector3d& x) {
      const std::size_t k = static_cast<std::size_t>(px.second) * W + px.first;
      const double sum = 1.0 * rgb[3 * k] + rgb[3 * k + 1] + rgb[3 * k + 2];
      if (sum < 30) return false;  // too dark for a chromaticity
      x = Eigen::Vector3d(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]) / sum;
      return true;
    };
    Eigen::Vector3d x;
    for (const auto& px : pixels_of[l])
      if (chromaticity(px, x)) chroma_of[l] += x, ++chroma_n[l];
    if (chroma_n[l] == 0) return;
    chroma_of[l] /= chroma_n[l];
    for (const auto& px : pixels_of[l])
      if (chromaticity(px, x)) spread[l] += (x - chroma_of[l]).squaredNorm();
    spread[l] = std::sqrt(spread[l] / chroma_n[l]);
  };
  std::function<int(int)> find = [&](int x) { return group[x] == x ? x : group[x] = find(group[x]); };
  Pixels joined_a, joined_b;
  for (const auto& [pair, e] : evidence) {
    const bool by_range = e.consistent >= kMinLines && e.consistent >= kMinConsistentFraction * e.lines;
    const bool by_top = e.consistent_top >= kMinLines && e.consistent_top >= kMinConsistentFraction * e.lines_top;
    if (!by_range && !by_top) continue;
    const int ca = pair.first, cb = pair.second;
    chroma(ca), chroma(cb);
    const double chroma_m = colour && chroma_n[ca] > 0 && chroma_n[cb] > 0 ? (chroma_of[ca] - chroma_of[cb]).norm() : 0.0;
    const double spread_m = std::max(spread[ca], spread[cb]);
    if (chroma_m > kChromaSpreads * spread_m && chroma_m > 0) continue;  // two colours: two objects
    const int ra = find(ca), rb = find(cb);
    if (ra == rb) continue;
    // Seen through: the groups as joined so far (a chain of joins must stay
    // one convex object too), each group's pixels in scan order: a group of one
    // cluster is its list as built; only a group of several is merged and sorted.
    build_pixels();
    auto pixels_of_group = [&](int root, Pixels& px) -> const Pixels& {
      int members = 0, only = -1;
      for (int i = 0; i < clusters; ++i)
        if (find(i) == root) ++members, only = i;
      if (members == 1) return pixels_of[only];
      px.clear();
      for (int i = 0; i < clusters; ++i)
        if (find(i) == root) px.insert(px.end(), pixels_of[i].begin(), pixels_of[i].end());
      std::sort(px.begin(), px.end(), [](const auto& x, const auto& y) { return std::tie(x.second, x.first) < std::tie(y.second, y.first); });
      return px;
    };
    const double limit = by_range ? kMaxSeenThroughFraction : kMaxSeenThroughFractionTopPlane;
    const double through = seen_through_fraction(g, pixels_of_group(ra, joined_a), pixels_of_group(rb, joined_b), margin, limit);
    if (through > limit) continue;  // two objects side by side
    group[std::max(ra, rb)] = std::min(ra, rb);
    if (reasons) {
      std::ostringstream why;
      why.precision(2);
      why << "pieces of one surface across an occluder (";
      if (by_range) why << e.consistent << " of " << e.lines << " lines";
      else why << e.consistent_top << " of " << e.lines_top << " lines against the top's plane";
      if (colour) why << ", chromaticity difference " << chroma_m << " vs spread " << spread_m;
      why << ", " << static_cast<int>(std::lround(100 * through)) << " % of lines between them seen through";
      why << "); ";
      (*reasons)[ca] += why.str();
    }
  }
  for (int i = 0; i < clusters; ++i) group[i] = find(i);
  return group;
}

}  // namespace vacgrasp::perception::detail
