// Clustering of an organized working grid's object points (segment.cc).
//
// The passes and their rules are segment()'s (docs/perception.md); this file
// runs them on a copy of the grid's index planes with a border of kPad pixels
// (-1), so that no neighbour lookup needs a bounds test or a division of the
// grid index into (u, v), and the pixel offsets of every window are computed
// once. Each pass is its own function (not inlined) so that a profile
// (valgrind --tool=callgrind) gives the cost of each pass; the stage functions
// run once per frame, so the calls cost nothing. Every test and every
// floating-point expression are those of the plain loops, and so is the order
// of every union; tests joined by AND, which have no side effects, are at places
// made cheapest or most selective first, lookups that do not change within a
// pass are made once (per-point flags, padded planes), a compare of a float
// with a double threshold is made in float against a threshold that decides
// identically (float_at_most), and a window is skipped whole only where a
// pre-test proves it cannot act (the table box, the closure's roots): the
// segments (and their roots) are the same bit for bit.
#include "organized_clusters.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <set>
#include <utility>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace vacgrasp::perception::detail {

namespace {

// The widest neighbourhood of any pass: normals 3 pixels out, the crease test's
// normals 3 beyond an edge, the window closure 3.
constexpr int kPad = 3;

// Sets `bytes` bytes at p to `value`, 16 at a time where SSE2 is there. Not
// memset: glibc's memset of a plane this size is `rep stosb`, which valgrind
// counts as one instruction per byte (callgrind is this code's yardstick); not
// std::vector's fill either, a scalar loop of a few instructions per element.
void fill_bytes(void* p, unsigned char value, std::size_t bytes) {
  unsigned char* b = static_cast<unsigned char*>(p);
  std::size_t x = 0;
#if defined(__SSE2__)
  const __m128i v = _mm_set1_epi8(static_cast<char>(value));
  for (; x + 16 <= bytes; x += 16) _mm_storeu_si128(reinterpret_cast<__m128i*>(b + x), v);
#endif
  for (; x < bytes; ++x) b[x] = value;
}

// A padded plane, every byte `byte` to begin with (fill_bytes; new[] leaves
// it uninitialised, where std::vector would fill it first).
template <class T>
class Plane {
 public:
  void assign_bytes(std::size_t n, unsigned char byte) {
    v_.reset(new T[n]);
    n_ = n;
    fill_bytes(v_.get(), byte, n * sizeof(T));
  }
  std::size_t size() const { return n_; }
  T* data() { return v_.get(); }
  const T* data() const { return v_.get(); }
  T& operator[](std::size_t i) { return v_[i]; }
  T operator[](std::size_t i) const { return v_[i]; }

 private:
  std::unique_ptr<T[]> v_;
  std::size_t n_ = 0;
};
using IndexPlane = Plane<std::int32_t>;  // assign_bytes(n, 0xFF): all -1 (two's complement)

// The grid's index planes, padded, and each object point's padded position.
struct PaddedGrid {
  int W = 0, H = 0, WP = 0;                 // grid size and padded row length
  const std::vector<Eigen::Vector3f>* pts = nullptr;
  const std::vector<std::uint32_t>* obj = nullptr;
  IndexPlane valid;                         // grid index of a finite point, else -1
  IndexPlane cand;                          // object-point index, else -1
  Plane<unsigned char> table;               // 1: a finite point that is not an object point (the table)
  Plane<unsigned char> near_table;          // 1: a table pixel within 3 pixels along u and v (7 x 7 box)
  std::vector<std::int32_t> pos;            // padded position of each object point
  bool objects_valid = true;                // every object point has its pixel in `valid` (finite x)
  const Eigen::Vector3f& point(std::int32_t i) const { return (*pts)[(*obj)[i]]; }
  std::int32_t offset(int du, int dv) const { return dv * WP + du; }
};

// out[x] = in[x - r * stride] | ... | in[x + r * stride] for x in [lo, hi)
// (bytes; 16 at a time where SSE2 is there): one axis of a box dilation.
void or_window(const unsigned char* in, unsigned char* out, std::size_t lo, std::size_t hi, std::size_t stride,
               int r) {
  std::size_t x = lo;
#if defined(__SSE2__)
  for (; x + 16 <= hi; x += 16) {
    __m128i acc = _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x));
    for (int s = 1; s <= r; ++s) {
      acc = _mm_or_si128(acc, _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x - s * stride)));
      acc = _mm_or_si128(acc, _mm_loadu_si128(reinterpret_cast<const __m128i*>(in + x + s * stride)));
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + x), acc);
  }
#endif
  for (; x < hi; ++x) {
    unsigned char acc = in[x];
    for (int s = 1; s <= r; ++s) acc |= in[x - s * stride] | in[x + s * stride];
    out[x] = acc;
  }
}

// One pass over the grid fills both padded planes.
[[gnu::noinline]] void build_padded(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                    const std::vector<std::uint32_t>& obj, const std::vector<std::int32_t>& candidate,
                                    PaddedGrid& g) {
  g.W = W;
  g.H = H;
  g.WP = W + 2 * kPad;
  g.pts = &pts;
  g.obj = &obj;
  const std::size_t n = static_cast<std::size_t>(g.WP) * (H + 2 * kPad);
  g.valid.assign_bytes(n, 0xFF);
  g.cand.assign_bytes(n, 0xFF);
  g.table.assign_bytes(n, 0);
  for (int v = 0; v < H; ++v) {
    const std::size_t row = static_cast<std::size_t>(v) * W;
    const std::size_t prow = static_cast<std::size_t>(v + kPad) * g.WP + kPad;
    for (int u = 0; u < W; ++u) {
      const std::size_t k = row + u;
      if (std::isfinite(pts[k].x())) {
        g.valid[prow + u] = static_cast<std::int32_t>(k);
        g.table[prow + u] = 1;
      }
    }
  }
  // The object points are the candidates (candidate[obj[i]] = i, -1 elsewhere)
  // and finite: scattered, they fill `cand` and clear their pixels of `table`.
  g.pos.resize(obj.size());
  for (std::size_t i = 0; i < obj.size(); ++i) {
    const int u = static_cast<int>(obj[i] % W), v = static_cast<int>(obj[i] / W);
    g.pos[i] = (v + kPad) * g.WP + u + kPad;
    g.cand[g.pos[i]] = candidate[obj[i]];
    g.table[g.pos[i]] = 0;
    g.objects_valid &= g.valid[g.pos[i]] >= 0;
  }
  // Whether a table pixel lies in the 7 x 7 box around a pixel: every window
  // the passes test for table pixels (the normals' 3 pixels along each axis,
  // the crease test's 3 along each of four directions) lies in that box, so a
  // point without one skips those tests whole (exact). Rows, then columns; the
  // padding (no table) is only read, never needed as output.
  Plane<unsigned char> rows;
  rows.assign_bytes(n, 0);
  const std::size_t wp = static_cast<std::size_t>(g.WP);
  or_window(g.table.data(), rows.data(), kPad * wp, n - kPad * wp, 1, kPad);
  g.near_table.assign_bytes(n, 0);
  or_window(rows.data(), g.near_table.data(), kPad * wp, n - kPad * wp, wp, kPad);
}

// The largest float f with double(f) <= t: for a float s, double(s) <= t iff
// s <= f (the conversion is monotonic), so a float compare replaces the
// double one exactly.
float float_at_most(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) > t) f = std::nextafter(f, -std::numeric_limits<float>::infinity());
  return f;
}

// The smallest float f with double(f) >= t: for a float s, double(s) < t iff s < f.
float float_at_least(double t) {
  float f = static_cast<float>(t);
  if (static_cast<double>(f) < t) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// The normal of one point p at padded position pp from image neighbours
// (central differences) among the points `at` returns (padded offset -> point
// or null), oriented to the camera. r1, r2, r3: the squared reach of a k-pixel
// baseline, k * k * tol2 (float_at_most, so the test is the double one's).
// Baseline of three pixels where the surface continues (less noise, and
// smooths the terraces of disparity quantisation), else fewer. p and the
// reaches are taken by value: copies the compiler knows no store can change
// (through a reference it reloads them after every store).
template <class At>
[[gnu::always_inline]] inline bool point_normal(const At at, const Eigen::Vector3f p, std::int32_t wp,
                                                const float r1, const float r2, const float r3, Eigen::Vector3f& n) {
  const float near2[4] = {0.f, r1, r2, r3};
  auto diff = [&](std::int32_t step, Eigen::Vector3f& d) {
    for (int k = 3; k >= 1; --k) {
      const Eigen::Vector3f* m = at(-k * step);
      if (!m || !((*m - p).squaredNorm() <= near2[k])) continue;
      const Eigen::Vector3f* q = at(k * step);
      if (q && (*q - p).squaredNorm() <= near2[k]) {
        d = *q - *m;
        return true;
      }
    }
    const Eigen::Vector3f* m = at(-step);
    const Eigen::Vector3f* q = at(step);
    if (q && (*q - p).squaredNorm() <= near2[1]) { d = *q - p; return true; }
    if (m && (*m - p).squaredNorm() <= near2[1]) { d = p - *m; return true; }
    return false;
  };
  Eigen::Vector3f dx, dy;
  if (!diff(1, dx) || !diff(wp, dy)) return false;
  Eigen::Vector3f m = dx.cross(dy);
  const float len = m.norm();
  if (len < 1e-12f) return false;
  m /= len;
  if (m.dot(p) > 0) m = -m;
  n = m;
  return true;
}

// One sweep over the object points: the normals among all finite points
// (`normals`) with the veil (mixed) pixels at depth edges (surface almost
// parallel to the ray), and, when `object_normals` is given, the normals among
// the object points only (the crease test's, see cluster_organized). A point
// whose window (3 pixels out along each axis) holds no table pixel sees the same
// points in both planes, so its object normal is the other one (segment()'s
// object points are finite, so `valid` holds their pixels and the object plane
// is `valid` without the table pixels; were one not, `object_plane` is built and
// looked up instead).
[[gnu::noinline]] void normals_and_veil(const PaddedGrid& g, double tol2, std::vector<Eigen::Vector3f>& normals,
                                        std::vector<unsigned char>& veil,
                                        std::vector<Eigen::Vector3f>* object_normals) {
  const float cos_veil = float_at_least(std::cos(84.0 * M_PI / 180.0));
  float near2[4] = {0.f, 0.f, 0.f, 0.f};
  for (int k = 1; k <= 3; ++k) near2[k] = float_at_most(static_cast<double>(static_cast<float>(k * k)) * tol2);
  const Eigen::Vector3f* pts = g.pts->data();
  const std::int32_t* valid = g.valid.data();
  const unsigned char* table = g.table.data();
  const unsigned char* near_table = g.near_table.data();
  const std::int32_t wp = g.WP;
  std::vector<std::int32_t> object_plane;
  if (object_normals && !g.objects_valid) {
    object_plane.assign(g.valid.size(), -1);
    for (std::size_t i = 0; i < g.obj->size(); ++i) object_plane[g.pos[i]] = static_cast<std::int32_t>((*g.obj)[i]);
  }
  for (std::size_t i = 0; i < g.obj->size(); ++i) {
    const std::int32_t pp = g.pos[i];
    const Eigen::Vector3f p = g.point(static_cast<std::int32_t>(i));  // a copy: see point_normal
    const std::int32_t* vrow = valid + pp;
    auto at_valid = [vrow, pts](std::int32_t off) -> const Eigen::Vector3f* {
      const std::int32_t k = vrow[off];
      return k >= 0 ? pts + k : nullptr;
    };
    Eigen::Vector3f n;
    if (point_normal(at_valid, p, wp, near2[1], near2[2], near2[3], n)) {
      normals[i] = n;
      if (std::abs(n.dot(p.normalized())) < cos_veil) veil[i] = 1;
    }
    if (!object_normals) continue;
    if (g.objects_valid) {
      // No table pixel in the 7 x 7 box, or (a box is coarse: most points
      // near an object's border have one) none among the twelve.
      const unsigned char* row = table + pp;
      if (!near_table[pp] || !(row[-3] | row[-2] | row[-1] | row[1] | row[2] | row[3] | row[-3 * wp] | row[-2 * wp] |
                               row[-wp] | row[wp] | row[2 * wp] | row[3 * wp])) {
        (*object_normals)[i] = normals[i];
        continue;
      }
      // The object plane: `valid` without the table pixels.
      auto at_object = [vrow, row, pts](std::int32_t off) -> const Eigen::Vector3f* {
        const std::int32_t k = vrow[off];
        return k >= 0 && !row[off] ? pts + k : nullptr;
      };
      if (point_normal(at_object, p, wp, near2[1], near2[2], near2[3], n)) (*object_normals)[i] = n;
    } else {
      const std::int32_t* orow = object_plane.data() + pp;
      auto at_object = [orow, pts](std::int32_t off) -> const Eigen::Vector3f* {
        const std::int32_t k = orow[off];
        return k >= 0 ? pts + k : nullptr;
      };
      if (point_normal(at_object, p, wp, near2[1], near2[2], near2[3], n)) (*object_normals)[i] = n;
    }
  }
}

// An image neighbour (at padded offset `off`) that is an object point, not veil,
// within the tolerance in 3-D; else -1.
inline std::int32_t neighbour(const PaddedGrid& g, const std::vector<unsigned char>& veil, float tol2,
                              std::int32_t i, std::int32_t off) {
  const std::int32_t j = g.cand[g.pos[i] + off];
  if (j < 0 || veil[j]) return -1;
  if ((g.point(i) - g.point(j)).squaredNorm() > tol2) return -1;
  return j;
}

const int kDirs[4][2] = {{1, 0}, {0, 1}, {1, 1}, {-1, 1}};

// Pass 1: crease pixels. A concave crease (normals converge) sharper than
// split_normal_angle_deg is the seam between two objects (a box standing on
// another, objects touching); a convex edge of one object (top face to side
// wall) is not a crease. Both ends of such an edge, dilated by one pixel, form a
// barrier that the union does not cross (one leaking edge would otherwise merge
// the objects again). The normals compared across an edge (i, j) are taken
// beyond each end (i - 2 dir, j + 2 dir): central differences blur a crease over
// the pixels next to it, so the normals of i and j themselves differ by only
// half the crease angle.
[[gnu::noinline]] void crease_barrier(const PaddedGrid& g, const std::vector<Eigen::Vector3f>& normals,
                                      const std::vector<unsigned char>& veil, const SegmenterConfig& config,
                                      double tol2, std::vector<unsigned char>& crease) {
  // Float thresholds that decide as the double ones (float_at_most/least).
  const float cos_split = float_at_least(std::cos(config.split_normal_angle_deg * M_PI / 180.0));
  const float tol2f = float_at_most(tol2);
  float near2[4] = {0.f, 0.f, 0.f, 0.f};
  for (int r = 1; r <= 3; ++r) near2[r] = float_at_most(static_cast<double>(r * r) * tol2);
  // Whether the normal window of object point k reaches, along the edge
  // direction `step`, a point that is not the object's (the table) within the
  // reach of the normals' differences (k pixels, k * tolerance). Only table
  // pixels are looked up and measured (the test is an OR: which pixel is
  // measured first changes nothing; nearest first, most often within reach).
  const std::vector<Eigen::Vector3f>& pts = *g.pts;
  const unsigned char* table = g.table.data();
  const std::int32_t* valid = g.valid.data();
  auto table_along = [&](std::int32_t k, std::int32_t step) {
    const std::int32_t pp = g.pos[k];
    const unsigned char* t = table + pp;
    const std::int32_t* vl = valid + pp;
    const Eigen::Vector3f& p = g.point(k);
    auto reaches = [&](std::int32_t x, float reach2) { return t[x] && (pts[vl[x]] - p).squaredNorm() <= reach2; };
    return reaches(-step, near2[1]) || reaches(step, near2[1]) || reaches(-2 * step, near2[2]) ||
           reaches(2 * step, near2[2]) || reaches(-3 * step, near2[3]) || reaches(3 * step, near2[3]);
  };
  // Per object point, computed once (normal_at asks for each point about
  // eight times per direction): bit d (0..3, kDirs) = it has a normal and its
  // window does not reach the table along direction d; bit 4 = it has a normal.
  // A point with no table pixel in its 7 x 7 box (near_table, which holds all
  // 24 pixels of the four directions) is usable in all four.
  const std::size_t n = g.obj->size();
  std::int32_t steps[4];
  for (int d = 0; d < 4; ++d) steps[d] = g.offset(kDirs[d][0], kDirs[d][1]);
  constexpr unsigned char kHasNormal = 1u << 4;
  std::vector<unsigned char> usable(n, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(normals[k].squaredNorm() > 0)) continue;
    unsigned char bits = kHasNormal;
    if (!g.near_table[g.pos[k]]) {
      bits |= 0xF;
    } else {
      // The box is coarse: most points near an object's border have no table
      // pixel along a given direction (the OR of its six table bytes zero).
      const unsigned char* t = table + g.pos[k];
      for (int d = 0; d < 4; ++d) {
        const std::int32_t s = steps[d];
        if (!(t[-s] | t[s] | t[-2 * s] | t[2 * s] | t[-3 * s] | t[3 * s]) ||
            !table_along(static_cast<std::int32_t>(k), s))
          bits |= static_cast<unsigned char>(1u << d);
      }
    }
    usable[k] = bits;
  }
  // The normal, or null where there is none to use (a usable normal is never
  // zero: bit d is set only with kHasNormal).
  auto normal_at = [&](std::int32_t padded, std::size_t fallback, int d) -> const Eigen::Vector3f* {
    const std::int32_t k = g.cand[padded];
    if (k >= 0 && (usable[k] >> d & 1u)) return &normals[k];
    if (usable[fallback] >> d & 1u) return &normals[fallback];
    return nullptr;
  };
  // A surface beyond an end: an object point with a normal there.
  auto surface_at = [&](std::int32_t padded) {
    const std::int32_t k = g.cand[padded];
    return k >= 0 && (usable[k] & kHasNormal);
  };
  // The conditions of a crease edge are pure and joined by AND, so they are
  // tested cheapest and most selective first: the normals beyond the ends
  // (looked up) differing by more than the split angle is rare on a surface;
  // the 3-D neighbour test and the surfaces beyond the ends follow.
  for (std::size_t i = 0; i < n; ++i) {
    if (veil[i]) continue;
    const std::int32_t ii = static_cast<std::int32_t>(i);
    for (int d = 0; d < 4; ++d) {
      const std::int32_t step = steps[d];
      // j = neighbour(g, veil, tol2, ii, step), its 3-D test below.
      const std::int32_t j = g.cand[g.pos[i] + step];
      if (j < 0 || veil[j]) continue;
      // Normals two pixels beyond each end, so neither window straddles the crease.
      const Eigen::Vector3f* npp = normal_at(g.pos[i] - 2 * step, i, d);
      if (!npp) continue;
      const Eigen::Vector3f* nqp = normal_at(g.pos[i] + 3 * step, static_cast<std::size_t>(j), d);
      if (!nqp || !(npp->dot(*nqp) < cos_split)) continue;
      const Eigen::Vector3f& np = *npp;
      const Eigen::Vector3f& nq = *nqp;
      if ((g.point(ii) - g.point(j)).squaredNorm() > tol2f) continue;
      // A seam lies between two surfaces: at least one of them must be seen
      // beyond its end. An object narrower than the window (a 2 cm stick at
      // 0.9 m is 3-4 working pixels across) has no point there on either side,
      // and the normals of i and j themselves (edge pixels: one-sided
      // differences, the table within reach) are no evidence of a crease; they
      // cut such an object across, the barrier spanning its whole width.
      if (!surface_at(g.pos[i] - 2 * step) && !surface_at(g.pos[i] + 3 * step)) continue;
      // The edge direction only where the normals differ (the last test).
      if ((np - nq).dot((g.point(ii) - g.point(j)).normalized()) < -0.35f) {
        crease[i] = 1;
        crease[j] = 1;
      }
    }
  }
  std::vector<unsigned char> grown = crease;
  for (std::size_t i = 0; i < n; ++i) {
    if (!crease[i]) continue;
    for (int dv = -1; dv <= 1; ++dv)
      for (int du = -1; du <= 1; ++du) {
        const std::int32_t j = neighbour(g, veil, tol2f, static_cast<std::int32_t>(i), g.offset(du, dv));
        if (j >= 0) grown[j] = 1;
      }
  }
  crease.swap(grown);
}

// Pass 2: union of neighbours within the tolerance, barrier excluded. The root
// of point i's set is kept across its four edges (after a union it is the
// smaller root, unite()'s rule), and an edge whose ends are in one set already
// is skipped before its 3-D test: unite() would do nothing there (most edges
// inside a surface: the row above has joined both ends). Roots are the smallest
// index of their set whatever the order of unions, so the sets are unite()'s.
[[gnu::noinline]] void union_neighbours(const PaddedGrid& g, const std::vector<unsigned char>& veil,
                                        const std::vector<unsigned char>& crease, float tol2, DisjointSets& sets) {
  std::int32_t steps[4];
  for (int d = 0; d < 4; ++d) steps[d] = g.offset(kDirs[d][0], kDirs[d][1]);
  std::int32_t* parent = sets.parent.data();
  for (std::size_t i = 0; i < g.obj->size(); ++i) {
    if (veil[i] || crease[i]) continue;
    const std::int32_t ii = static_cast<std::int32_t>(i);
    const std::int32_t* cand = g.cand.data() + g.pos[i];
    std::int32_t ri = -1;  // find(ii), taken at the first edge that needs it
    for (const std::int32_t step : steps) {
      // neighbour()'s tests, the barrier test (no arithmetic) before the 3-D one.
      const std::int32_t j = cand[step];
      if (j < 0 || veil[j] || crease[j]) continue;
      const std::int32_t rj = sets.find(j);
      if (ri < 0) ri = sets.find(ii);
      if (rj == ri) continue;
      if ((g.point(ii) - g.point(j)).squaredNorm() > tol2) continue;
      parent[std::max(ri, rj)] = std::min(ri, rj);
      ri = std::min(ri, rj);
    }
  }
}

// Segments a seam separated: pairs of roots seen around the same barrier pixel,
// kept when the seam is long (a few crease pixels are noise or the inside of a
// concave object, a cup, not two objects). Also each point's first root, and
// those padded (`root_plane`, -1: no object point, or one without a first root).
// The sets do not change here, so the first roots are taken first and the
// window's root is looked up (a pixel with one is exactly an object point that
// is not veil or barrier: neighbour()'s tests but the 3-D one); a root already
// seen around the pixel skips its 3-D test (it adds nothing). The pixel counts
// per pair are sorted pairs counted in runs, the order of the map they replace.
[[gnu::noinline]] std::set<std::pair<std::int32_t, std::int32_t>> seam_pairs(
    const PaddedGrid& g, const std::vector<unsigned char>& veil, const std::vector<unsigned char>& crease, float tol2,
    DisjointSets& sets, std::vector<std::int32_t>& first_root, IndexPlane& root_plane) {
  const std::size_t n = g.obj->size();
  first_root.assign(n, -1);
  std::vector<int> first_size(n, 0);
  for (std::size_t i = 0; i < n; ++i)
    if (!veil[i] && !crease[i]) ++first_size[first_root[i] = sets.find(static_cast<std::int32_t>(i))];
  root_plane.assign_bytes(g.cand.size(), 0xFF);
  for (std::size_t i = 0; i < n; ++i) root_plane[g.pos[i]] = first_root[i];
  std::vector<std::pair<std::int32_t, std::int32_t>> seam;  // one per pair and barrier pixel
  const std::int32_t wp = g.WP;
  std::int32_t window[25];
  for (int dv = -2, w = 0; dv <= 2; ++dv)
    for (int du = -2; du <= 2; ++du) window[w++] = g.offset(du, dv);
  for (std::size_t i = 0; i < n; ++i) {
    if (!crease[i]) continue;
    std::int32_t roots[25];
    int nroots = 0;
    const Eigen::Vector3f& p = g.point(static_cast<std::int32_t>(i));
    const std::int32_t* cand = g.cand.data() + g.pos[i];
    const std::int32_t* rp = root_plane.data() + g.pos[i];
    // Bit w: window pixel w (the window's order, row by row) has a first root;
    // five rows of five, four at a time where SSE2 is there. Fewer than two
    // such pixels make no pair (exact); the others are visited in order.
    std::uint32_t mask = 0;
    for (int dv = -2; dv <= 2; ++dv) {
      const std::int32_t* row = rp + dv * wp - 2;
#if defined(__SSE2__)
      const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(row));
      std::uint32_t m =
          static_cast<std::uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(_mm_cmpgt_epi32(x, _mm_set1_epi32(-1)))));
#else
      std::uint32_t m = 0;
      for (int c = 0; c < 4; ++c) m |= static_cast<std::uint32_t>(row[c] >= 0) << c;
#endif
      m |= static_cast<std::uint32_t>(row[4] >= 0) << 4;
      mask |= m << (5 * (dv + 2));
    }
    if (!(mask & (mask - 1))) continue;
    for (; mask; mask &= mask - 1) {
      const std::int32_t off = window[__builtin_ctz(mask)];
      const std::int32_t r = rp[off];
      int a = 0;
      while (a < nroots && roots[a] != r) ++a;
      if (a < nroots) continue;  // seen: adds nothing
      if ((p - g.point(cand[off])).squaredNorm() > tol2) continue;
      roots[nroots++] = r;
    }
    for (int a = 0; a < nroots; ++a)
      for (int b = a + 1; b < nroots; ++b) seam.emplace_back(std::min(roots[a], roots[b]), std::max(roots[a], roots[b]));
  }
  std::sort(seam.begin(), seam.end());
  std::set<std::pair<std::int32_t, std::int32_t>> split_pairs;
  for (std::size_t a = 0; a < seam.size();) {
    std::size_t b = a + 1;
    while (b < seam.size() && seam[b] == seam[a]) ++b;
    const int count = static_cast<int>(b - a);
    const auto& pair = seam[a];
    const int smaller = std::min(first_size[pair.first], first_size[pair.second]);
    if (count >= 8 && count * count >= smaller) split_pairs.insert(split_pairs.end(), pair);
    a = b;
  }
  return split_pairs;
}

// Pass 3: barrier pixels join ONE neighbouring cluster each (nearest in 3-D),
// growing a few rings so the seam is not lost, without merging clusters;
// isolated seam pixels are dropped (veil).
[[gnu::noinline]] void absorb_barrier(const PaddedGrid& g, std::vector<unsigned char>& veil,
                                      std::vector<unsigned char>& crease, float tol2, DisjointSets& sets) {
  const std::size_t n = g.obj->size();
  // The barrier pixels in increasing order (each ring visits only those left,
  // in the order of the plain scan over every point), and, padded, whether a
  // pixel is an object point neither veil nor barrier (`joinable`: neighbour()'s
  // tests but the 3-D one, and not crease), kept as the rings clear the barrier.
  // Most barrier pixels have none around them (the inside of a seam): eight
  // bytes tell, before the window's loop (exact: it would find nothing).
  std::vector<std::int32_t> barrier;
  Plane<unsigned char> joinable;
  joinable.assign_bytes(g.cand.size(), 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (crease[i])
      barrier.push_back(static_cast<std::int32_t>(i));
    else if (!veil[i])
      joinable[g.pos[i]] = 1;
  }
  const std::int32_t wp = g.WP;
  std::int32_t window[9];
  for (int dv = -1, w = 0; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du) window[w++] = g.offset(du, dv);
  std::vector<std::pair<std::int32_t, std::int32_t>> joins;
  for (int ring = 0; ring < 4; ++ring) {
    joins.clear();
    for (const std::int32_t i : barrier) {
      const unsigned char* jp = joinable.data() + g.pos[i];
      if (!(jp[-wp - 1] | jp[-wp] | jp[-wp + 1] | jp[-1] | jp[1] | jp[wp - 1] | jp[wp] | jp[wp + 1])) continue;
      const Eigen::Vector3f& p = g.point(i);
      const std::int32_t* cand = g.cand.data() + g.pos[i];
      float best = 1e30f;
      std::int32_t best_j = -1;
      for (const std::int32_t off : window) {
        // neighbour()'s tests (the centre is barrier: skipped), its squared
        // distance computed once for the test and the nearest.
        if (!jp[off]) continue;
        const std::int32_t j = cand[off];
        const float d2 = (p - g.point(j)).squaredNorm();
        if (d2 > tol2) continue;
        if (d2 < best) { best = d2; best_j = j; }
      }
      if (best_j >= 0) joins.emplace_back(i, best_j);
    }
    if (joins.empty()) break;
    for (const auto& [i, j] : joins) {
      sets.parent[i] = sets.find(j);
      crease[i] = 0;
      joinable[g.pos[i]] = 1;  // not veil: a barrier pixel never is
    }
    barrier.erase(std::remove_if(barrier.begin(), barrier.end(), [&](std::int32_t i) { return !crease[i]; }),
                  barrier.end());
  }
  for (const std::int32_t i : barrier) veil[i] = 1;
}

// Whether the window of window_closure (rows 0..3 below a point, columns -3..3;
// on row 0 only columns 2, 3, on row 1 only |column| >= 2) holds a first root
// other than `own` (>= 0, not own): the only pixels its loop can unite with. A
// point inside one first segment (almost every point) is skipped by this test
// alone, four rows of seven roots compared at once; it is exact (a point it
// keeps runs the plain loop).
inline bool other_root_in_window(const std::int32_t* roots, std::int32_t wp, std::int32_t own) {
#if defined(__SSE2__)
  const __m128i r = _mm_set1_epi32(own);
  const __m128i none = _mm_set1_epi32(-1);
  auto other = [&](const std::int32_t* at) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(at));
    return _mm_andnot_si128(_mm_cmpeq_epi32(x, r), _mm_cmpgt_epi32(x, none));
  };
  const __m128i right = _mm_set_epi32(-1, -1, 0, 0);  // columns 2, 3 of [0, 3]
  const __m128i left = _mm_set_epi32(0, 0, -1, -1);   // columns -3, -2 of [-3, 0]
  __m128i any = _mm_and_si128(other(roots), right);
  any = _mm_or_si128(any, _mm_and_si128(other(roots + wp), right));
  any = _mm_or_si128(any, _mm_and_si128(other(roots + wp - 3), left));
  for (int dv = 2; dv <= 3; ++dv) {
    any = _mm_or_si128(any, other(roots + dv * wp - 3));
    any = _mm_or_si128(any, other(roots + dv * wp));
  }
  return _mm_movemask_epi8(any) != 0;
#else
  auto other = [&](std::int32_t x) { return x >= 0 && x != own; };
  if (other(roots[2]) || other(roots[3]) || other(roots[wp - 3]) || other(roots[wp - 2]) || other(roots[wp + 2]) ||
      other(roots[wp + 3]))
    return true;
  for (int dv = 2; dv <= 3; ++dv)
    for (int du = -3; du <= 3; ++du)
      if (other(roots[dv * wp + du])) return true;
  return false;
#endif
}

// Pass 4: true Euclidean closure. Image neighbours miss points that are close in
// 3-D but a few pixels apart (a cup's rim across the dropped grazing-angle
// pixels); segments within the tolerance inside a small window join, unless a
// seam separated them. Seam pixels (no first root) never bridge, so a point
// without one is skipped whole; the tests that cannot unite anything (cheap
// ones) come first. The unions, and their order, are the plain loop's.
[[gnu::noinline]] void window_closure(const PaddedGrid& g, const std::vector<unsigned char>& veil,
                                      const std::vector<std::int32_t>& first_root,
                                      const IndexPlane& root_plane,
                                      const std::set<std::pair<std::int32_t, std::int32_t>>& split_pairs, float tol2,
                                      DisjointSets& sets) {
  const int R = 3;
  std::vector<std::int32_t> window;
  for (int dv = 0; dv <= R; ++dv)
    for (int du = -R; du <= R; ++du) {
      if (dv == 0 && du <= 0) continue;
      if (std::abs(du) <= 1 && dv <= 1) continue;  // immediate neighbours: done by the union
      window.push_back(g.offset(du, dv));
    }
  // Each pixel's first root, padded (seam_pairs; -1: no object point, or one
  // without a first root): a point without one is veil or was barrier when the
  // roots were taken, and every point veiled since was barrier then, so this one
  // lookup is the plain loop's tests of `cand`, `veil` and `first_root`.
  for (std::size_t i = 0; i < g.obj->size(); ++i) {
    if (veil[i]) continue;
    const std::int32_t ri0 = first_root[i];
    if (ri0 < 0) continue;
    const std::int32_t ii = static_cast<std::int32_t>(i);
    const Eigen::Vector3f& p = g.point(ii);
    const std::int32_t* roots = root_plane.data() + g.pos[i];
    if (!other_root_in_window(roots, g.WP, ri0)) continue;
    for (const std::int32_t off : window) {
      const std::int32_t rj0 = roots[off];
      if (rj0 < 0 || rj0 == ri0) continue;  // one first segment: in one set already
      const std::int32_t j = g.cand[g.pos[i] + off];
      if ((p - g.point(j)).squaredNorm() > tol2) continue;
      if (sets.find(ii) == sets.find(j)) continue;
      if (split_pairs.count({std::min(ri0, rj0), std::max(ri0, rj0)})) continue;
      sets.unite(ii, j);
    }
  }
}

// Fragments a seam cut off (smaller than cluster_min_points) go back to the
// largest neighbouring segment instead of being lost as noise.
[[gnu::noinline]] void absorb_fragments(const PaddedGrid& g, const std::vector<unsigned char>& veil,
                                        const SegmenterConfig& config, float tol2, DisjointSets& sets) {
  const std::size_t n = g.obj->size();
  // Each point's root, taken once (the sets do not change until the end).
  std::vector<int> size(n, 0);
  std::vector<std::int32_t> root(n, -1);
  for (std::size_t i = 0; i < n; ++i)
    if (!veil[i]) ++size[root[i] = sets.find(static_cast<std::int32_t>(i))];
  std::vector<std::int32_t> target(n, -1);
  std::vector<int> target_size(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (veil[i]) continue;
    const std::int32_t ri = root[i];
    if (size[ri] >= config.cluster_min_points) continue;
    // neighbour()'s tests, its 3-D one last: the conditions are pure and
    // joined by AND, and most neighbours of a fragment's point are in its own
    // segment (root[j] is -1 for a veil point).
    const Eigen::Vector3f& p = g.point(static_cast<std::int32_t>(i));
    const std::int32_t* cand = g.cand.data() + g.pos[i];
    for (int dv = -2; dv <= 2; ++dv)
      for (int du = -2; du <= 2; ++du) {
        const std::int32_t j = cand[g.offset(du, dv)];
        if (j < 0) continue;
        const std::int32_t rj = root[j];
        if (rj < 0 || rj == ri || size[rj] < config.cluster_min_points || !(size[rj] > target_size[ri])) continue;
        if ((p - g.point(j)).squaredNorm() > tol2) continue;
        target[ri] = rj;
        target_size[ri] = size[rj];
      }
  }
  for (std::size_t r = 0; r < n; ++r)
    if (target[r] >= 0) sets.parent[r] = sets.find(target[r]);
}

}  // namespace

void cluster_organized(int W, int H, const std::vector<Eigen::Vector3f>& pts, const std::vector<std::uint32_t>& obj,
                       const std::vector<std::int32_t>& candidate, const SegmenterConfig& config, DisjointSets& sets,
                       std::vector<unsigned char>& veil) {
  const double tol2 = config.cluster_tolerance_m * config.cluster_tolerance_m;
  // The 3-D neighbour tests compare a float squared distance with tol2: in
  // float, exactly as in double (float_at_most).
  const float tol2f = float_at_most(tol2);
  PaddedGrid g;
  build_padded(W, H, pts, obj, candidate, g);
  std::vector<Eigen::Vector3f> normals(obj.size(), Eigen::Vector3f::Zero());
  // The crease test compares object surfaces, so its normals come from object
  // points only (one-sided differences where the object ends). A window that
  // reaches the table measures the corner between object and table, concave
  // for everything standing on it; on a narrow object (a 2 cm batten, its side
  // face 2-3 working pixels high) that corner tilts the normals across the
  // whole face and cuts the object across. One-sided object normals still
  // exist where a seam meets the table, so the seam keeps its ends.
  std::vector<Eigen::Vector3f> object_normals;
  if (config.split_touching) object_normals.assign(obj.size(), Eigen::Vector3f::Zero());
  normals_and_veil(g, tol2, normals, veil, config.split_touching ? &object_normals : nullptr);
  std::vector<unsigned char> crease(obj.size(), 0);
  if (config.split_touching) crease_barrier(g, object_normals, veil, config, tol2, crease);
  union_neighbours(g, veil, crease, tol2f, sets);
  std::vector<std::int32_t> first_root;
  IndexPlane root_plane;
  const auto split_pairs = seam_pairs(g, veil, crease, tol2f, sets, first_root, root_plane);
  absorb_barrier(g, veil, crease, tol2f, sets);
  window_closure(g, veil, first_root, root_plane, split_pairs, tol2f, sets);
  if (config.split_touching) absorb_fragments(g, veil, config, tol2f, sets);
}

}  // namespace vacgrasp::perception::detail
