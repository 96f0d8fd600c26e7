// Segmentation (MODEL.md 2.1-2.4): crop, down-sample, table plane, clusters.
//
// Two working sets feed one plane / cluster stage:
//  - organized clouds: a sub-grid of the depth image with a pixel step chosen
//    so the point spacing at the median depth is about leaf_size_m. This is the
//    voxel grid's job (uniform density, bounded work) without hashing every
//    point, and it keeps the image neighbourhood for clustering.
//  - unorganized clouds: a hashed voxel grid (centroid per voxel).
// See docs/perception.md for the design and why not PCL here.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <limits>
#include <numeric>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <type_traits>
#include <unordered_map>

#include <emmintrin.h>
#include <xmmintrin.h>

#include "band_join.hpp"
#include "internal.hpp"
#include "organized_clusters.hpp"
#include "vacgrasp/perception/regrid.hpp"
#include "vacgrasp/perception/worker_pool.hpp"

namespace vacgrasp::perception {

using detail::finite3;

const char* to_string(MassSource source) {
  switch (source) {
    case MassSource::kSolidFillRate: return "solid_fill_rate";
    case MassSource::kHollowWall: return "hollow_wall";
    case MassSource::kGiven: return "given";
  }
  return "unknown";
}

namespace detail {

double median_abs_depth(const CloudView& cloud, std::size_t max_samples) {
  std::vector<float> z;
  const std::size_t n = cloud.size();
  if (n == 0 || cloud.xyz == nullptr) return 0.0;
  const std::size_t step = std::max<std::size_t>(1, n / max_samples);
  for (std::size_t i = 0; i < n; i += step) {
    const float* p = cloud.xyz + 3 * i;
    if (finite3(p)) z.push_back(std::abs(p[2]));
  }
  if (z.empty()) return 0.0;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

std::vector<unsigned char> on_grid_border(const std::vector<std::uint32_t>& ascending_cells, int width, int height) {
  std::vector<unsigned char> border(ascending_cells.size(), 0);
  if (width <= 0 || height <= 0) return border;
  const std::size_t w = static_cast<std::size_t>(width);
  std::size_t row_start = 0;
  int v = 0;
  for (std::size_t i = 0; i < ascending_cells.size(); ++i) {
    const std::size_t k = ascending_cells[i];
    while (k >= row_start + w) {
      row_start += w;
      ++v;
    }
    const int u = static_cast<int>(k - row_start);
    border[i] = u == 0 || v == 0 || u == width - 1 || v == height - 1;
  }
  return border;
}

}  // namespace detail

namespace {

// The working set after crop and down-sampling.
struct WorkSet {
  std::vector<Eigen::Vector3f> pts;      // NaN when invalid (organized) / always valid (unorganized)
  // Input index of each working point (organized; every cell written by
  // build_organized, so a raw buffer: a vector's zero fill is not needed).
  std::unique_ptr<std::uint32_t[]> source;
  std::vector<std::int32_t> voxel_of_input;  // unorganized: working point of each input point, -1 none
  int grid_w = 0, grid_h = 0;            // organized sub-grid size, 0 for unorganized
  int step = 1;                          // organized pixel step
  double area_per_point_scale = 0.0;     // organized: step^2 / (fx fy); unorganized: leaf^2
  std::size_t valid = 0;
  // Organized: the `valid` valid points' grid indices, ascending, and their
  // coordinates as three columns (the table passes' input), gathered by
  // build_organized's one pass; unorganized: empty (every point is valid).
  std::unique_ptr<std::uint32_t[]> valid_idx;
  // (Raw buffers of room for every cell plus padding: a std::vector's
  // value-initialising fill of 3 x 4 bytes per cell is not needed.)
  std::unique_ptr<float[]> valid_x, valid_y, valid_z;
  bool organized() const { return grid_w > 0; }
};

// The workspace crop box, tested on the float coordinates. For a float x and a
// double bound b, x >= b exactly when x >= lo, the least float not below b, and
// x <= b exactly when x <= hi, the greatest float not above b: the same test as
// the double comparisons, without converting every coordinate. The finiteness
// test comes with it: a NaN fails every comparison, and a bound of -inf (+inf)
// is replaced by the lowest (greatest) finite float, which every finite
// coordinate passes and an infinite one fails, as finite3() && inside did.
class CropBox {
 public:
  explicit CropBox(const SegmenterConfig& c) {
    constexpr float kInf = std::numeric_limits<float>::infinity(), kMax = std::numeric_limits<float>::max();
    for (int a = 0; a < 3; ++a) {
      const double bl = c.crop_min_m[a], bh = c.crop_max_m[a];
      float l = static_cast<float>(bl), h = static_cast<float>(bh);  // within one ulp of the bound
      if (static_cast<double>(l) < bl) l = std::nextafter(l, kInf);
      if (static_cast<double>(h) > bh) h = std::nextafter(h, -kInf);
      lo_[a] = l == -kInf ? -kMax : l, hi_[a] = h == kInf ? kMax : h;
    }
  }
  // finite3(p) && p inside the box (the double comparisons).
  bool accepts(const float* p) const {
    return p[0] >= lo_[0] && p[0] <= hi_[0] && p[1] >= lo_[1] && p[1] <= hi_[1] && p[2] >= lo_[2] && p[2] <= hi_[2];
  }

 private:
  float lo_[3], hi_[3];
};

// Focal length in pixels: from the intrinsics, else from the data (z / spacing
// of horizontal neighbours, median), else the Kinect value.
double focal_px(const CloudView& cloud) {
  if (cloud.intrinsics.valid()) return cloud.intrinsics.fx;
  std::vector<double> f;
  const std::size_t n = cloud.size();
  const std::size_t step = std::max<std::size_t>(1, n / 4000);
  for (std::size_t i = 0; i + 1 < n; i += step) {
    if ((i + 1) % cloud.width == 0) continue;
    const float* p = cloud.xyz + 3 * i;
    const float* q = p + 3;
    if (!finite3(p) || !finite3(q)) continue;
    const double dx = std::abs(q[0] - p[0]);
    if (dx < 1e-6 || std::abs(q[2] - p[2]) > 0.01 * std::abs(p[2])) continue;
    f.push_back(std::abs(p[2]) / dx);
  }
  if (f.size() < 20) return 525.0;
  std::nth_element(f.begin(), f.begin() + f.size() / 2, f.end());
  return f[f.size() / 2];
}

WorkSet build_organized(const CloudView& cloud, const SegmenterConfig& c, double median_z) {
  WorkSet ws;
  const double fx = focal_px(cloud);
  const double fy = cloud.intrinsics.valid() ? cloud.intrinsics.fy : fx;
  int step = 1;
  if (median_z > 0) step = std::max(1, static_cast<int>(std::floor(c.leaf_size_m * fx / median_z)));
  // Bounded work: never more than max_input_points working points.
  while (static_cast<double>(cloud.size()) / (static_cast<double>(step) * step) >
         static_cast<double>(c.max_input_points))
    ++step;
  ws.step = step;
  ws.grid_w = static_cast<int>((cloud.width + step - 1) / step);
  ws.grid_h = static_cast<int>((cloud.height + step - 1) / step);
  ws.area_per_point_scale = static_cast<double>(step) * step / (fx * fy);
  const std::size_t n = static_cast<std::size_t>(ws.grid_w) * ws.grid_h;
  // One pass writes every cell (so no fill first): the point or NaN, its source
  // pixel, and for a valid point its index and its coordinates' columns (room
  // for every cell, cut to the valid ones after).
  ws.pts.resize(n);
  ws.source.reset(new std::uint32_t[n]);
  ws.valid_idx.reset(new std::uint32_t[n]);
  ws.valid_x.reset(new float[n + 3]), ws.valid_y.reset(new float[n + 3]), ws.valid_z.reset(new float[n + 3]);
  const CropBox crop(c);
  const Eigen::Vector3f none = Eigen::Vector3f::Constant(std::numeric_limits<float>::quiet_NaN());
  std::size_t valid = 0;
  for (int v = 0; v < ws.grid_h; ++v) {
    const std::size_t row_src = static_cast<std::size_t>(v) * step * cloud.width;
    const std::size_t row_k = static_cast<std::size_t>(v) * ws.grid_w;
    for (int u = 0; u < ws.grid_w; ++u) {
      const std::size_t src = row_src + static_cast<std::size_t>(u) * step;
      const std::size_t k = row_k + u;
      ws.source[k] = static_cast<std::uint32_t>(src);
      const float* p = cloud.xyz + 3 * src;
      if (crop.accepts(p)) {
        ws.pts[k] = Eigen::Vector3f(p[0], p[1], p[2]);
        ws.valid_idx[valid] = static_cast<std::uint32_t>(k);
        ws.valid_x[valid] = p[0], ws.valid_y[valid] = p[1], ws.valid_z[valid] = p[2];
        ++valid;
      } else {
        ws.pts[k] = none;
      }
    }
  }
  ws.valid = valid;
  return ws;
}

struct VoxelKeyHash {
  std::size_t operator()(std::uint64_t k) const { return static_cast<std::size_t>(k * 0x9E3779B97F4A7C15ull); }
};

WorkSet build_voxels(const CloudView& cloud, const SegmenterConfig& c) {
  WorkSet ws;
  ws.area_per_point_scale = c.leaf_size_m * c.leaf_size_m;
  const std::size_t n = cloud.size();
  // Bounded work: a stride over the input when it is larger than max_input_points.
  const std::size_t stride = std::max<std::size_t>(1, (n + c.max_input_points - 1) / c.max_input_points);
  ws.voxel_of_input.assign(n, -1);
  std::unordered_map<std::uint64_t, std::int32_t, VoxelKeyHash> voxels;
  voxels.reserve(n / stride / 4 + 16);
  std::vector<Eigen::Vector3d> sums;
  std::vector<int> counts;
  const double inv = 1.0 / c.leaf_size_m;
  const CropBox crop(c);
  for (std::size_t i = 0; i < n; i += stride) {
    const float* p = cloud.xyz + 3 * i;
    if (!crop.accepts(p)) continue;
    const auto ix = static_cast<std::int64_t>(std::floor((p[0] - c.crop_min_m.x()) * inv));
    const auto iy = static_cast<std::int64_t>(std::floor((p[1] - c.crop_min_m.y()) * inv));
    const auto iz = static_cast<std::int64_t>(std::floor((p[2] - c.crop_min_m.z()) * inv));
    const std::uint64_t key = (static_cast<std::uint64_t>(ix) & 0x1FFFFF) |
                              ((static_cast<std::uint64_t>(iy) & 0x1FFFFF) << 21) |
                              ((static_cast<std::uint64_t>(iz) & 0x1FFFFF) << 42);
    auto [it, inserted] = voxels.try_emplace(key, static_cast<std::int32_t>(sums.size()));
    if (inserted) {
      sums.emplace_back(Eigen::Vector3d::Zero());
      counts.push_back(0);
    }
    sums[it->second] += Eigen::Vector3d(p[0], p[1], p[2]);
    ++counts[it->second];
    ws.voxel_of_input[i] = it->second;
    ++ws.valid;
  }
  ws.pts.resize(sums.size());
  for (std::size_t k = 0; k < sums.size(); ++k) ws.pts[k] = (sums[k] / counts[k]).cast<float>();
  return ws;
}

struct PlaneCandidate {
  Plane plane;
  double area_m2 = 0;
  std::size_t inliers = 0;  // working points in its band (not claimed by a larger candidate)
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  // of those inliers, CCS
};

// Working points as three contiguous float columns (structure of arrays), for
// the table passes: each reads every point once per plane, 4 points at a time
// (Eigen's fixed-size packets), with no index list to follow. The columns are
// padded with zeros to a multiple of 4; a pass masks the padding out.
class Columns {
 public:
  Columns(const WorkSet& ws, const std::vector<std::uint32_t>& idx) : n_(idx.size()) {
    allocate(padded(n_));
    for (std::size_t i = 0; i < n_; ++i) {
      const Eigen::Vector3f& p = ws.pts[idx[i]];
      x_[i] = p.x(), y_[i] = p.y(), z_[i] = p.z();
    }
    clear_padding();
  }
  // Takes the n points of the given buffers (room for padded(n) each).
  Columns(std::unique_ptr<float[]> x, std::unique_ptr<float[]> y, std::unique_ptr<float[]> z, std::size_t n)
      : n_(n), x_(std::move(x)), y_(std::move(y)), z_(std::move(z)) {
    clear_padding();
  }
  Columns(const Columns& o) : n_(o.n_) {
    allocate(padded(n_));
    std::copy(o.x_.get(), o.x_.get() + padded(n_), x_.get());
    std::copy(o.y_.get(), o.y_.get() + padded(n_), y_.get());
    std::copy(o.z_.get(), o.z_.get() + padded(n_), z_.get());
  }
  Columns& operator=(const Columns&) = delete;
  std::size_t size() const { return n_; }
  Eigen::Vector3d point(std::size_t i) const { return Eigen::Vector3d(x_[i], y_[i], z_[i]); }
  const float* x() const { return x_.get(); }
  const float* y() const { return y_.get(); }
  const float* z() const { return z_.get(); }
  // In-place compaction: the pass writes the kept points to the front (never
  // past the one it reads), then cuts the columns to them.
  float* x() { return x_.get(); }
  float* y() { return y_.get(); }
  float* z() { return z_.get(); }
  void cut(std::size_t n) {
    n_ = n;  // (never more than before: the buffers have room)
    clear_padding();
  }
  static std::size_t padded(std::size_t n) { return (n + 3) / 4 * 4; }

 private:
  void allocate(std::size_t m) { x_.reset(new float[m]), y_.reset(new float[m]), z_.reset(new float[m]); }
  // The lanes after the last point up to the multiple of 4 are zeros (a pass
  // reads whole groups of 4 and masks these out).
  void clear_padding() {
    for (std::size_t i = n_; i < padded(n_); ++i) x_[i] = 0.0f, y_[i] = 0.0f, z_[i] = 0.0f;
  }
  std::size_t n_;
  std::unique_ptr<float[]> x_, y_, z_;
};

using Lane = Eigen::Array4f;

// One plane against 4 points: r = n.p + d, and the MSAC weight
// w = max(0, 1 - (r/t)^2) (Torr & Zisserman 2000: a point inside the band t
// counts 1 - (r/t)^2, one outside it nothing; unlike a count it prefers the
// plane the points scatter around to one tilted through the band that also
// grazes other surfaces). w > 0 is THE band test of every table pass (scoring,
// claiming, refitting), so a point is in a plane's band in all of them or none.
struct LanePlane {
  float nx, ny, nz, d, inv_t2;
  LanePlane(const Plane& pl, double t)
      : nx(static_cast<float>(pl.normal.x())), ny(static_cast<float>(pl.normal.y())),
        nz(static_cast<float>(pl.normal.z())), d(static_cast<float>(pl.d)), inv_t2(static_cast<float>(1.0 / (t * t))) {}
  Lane weight(const Lane& x, const Lane& y, const Lane& z) const {
    const Lane r = x * nx + y * ny + z * nz + d;
    return (1.0f - r.square() * inv_t2).max(0.0f);
  }
};
// 1 where w > 0, else 0: w > 0 is at least 2^-24 (1 minus a float below 1), so
// w * 1e30 is then far above 1.
inline Lane in_band(const Lane& w) { return (w * 1e30f).min(1.0f); }
inline Lane load(const float* p) { return Eigen::Map<const Lane>(p); }
// The padding lanes of the group starting at i (n points in all): 0, others 1.
inline Lane live(std::size_t i, std::size_t n) {
  Lane m;
  for (int j = 0; j < 4; ++j) m[j] = i + j < n ? 1.0f : 0.0f;
  return m;
}
// Lane sums are flushed to double every kBlock points: float sums of at most
// kBlock / 4 terms each, so their rounding stays far below what is compared.
constexpr std::size_t kBlock = 256;

struct BandScore {
  double soft = 0;
  std::size_t inliers = 0;
  bool abandoned = false;  // stopped early: it cannot beat what it was given
};

// The plane's soft score and inlier count over the columns. After each block it
// stops if even every point left counting 1 could not lift the soft score above
// soft_to_beat AND the count above count_to_beat: the caller would ignore such a
// plane, so stopping changes nothing but the cost.
//
// The same sums as a loop that masks every group with live(): only the last
// group can hold padding lanes, so it is masked on its own after the loop (its
// weights and in-band flags are added in the same lane order). The in-band
// count is kept as integers (w > 0 as a compare mask; in_band(w) is 1 exactly
// when w > 0, and a block's float count lanes hold small integers exactly, so
// the count is the same). Inside a block the stop test is also made every
// kProbe points once the points left could no longer reach soft_to_beat
// unaided, on the block's partial float lane sums with a relative margin
// (kProbeMargin) far above their rounding (each lane sums at most kBlock / 4
// terms of [0, 1]: relative error below kBlock * 2^-24 ~ 1.5e-5, and the block
// sums the caller would have seen carry the same): it stops only where the full
// score and count are certainly within soft_to_beat and count_to_beat, i.e.
// where the plane would be ignored anyway.
BandScore band_score(const Columns& cols, const LanePlane& lp, double soft_to_beat, double count_to_beat) {
  constexpr std::size_t kProbe = 64;
  constexpr double kProbeMargin = 1e-3;
  BandScore out;
  const std::size_t n = cols.size();
  const std::size_t full = n / 4 * 4;  // points in whole groups of real points
  const float *x = cols.x(), *y = cols.y(), *z = cols.z();
  // Before this point the points left alone could lift either total past its
  // bar, so no probe can stop (n - i > soft_to_beat; the count bar is tested too).
  const double bar = std::min(soft_to_beat, count_to_beat);
  const std::size_t probe_from =
      bar < 0 ? n : (bar >= static_cast<double>(n) ? 0 : n - static_cast<std::size_t>(bar));
  const __m128 zero = _mm_setzero_ps();
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t e = std::min(n, b + kBlock);
    const std::size_t e_full = std::min(e, full);
    Lane soft = Lane::Zero();
    __m128i count = _mm_setzero_si128();
    std::size_t i = b;
    while (i < e_full) {
      const std::size_t stop = std::min(e_full, i + kProbe);
      for (; i < stop; i += 4) {
        const Lane w = lp.weight(load(x + i), load(y + i), load(z + i));
        soft += w;
        count = _mm_sub_epi32(count, _mm_castps_si128(_mm_cmpgt_ps(_mm_loadu_ps(w.data()), zero)));
      }
      if (i < e_full && i >= probe_from) {
        alignas(16) std::int32_t c[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(c), count);
        const double left = static_cast<double>(n - i);
        const double soft_hi = out.soft + (static_cast<double>(soft.sum()) + left) * (1.0 + kProbeMargin);
        const double count_hi = static_cast<double>(out.inliers + c[0] + c[1] + c[2] + c[3]) + left;
        if (soft_hi <= soft_to_beat && count_hi <= count_to_beat) {
          out.abandoned = true;
          return out;
        }
      }
    }
    if (e_full < e) {  // the last group, padding lanes masked out
      Lane w = lp.weight(load(x + e_full), load(y + e_full), load(z + e_full));
      w *= live(e_full, n);
      soft += w;
      count = _mm_sub_epi32(count, _mm_castps_si128(_mm_cmpgt_ps(_mm_loadu_ps(w.data()), zero)));
    }
    alignas(16) std::int32_t c[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(c), count);
    out.soft += static_cast<double>(soft.sum());
    out.inliers += static_cast<std::size_t>(c[0] + c[1] + c[2] + c[3]);
    const double left = static_cast<double>(n - e);
    if (e < n && out.soft + left <= soft_to_beat && static_cast<double>(out.inliers) + left <= count_to_beat) {
      out.abandoned = true;
      break;
    }
  }
  return out;
}

// What one pass of a plane over columns gathers from its band: the count, the
// least-squares moments (about a reference point, so no cancellation at ~1 m
// from the origin), and (organized clouds) the band's area.
struct BandSums {
  std::size_t inliers = 0;
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  Eigen::Vector3d s = Eigen::Vector3d::Zero();
  double sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
  double area_m2 = 0;
  Eigen::Vector3d centroid() const { return inliers ? Eigen::Vector3d(ref + s / static_cast<double>(inliers)) : ref; }
  // The least-squares plane (oriented towards the camera; the 3x3 eigen problem
  // in closed form); false for fewer than 3 points.
  bool fit(Plane& plane) const {
    if (inliers < 3) return false;
    const double inv = 1.0 / static_cast<double>(inliers);
    const Eigen::Vector3d m = s * inv;
    Eigen::Matrix3d cov;
    cov << sxx * inv - m.x() * m.x(), sxy * inv - m.x() * m.y(), sxz * inv - m.x() * m.z(),  //
        0, syy * inv - m.y() * m.y(), syz * inv - m.y() * m.z(),                            //
        0, 0, szz * inv - m.z() * m.z();
    cov.triangularView<Eigen::StrictlyLower>() = cov.triangularView<Eigen::StrictlyUpper>().transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);
    if (es.info() != Eigen::Success) return false;
    plane.normal = es.eigenvectors().col(0).normalized();
    if (!plane.normal.allFinite()) return false;
    plane.d = -plane.normal.dot(m + ref);
    detail::orient_towards_camera(plane);
    return true;
  }
};

// One pass of a plane over the columns: its band's sums. kArea: the band's area
// (organized: each point's pixel footprint at its depth, z^2 * area_scale,
// foreshortened by the off-axis angle and divided by the incidence angle's
// cosine, at least 0.1: area_scale * |z|^3 / max(0.1 |p|, |n.p|)). kClaim: the
// band is taken out of the columns (the points outside it are kept, in order).
template <bool kArea, bool kClaim>
BandSums band_sums(std::conditional_t<kClaim, Columns&, const Columns&> cols, const LanePlane& lp, double area_scale) {
  BandSums out;
  const std::size_t n = cols.size();
  if (n == 0) return out;
  const float *x = cols.x(), *y = cols.y(), *z = cols.z();
  const float rx = x[0], ry = y[0], rz = z[0];
  out.ref = Eigen::Vector3d(rx, ry, rz);
  std::size_t kept = 0;
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t e = std::min(n, b + kBlock);
    Lane cnt = Lane::Zero(), sx = Lane::Zero(), sy = Lane::Zero(), sz = Lane::Zero();
    Lane sxx = Lane::Zero(), sxy = Lane::Zero(), sxz = Lane::Zero(), syy = Lane::Zero(), syz = Lane::Zero(),
         szz = Lane::Zero(), area = Lane::Zero();
    for (std::size_t i = b; i < e; i += 4) {
      const Lane px = load(x + i), py = load(y + i), pz = load(z + i);
      Lane w = lp.weight(px, py, pz);
      if (i + 4 > n) w *= live(i, n);
      const Lane m = in_band(w);
      // Lanes in the band (bit j set for lane j).
      const int claimed = _mm_movemask_ps(_mm_cmpneq_ps(_mm_load_ps(m.data()), _mm_setzero_ps()));
      if (claimed == 0) {
        // None in the band: every sum below would add +0 or -0 (m = 0 times a
        // finite value; the area's |z|^3 is finite for any |z| < 6.9e12 m),
        // which leaves a sum that is never -0 unchanged, so they are skipped.
        // All four are kept: one store of each column (the scalar loop's writes).
        if constexpr (kClaim) {
          Eigen::Map<Lane>(cols.x() + kept) = px, Eigen::Map<Lane>(cols.y() + kept) = py;
          Eigen::Map<Lane>(cols.z() + kept) = pz;
          kept += 4;
        }
        continue;
      }
      const Lane qx = (px - rx) * m, qy = (py - ry) * m, qz = (pz - rz) * m;
      cnt += m, sx += qx, sy += qy, sz += qz;
      sxx += qx * qx, sxy += qx * qy, sxz += qx * qz, syy += qy * qy, syz += qy * qz, szz += qz * qz;
      if constexpr (kArea) {
        const Lane along_normal = (px * lp.nx + py * lp.ny + pz * lp.nz).abs();
        const Lane off_axis = 0.1f * (px.square() + py.square() + pz.square()).sqrt();
        area += m * (pz.abs() * pz.square()) / along_normal.max(off_axis).max(1e-12f);
      }
      if constexpr (kClaim) {
        // Every lane written, the cursor advanced past the kept ones (the
        // padding lanes count as kept: they are the last, taken off below).
        // All four claimed: the loop would only write at the cursor, which a
        // later kept point overwrites or cut() clears: nothing to do.
        if (claimed != 0xF) {
          float* cx = cols.x();
          float* cy = cols.y();
          float* cz = cols.z();
          for (int j = 0; j < 4; ++j) {
            cx[kept] = px[j], cy[kept] = py[j], cz[kept] = pz[j];
            kept += m[j] == 0.0f;
          }
        }
      }
    }
    out.inliers += static_cast<std::size_t>(cnt.sum());
    out.s += Eigen::Vector3d(sx.sum(), sy.sum(), sz.sum());
    out.sxx += sxx.sum(), out.sxy += sxy.sum(), out.sxz += sxz.sum();
    out.syy += syy.sum(), out.syz += syz.sum(), out.szz += szz.sum();
    if constexpr (kArea) out.area_m2 += area_scale * static_cast<double>(area.sum());
  }
  if constexpr (kClaim) cols.cut(kept - ((n + 3) / 4 * 4 - n));
  return out;
}

// Sequential RANSAC: up to max_plane_candidates planes, largest first, each
// honouring the up constraint. Hypotheses come from a seeded random sample of
// the working points (cheap), but which one wins and where it ends is decided
// on every remaining working point: the few best hypotheses of the sample are
// each refitted by least squares on their band in the sample, then scored on
// every remaining working point (soft inliers), so a new seed, or a sub-grid
// phase that changes the sample the way a new seed would, no longer changes
// the plane chosen. all: every working point (valid_idx) as columns.
std::vector<PlaneCandidate> plane_candidates(const WorkSet& ws, const std::vector<std::uint32_t>& valid_idx,
                                             const Columns& all, const SegmenterConfig& c) {
  std::vector<PlaneCandidate> out;
  std::mt19937 rng(c.ransac_seed);
  const std::size_t kMaxSample = 2000;
  // Hypotheses of the sample refitted and scored on all points, per candidate.
  const std::size_t kRefitted = 4;
  std::vector<std::uint32_t> sample_idx = valid_idx;
  if (sample_idx.size() > kMaxSample) {
    // Partial Fisher-Yates: only the first kMaxSample places are drawn (in
    // random order, which lets a hypothesis stop early in band_score).
    for (std::size_t i = 0; i < kMaxSample; ++i) {
      std::uniform_int_distribution<std::size_t> pick_rest(i, sample_idx.size() - 1);
      std::swap(sample_idx[i], sample_idx[pick_rest(rng)]);
    }
    sample_idx.resize(kMaxSample);
  }
  const Eigen::Vector3d up = c.up_direction_ccs.normalized();
  const double cos_tol = std::cos(c.up_tolerance_deg * M_PI / 180.0);
  const double t = c.ransac_distance_m;
  const double area_scale = ws.organized() ? ws.area_per_point_scale : 0.0;
  Columns remaining(ws, sample_idx);  // the sample's points no candidate has claimed
  Columns remaining_all = all;        // every working point no candidate has claimed
  // Stop once what remains is a tenth of the sample: that is objects, not planes.
  const std::size_t min_remaining = std::max<std::size_t>(30, sample_idx.size() / 10);
  for (int cand = 0; cand < c.max_plane_candidates && remaining.size() >= min_remaining; ++cand) {
    std::uniform_int_distribution<std::size_t> pick(0, remaining.size() - 1);
    struct Hypothesis {
      Plane plane;
      double score = 0;
    };
    std::vector<Hypothesis> best;  // the kRefitted best by soft inliers in the sample, best first
    std::size_t best_count = 0;
    // Adaptive stop: enough hypotheses for 99.9 % confidence at the best inlier
    // ratio so far (at most ransac_iterations).
    int needed = c.ransac_iterations;
    for (int it = 0; it < std::min(needed, c.ransac_iterations); ++it) {
      const Eigen::Vector3d a = remaining.point(pick(rng));
      const Eigen::Vector3d b = remaining.point(pick(rng));
      const Eigen::Vector3d d = remaining.point(pick(rng));
      Eigen::Vector3d nrm = (b - a).cross(d - a);
      const double len = nrm.norm();
      if (len < 1e-9) continue;
      Plane pl{nrm / len, 0.0};
      pl.d = -pl.normal.dot(a);
      detail::orient_towards_camera(pl);
      if (c.use_up_direction && pl.normal.dot(up) < cos_tol) continue;
      // A hypothesis that can enter neither the best list nor the inlier ratio
      // stops early (what it would have changed: nothing).
      const double soft_to_beat = best.size() < kRefitted ? -1.0 : best.back().score;
      const BandScore r = band_score(remaining, LanePlane(pl, t), soft_to_beat, static_cast<double>(best_count));
      if (r.abandoned) continue;
      const double score = r.soft;
      if (best.size() < kRefitted || score > best.back().score) {
        if (best.size() == kRefitted) best.pop_back();
        auto at = std::find_if(best.begin(), best.end(), [&](const Hypothesis& h) { return score > h.score; });
        best.insert(at, Hypothesis{pl, score});
      }
      if (r.inliers > best_count) {
        best_count = r.inliers;
        const double w = static_cast<double>(r.inliers) / remaining.size();
        const double p_fail = 1.0 - w * w * w;
        if (p_fail <= 0) needed = 0;
        else if (p_fail < 1) needed = std::max(30, static_cast<int>(std::ceil(std::log(1e-3) / std::log(p_fail))));
      }
    }
    if (best_count < std::max<std::size_t>(30, remaining.size() / 50)) break;
    // Each of the best: refitted by least squares on its band in the sample
    // (twice; cheap), then, unless it is a plane already seen, scored on every
    // remaining working point. The best full-resolution score wins (a
    // hypothesis that cannot overtake the best so far stops early).
    const auto in_cone = [&](const Plane& pl) { return !c.use_up_direction || pl.normal.dot(up) >= cos_tol; };
    Plane chosen = best.front().plane;
    double chosen_score = -1;
    std::vector<Plane> seen;
    for (const Hypothesis& h : best) {
      Plane pl = h.plane;
      for (int pass = 0; pass < 2; ++pass) {
        Plane fit;
        if (band_sums<false, false>(remaining, LanePlane(pl, t), 0.0).fit(fit) && in_cone(fit)) pl = fit;
      }
      const bool duplicate = std::any_of(seen.begin(), seen.end(), [&](const Plane& q) {
        return q.normal.dot(pl.normal) > std::cos(0.5 * M_PI / 180.0) && std::abs(q.d - pl.d) < 0.25 * t;
      });
      if (duplicate) continue;
      seen.push_back(pl);
      const BandScore r = band_score(remaining_all, LanePlane(pl, t), chosen_score, HUGE_VAL);
      if (!r.abandoned && r.soft > chosen_score) chosen_score = r.soft, chosen = pl;
    }
    // Its band at full resolution is claimed (inliers, area, centroid) and
    // gives the candidate its least-squares plane in the same pass.
    PlaneCandidate pc;
    pc.plane = chosen;
    const LanePlane band(chosen, t);
    // (After the last candidate nothing reads what is left unclaimed.)
    const BandSums claimed = cand + 1 < c.max_plane_candidates ? band_sums<true, true>(remaining_all, band, area_scale)
                                                               : band_sums<true, false>(remaining_all, band, area_scale);
    pc.inliers = claimed.inliers;
    pc.centroid = claimed.centroid();
    pc.area_m2 = ws.organized() ? claimed.area_m2 : static_cast<double>(claimed.inliers) * ws.area_per_point_scale;
    Plane refined;
    if (claimed.fit(refined) && in_cone(refined)) pc.plane = refined;
    out.push_back(pc);
    if (cand + 1 == c.max_plane_candidates) break;  // what is left is not needed
    band_sums<false, true>(remaining, band, 0.0);
  }
  return out;
}

// Regroups `kept` (and its per-cluster flags) by `group` (the representative
// of each cluster, whose own group is itself; it keeps its footprint analysis).
// reasons[c] is added to the merge reason of c's group. clear_notch: the notch of
// a regrouped cluster is explained by the join (the occluded middle of pieces).
// Returns whether any cluster joined another: when none did (every group[c] ==
// c), the regrouping would rebuild every list as it was, so only the reasons
// are added, and the label grid needs no rewrite.
bool regroup_clusters(const std::vector<int>& group, const std::vector<std::string>& reasons, bool clear_notch,
                      std::vector<std::vector<std::int32_t>>& kept, std::vector<bool>& suspected,
                      std::vector<std::string>& merge_reason, std::vector<detail::MergeAnalysis>& footprint) {
  bool joins = false;
  for (std::size_t c = 0; c < kept.size() && !joins; ++c) joins = group[c] != static_cast<int>(c);
  if (!joins) {
    for (std::size_t c = 0; c < kept.size(); ++c) merge_reason[c] += reasons[c];
    return false;
  }
  std::vector<int> slot(kept.size(), -1);
  std::vector<std::vector<std::int32_t>> joined;
  std::vector<bool> joined_suspected;
  std::vector<std::string> joined_reason;
  std::vector<detail::MergeAnalysis> joined_footprint;
  for (std::size_t c = 0; c < kept.size(); ++c) {
    int& s = slot[group[c]];
    if (s < 0) {
      s = static_cast<int>(joined.size());
      joined.emplace_back();
      joined_suspected.push_back(false);
      joined_reason.emplace_back();
      joined_footprint.push_back(footprint[group[c]]);
    }
    if (static_cast<int>(c) != group[c] && clear_notch) joined_footprint[s].footprint_suspected = false;
    // A joined part's own flag is not the representative's tops alone.
    if (static_cast<int>(c) != group[c] && suspected[c]) joined_footprint[s].tops_only = false;
    joined[s].insert(joined[s].end(), kept[c].begin(), kept[c].end());
    joined_suspected[s] = joined_suspected[s] || suspected[c];
    joined_reason[s] += merge_reason[c] + reasons[c];
  }
  kept.swap(joined);
  suspected.swap(joined_suspected);
  merge_reason.swap(joined_reason);
  footprint.swap(joined_footprint);
  return true;
}

// The working-grid label of every cluster point (-1 elsewhere), shared by the
// joins below: built once for the frame (grid_labels), then rewritten over the
// members only after each regrouping (relabel_members). A regrouping keeps every
// point in some cluster, so which cells are labelled never changes, only their
// labels: the same vector as a fresh grid_labels() without a fill of the grid.
void relabel_members(const std::vector<std::uint32_t>& obj, const std::vector<std::vector<std::int32_t>>& kept,
                     std::vector<std::int32_t>& label) {
  for (std::size_t c = 0; c < kept.size(); ++c)
    for (std::int32_t i : kept[c]) label[obj[i]] = static_cast<std::int32_t>(c);
}

std::vector<std::int32_t> grid_labels(const WorkSet& ws, const std::vector<std::uint32_t>& obj,
                                      const std::vector<std::vector<std::int32_t>>& kept) {
  std::vector<std::int32_t> label(ws.pts.size(), -1);
  relabel_members(obj, kept, label);
  return label;
}

// The colour of every working-grid pixel (its source pixel's), or empty.
std::vector<std::uint8_t> grid_colours(const WorkSet& ws, const std::uint8_t* rgb) {
  std::vector<std::uint8_t> grid_rgb;
  if (rgb) {
    grid_rgb.resize(3 * ws.pts.size());
    for (std::size_t k = 0; k < ws.pts.size(); ++k)
      std::copy(rgb + 3 * static_cast<std::size_t>(ws.source[k]), rgb + 3 * static_cast<std::size_t>(ws.source[k]) + 3,
                grid_rgb.begin() + 3 * k);
  }
  return grid_rgb;
}

// What the joins share per frame: the labels (current after every regrouping)
// and the grid colours (built on first use; they do not change).
struct JoinGrid {
  std::vector<std::int32_t> label;
  std::vector<std::uint8_t> rgb;
  bool rgb_built = false;
  const std::vector<std::uint8_t>& colours(const WorkSet& ws, const std::uint8_t* cloud_rgb) {
    if (!rgb_built) rgb = grid_colours(ws, cloud_rgb);
    rgb_built = true;
    return rgb;
  }
};

// Regroups `kept` (and its per-cluster flags) by detail::join_occluded_parts.
void join_occluded_clusters(const WorkSet& ws, const std::vector<std::uint32_t>& obj, const std::uint8_t* rgb,
                            const Plane& table, const SegmenterConfig& config, std::vector<std::vector<std::int32_t>>& kept,
                            std::vector<bool>& suspected, std::vector<std::string>& merge_reason,
                            std::vector<detail::MergeAnalysis>& footprint, JoinGrid& grid) {
  std::vector<std::string> reasons(kept.size());
  const std::vector<int> group = detail::join_occluded_parts(ws.grid_w, ws.grid_h, ws.pts, grid.label,
                                                             static_cast<int>(kept.size()), grid.colours(ws, rgb), config,
                                                             &reasons, &table);
  regroup_clusters(group, reasons, true, kept, suspected, merge_reason, footprint);
  relabel_members(obj, kept, grid.label);
}

// Side-wall fragments join the cluster whose top they hang from (side_wall.cc).
void attach_side_wall_clusters(const WorkSet& ws, const std::vector<std::uint32_t>& obj, const Plane& table,
                               const SegmenterConfig& config, std::vector<std::vector<std::int32_t>>& kept,
                               std::vector<bool>& suspected, std::vector<std::string>& merge_reason,
                               std::vector<detail::MergeAnalysis>& footprint, JoinGrid& grid) {
  std::vector<std::string> reasons(kept.size());
  const std::vector<int> group = detail::attach_side_walls(ws.grid_w, ws.grid_h, ws.pts, grid.label,
                                                           static_cast<int>(kept.size()), table, config, &reasons);
  if (regroup_clusters(group, reasons, false, kept, suspected, merge_reason, footprint))
    relabel_members(obj, kept, grid.label);
}

// Fragments of one surface cut off by a seam of noise rejoin (surface_fragment.cc).
void join_surface_fragment_clusters(const WorkSet& ws, const std::vector<std::uint32_t>& obj, const std::uint8_t* rgb,
                                    const Plane& table, const SegmenterConfig& config,
                                    std::vector<std::vector<std::int32_t>>& kept, std::vector<bool>& suspected,
                                    std::vector<std::string>& merge_reason, std::vector<detail::MergeAnalysis>& footprint,
                                    JoinGrid& grid) {
  std::vector<std::string> reasons(kept.size());
  const std::vector<int> group = detail::join_surface_fragments(ws.grid_w, ws.grid_h, ws.pts, grid.label,
                                                                static_cast<int>(kept.size()), grid.colours(ws, rgb),
                                                                table, config, &reasons, &obj);
  if (regroup_clusters(group, reasons, false, kept, suspected, merge_reason, footprint))
    relabel_members(obj, kept, grid.label);
}

// Pieces of one top split by an object resting on it rejoin (resting_join.cc).
void join_resting_split_top_clusters(const WorkSet& ws, const std::vector<std::uint32_t>& obj, const std::uint8_t* rgb,
                                     const Plane& table, const SegmenterConfig& config,
                                     std::vector<std::vector<std::int32_t>>& kept, std::vector<bool>& suspected,
                                     std::vector<std::string>& merge_reason, std::vector<detail::MergeAnalysis>& footprint,
                                     JoinGrid& grid) {
  std::vector<std::string> reasons(kept.size());
  const std::vector<int> group = detail::join_resting_split_tops(ws.grid_w, ws.grid_h, ws.pts, grid.label,
                                                                 static_cast<int>(kept.size()), grid.colours(ws, rgb),
                                                                 table, config, &reasons, &obj);
  if (regroup_clusters(group, reasons, true, kept, suspected, merge_reason, footprint))
    relabel_members(obj, kept, grid.label);
}

// A band of one top in a leaning object's cluster goes back to the top's
// pieces, which join (band_join.cc).
void hand_back_top_band_clusters(const WorkSet& ws, const std::vector<std::uint32_t>& obj, const std::uint8_t* rgb,
                                 const Plane& table, const SegmenterConfig& config,
                                 std::vector<std::vector<std::int32_t>>& kept, std::vector<bool>& suspected,
                                 std::vector<std::string>& merge_reason, std::vector<detail::MergeAnalysis>& footprint,
                                 JoinGrid& grid) {
  std::vector<std::string> reasons(kept.size());
  std::vector<std::int32_t> moved = grid.label;
  const std::vector<int> group = detail::hand_back_top_bands(ws.grid_w, ws.grid_h, ws.pts, moved,
                                                             static_cast<int>(kept.size()), grid.colours(ws, rgb),
                                                             table, config, &reasons);
  // Members whose pixel changed cluster move there before the regrouping.
  std::vector<std::vector<std::int32_t>> arriving(kept.size());
  bool any_moved = false;
  for (std::size_t c = 0; c < kept.size(); ++c) {
    auto& members = kept[c];
    const auto stays = std::stable_partition(members.begin(), members.end(), [&](std::int32_t i) {
      return moved[obj[i]] == static_cast<std::int32_t>(c);
    });
    any_moved = any_moved || stays != members.end();
    for (auto it = stays; it != members.end(); ++it) arriving[moved[obj[*it]]].push_back(*it);
    members.erase(stays, members.end());
  }
  for (std::size_t c = 0; c < kept.size(); ++c) kept[c].insert(kept[c].end(), arriving[c].begin(), arriving[c].end());
  // (The labels need a rewrite when a member moved or a cluster joined another.)
  if (regroup_clusters(group, reasons, true, kept, suspected, merge_reason, footprint) || any_moved)
    relabel_members(obj, kept, grid.label);
}

Segmentation segment_cloud(const CloudView& cloud, const SegmenterConfig& config, StageTiming* timing, WorkerPool* pool) {
  if (config.method == "pcl_classic") {
    Segmentation seg = detail::segment_pcl_classic(cloud, config, timing);
    detail::assign_input_indices(cloud, config, seg);
    return seg;
  }

  Segmentation seg;
  StageTiming local;
  StageTiming& t = timing ? *timing : local;
  detail::Stopwatch sw;
  if (cloud.xyz == nullptr || cloud.size() == 0) {
    seg.status = "empty cloud: no points";
    return seg;
  }
  const double median_z = detail::median_abs_depth(cloud);
  if (median_z == 0.0) {
    seg.status = "no finite point in the cloud (all NaN or infinite)";
    return seg;
  }
  if (median_z > 20.0) {
    std::ostringstream msg;
    msg << "cloud looks like millimetres, not metres (median depth " << median_z
        << "); scale it by 0.001 (for depth images: --depth-scale 0.001)";
    seg.warnings.push_back(msg.str());
  }

  // Crop + down-sample.
  WorkSet ws = cloud.organized() ? build_organized(cloud, config, median_z) : build_voxels(cloud, config);
  const double crop_and_sample_ms = sw.lap_ms();
  t.crop_ms = cloud.organized() ? crop_and_sample_ms : 0.0;  // organized: one pass does both
  t.downsample_ms = cloud.organized() ? 0.0 : crop_and_sample_ms;
  seg.valid_points = ws.valid;
  if (ws.valid < 3) {
    seg.status = "no valid point inside the workspace crop";
    if (!seg.warnings.empty()) seg.status += " (" + seg.warnings.front() + ")";
    return seg;
  }
  // The valid working points, ascending (organized: gathered by
  // build_organized, with their columns).
  std::vector<std::uint32_t> valid_idx;
  if (ws.organized()) {
    valid_idx.assign(ws.valid_idx.get(), ws.valid_idx.get() + ws.valid);
  } else {
    for (std::size_t k = 0; k < ws.pts.size(); ++k)
      if (std::isfinite(ws.pts[k].x())) valid_idx.push_back(static_cast<std::uint32_t>(k));
  }

  // Table: nearest large up-facing plane.
  const Columns all_columns = ws.organized() ? Columns(std::move(ws.valid_x), std::move(ws.valid_y),
                                                     std::move(ws.valid_z), valid_idx.size())
                                             : Columns(ws, valid_idx);
  const std::vector<PlaneCandidate> cands = plane_candidates(ws, valid_idx, all_columns, config);
  // Large candidates, nearest first. Two candidates are compared by where one's
  // points lie relative to the other's plane (its inliers' centroid), not by
  // their normals: a RANSAC plane through a leaning box top is 10-20 deg off the
  // table, and two fits of one slightly warped table differ by several degrees.
  //  - within the coplanar band (3 x ransac_distance_m) of a LARGER candidate:
  //    another piece of that same surface; the larger one stands for it;
  //  - above another candidate by more than the band and less than
  //    min_table_height_m: an object's top (a box top on the table, a laptop
  //    on the floor), not the table.
  // The table is the nearest candidate left: a floor beyond it, which often
  // holds more points, loses; so does a wall behind it (farther).
  const PlaneCandidate* table = nullptr;
  double largest_area = 0;
  std::size_t largest_points = 0;
  for (const PlaneCandidate& pc : cands) largest_points = std::max(largest_points, pc.inliers);
  std::vector<const PlaneCandidate*> large;
  for (const PlaneCandidate& pc : cands) {
    largest_area = std::max(largest_area, pc.area_m2);
    if (pc.area_m2 < config.min_table_area_m2) continue;
    if (static_cast<double>(pc.inliers) < config.min_table_fraction * static_cast<double>(largest_points)) continue;
    large.push_back(&pc);
  }
  std::sort(large.begin(), large.end(), [](const PlaneCandidate* a, const PlaneCandidate* b) { return a->plane.d < b->plane.d; });
  const double coplanar_band_m = 3.0 * config.ransac_distance_m;
  // Points just under a plane (between the inlier band and the coplanar band):
  // nothing is seen just under a real table top, while a plane tilted through
  // clutter (table on one side, object tops on the other) has the table's
  // points just under it on one side. Every 4th working point is enough.
  std::vector<std::size_t> just_below(large.size(), 0);
  for (std::size_t i = 0; i < large.size(); ++i)
    for (std::size_t k = 0; k < valid_idx.size(); k += 4) {
      const double h = large[i]->plane.distance(ws.pts[valid_idx[k]].cast<double>());
      if (h < -config.ransac_distance_m && h >= -coplanar_band_m) ++just_below[i];
    }
  for (std::size_t i = 0; i < large.size() && !table; ++i) {
    bool excluded = false;
    for (std::size_t j = 0; j < large.size() && !excluded; ++j) {
      if (j == i) continue;
      const double height_m = large[j]->plane.distance(large[i]->centroid);
      if (std::abs(height_m) <= coplanar_band_m)
        excluded = just_below[j] < just_below[i] || (just_below[j] == just_below[i] && large[j]->area_m2 > large[i]->area_m2);
      else
        excluded = height_m > 0 && height_m < config.min_table_height_m;
    }
    if (!excluded) table = large[i];
  }
  if (!table) {
    std::ostringstream msg;
    msg << "no table found: " << cands.size() << " plane candidate(s)";
    if (!cands.empty()) msg << ", largest " << largest_area << " m^2 < min_table_area_m2 " << config.min_table_area_m2;
    if (config.use_up_direction) msg << " (normal within " << config.up_tolerance_deg << " deg of up_direction_ccs)";
    seg.status = msg.str();
    t.table_ms = sw.lap_ms();
    return seg;
  }
  // A candidate after the first was fitted on what the larger candidates left
  // (their bands may hold some table points): it is refitted on every working
  // point inside its band. The first candidate claimed its band from every
  // working point and was fitted on it in that pass: that is its refit.
  Plane plane = table->plane;
  seg.table_inliers = table->inliers;
  if (table != &cands.front()) {
    const BandSums r = band_sums<false, false>(all_columns, LanePlane(plane, config.ransac_distance_m), 0.0);
    Plane refit;
    if (r.fit(refit)) plane = refit;
    seg.table_inliers = r.inliers;
  }
  seg.table_found = true;
  seg.table = plane;
  t.table_ms = sw.lap_ms();

  // Object points: above the table band.
  std::vector<std::int32_t> candidate(ws.pts.size(), -1);
  std::vector<std::uint32_t> obj;
  for (std::uint32_t k : valid_idx) {
    const double h = plane.distance(ws.pts[k].cast<double>());
    if (h >= config.min_object_height_m && h <= config.max_object_height_m) {
      candidate[k] = static_cast<std::int32_t>(obj.size());
      obj.push_back(k);
    }
  }
  if (obj.empty()) {
    seg.status = "nothing on the table";
    t.cluster_ms = sw.lap_ms();
    return seg;
  }

  detail::DisjointSets sets(obj.size());
  std::vector<unsigned char> veil(obj.size(), 0);
  const double tol2 = config.cluster_tolerance_m * config.cluster_tolerance_m;
  if (ws.organized()) {
    // Normals, crease barrier, union of image neighbours, seams, window closure,
    // fragments (organized_clusters.cc).
    detail::cluster_organized(ws.grid_w, ws.grid_h, ws.pts, obj, candidate, config, sets, veil);
  } else {
    // Euclidean clustering with a hash grid of cell = tolerance (27 neighbour cells).
    const double inv = 1.0 / config.cluster_tolerance_m;
    std::unordered_map<std::uint64_t, std::vector<std::int32_t>, VoxelKeyHash> grid;
    grid.reserve(obj.size());
    auto key_of = [&](const Eigen::Vector3f& p, int dx, int dy, int dz) {
      const auto ix = static_cast<std::int64_t>(std::floor(p.x() * inv)) + dx + (1 << 20);
      const auto iy = static_cast<std::int64_t>(std::floor(p.y() * inv)) + dy + (1 << 20);
      const auto iz = static_cast<std::int64_t>(std::floor(p.z() * inv)) + dz + (1 << 20);
      return (static_cast<std::uint64_t>(ix) & 0x1FFFFF) | ((static_cast<std::uint64_t>(iy) & 0x1FFFFF) << 21) |
             ((static_cast<std::uint64_t>(iz) & 0x1FFFFF) << 42);
    };
    for (std::size_t i = 0; i < obj.size(); ++i) grid[key_of(ws.pts[obj[i]], 0, 0, 0)].push_back(static_cast<std::int32_t>(i));
    for (std::size_t i = 0; i < obj.size(); ++i) {
      const Eigen::Vector3f& p = ws.pts[obj[i]];
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) {
            auto it = grid.find(key_of(p, dx, dy, dz));
            if (it == grid.end()) continue;
            for (std::int32_t j : it->second)
              if (j > static_cast<std::int32_t>(i) && (ws.pts[obj[j]] - p).squaredNorm() <= tol2)
                sets.unite(static_cast<std::int32_t>(i), j);
          }
    }
  }

  // Components -> clusters (size limits).
  std::unordered_map<std::int32_t, std::vector<std::int32_t>> comps;
  for (std::size_t i = 0; i < obj.size(); ++i)
    if (!veil[i]) comps[sets.find(static_cast<std::int32_t>(i))].push_back(static_cast<std::int32_t>(i));
  std::vector<std::vector<std::int32_t>> kept;
  for (auto& [root, members] : comps) {
    if (static_cast<int>(members.size()) < config.cluster_min_points) continue;
    if (static_cast<int>(members.size()) > config.cluster_max_points) continue;
    kept.push_back(std::move(members));
  }
  // Touching objects (merge_check.cc): split between flat tops at different
  // heights, flag what may still hold several objects. Same on both paths.
  // Whether each object point is at the border (of the image grid, or within a
  // leaf of the crop box): computed once per point for the merge analysis and
  // the clusters' touches_border below (obj is in ascending grid order).
  const float edge = static_cast<float>(config.leaf_size_m);
  std::vector<unsigned char> at_border =
      ws.organized() ? detail::on_grid_border(obj, ws.grid_w, ws.grid_h) : std::vector<unsigned char>(obj.size(), 0);
  for (std::size_t i = 0; i < obj.size(); ++i) {
    if (at_border[i]) continue;
    const Eigen::Vector3f& p = ws.pts[obj[i]];
    for (int a = 0; a < 3; ++a)
      if (p[a] - config.crop_min_m[a] < edge || config.crop_max_m[a] - p[a] < edge) at_border[i] = 1;
  }
  auto touches_border = [&](const std::vector<std::int32_t>& members) {
    for (std::int32_t i : members)
      if (at_border[i]) return true;
    return false;
  };
  std::vector<bool> suspected(kept.size(), false);
  std::vector<std::string> merge_reason(kept.size());
  std::vector<detail::MergeAnalysis> footprint(kept.size());  // notch evidence, checked against occluders below
  if (config.flag_merged_suspected || config.split_touching) {
    std::vector<std::vector<std::int32_t>> parts_all;
    std::vector<bool> parts_suspected;
    std::vector<std::string> parts_reason;
    std::vector<detail::MergeAnalysis> parts_footprint;
    auto analyse = [&](const std::vector<std::int32_t>& members, bool allow_split) {
      std::vector<Eigen::Vector3f> pts;
      pts.reserve(members.size());
      for (std::int32_t i : members) pts.push_back(ws.pts[obj[i]]);
      return detail::analyse_merge(pts, plane, config, allow_split, !touches_border(members));
    };
    // Each cluster's analysis is independent of the others': on the pool, each
    // into its slot, then used in cluster order as before.
    std::vector<detail::MergeAnalysis> analyses(kept.size());
    for_each_index(pool, kept.size(), [&](std::size_t c) { analyses[c] = analyse(kept[c], config.split_touching); });
    for (std::size_t c = 0; c < kept.size(); ++c) {
      auto& members = kept[c];
      const detail::MergeAnalysis& m = analyses[c];
      if (m.parts <= 1) {
        parts_all.push_back(std::move(members));
        parts_suspected.push_back(m.merged_suspected);
        parts_reason.push_back(m.reason);
        parts_footprint.push_back(m);
        continue;
      }
      std::vector<std::vector<std::int32_t>> parts(m.parts);
      for (std::size_t j = 0; j < members.size(); ++j) parts[m.part_of_point[j]].push_back(members[j]);
      for (auto& part : parts) {
        // Each part on its own: it may still hold several objects.
        const detail::MergeAnalysis again = analyse(part, false);
        parts_all.push_back(std::move(part));
        parts_suspected.push_back(again.merged_suspected);
        parts_reason.push_back(m.reason + again.reason);
        parts_footprint.push_back(again);
      }
    }
    kept.swap(parts_all);
    suspected = config.flag_merged_suspected ? parts_suspected : std::vector<bool>(kept.size(), false);
    merge_reason.swap(parts_reason);
    footprint.swap(parts_footprint);
  }
  // The joins share one label grid (JoinGrid), built before the first that runs.
  JoinGrid join_grid;
  auto join_grid_for = [&]() -> JoinGrid& {
    if (join_grid.label.empty()) join_grid.label = grid_labels(ws, obj, kept);
    return join_grid;
  };
  // Occluded objects seen in pieces (occlusion_join.cc): join them.
  if (config.join_occluded && ws.organized() && kept.size() > 1)
    join_occluded_clusters(ws, obj, cloud.rgb, plane, config, kept, suspected, merge_reason, footprint,
                           join_grid_for());
  // Side-wall fragments (side_wall.cc): join the object whose top they hang from.
  if (config.attach_side_walls && ws.organized() && kept.size() > 1)
    attach_side_wall_clusters(ws, obj, plane, config, kept, suspected, merge_reason, footprint, join_grid_for());
  // Fragments of one surface (surface_fragment.cc): join the rest of that surface.
  if (config.join_surface_fragments && ws.organized() && kept.size() > 1)
    join_surface_fragment_clusters(ws, obj, cloud.rgb, plane, config, kept, suspected, merge_reason, footprint,
                                   join_grid_for());
  // Pieces of one top with an object resting on it between them (resting_join.cc):
  // one object; the occlusion join's walk finds no depth step where it rests.
  if (config.join_occluded && ws.organized() && kept.size() > 2)
    join_resting_split_top_clusters(ws, obj, cloud.rgb, plane, config, kept, suspected, merge_reason, footprint,
                                    join_grid_for());
  // A band of one top that a leaning object's cluster took (band_join.cc): back
  // to the top's pieces, which join.
  if (config.join_occluded && ws.organized() && kept.size() > 2)
    hand_back_top_band_clusters(ws, obj, cloud.rgb, plane, config, kept, suspected, merge_reason, footprint,
                                join_grid_for());
  // Deterministic order: left to right in the image (by mean CCS x).
  std::vector<double> mean_x(kept.size(), 0);
  for (std::size_t c = 0; c < kept.size(); ++c) {
    for (std::int32_t i : kept[c]) mean_x[c] += ws.pts[obj[i]].x();
    mean_x[c] /= static_cast<double>(kept[c].size());
  }
  std::vector<std::size_t> order(kept.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return mean_x[a] < mean_x[b]; });

  // The label of every working point in output order. When the joins built
  // their label grid, exactly the cells of cluster members hold a label there,
  // and the loop below overwrites every one of them: the grid is reused as it is
  // instead of a fresh one filled with -1.
  std::vector<std::int32_t> label_of_work =
      join_grid.label.empty() ? std::vector<std::int32_t>(ws.pts.size(), -1) : std::move(join_grid.label);
  for (std::size_t oc = 0; oc < order.size(); ++oc) {
    const auto& members = kept[order[oc]];
    Cluster cl;
    cl.merged_suspected = suspected[order[oc]];
    cl.merge_reason = merge_reason[order[oc]];
    cl.points.reserve(members.size());
    for (std::int32_t i : members) {
      const std::uint32_t k = obj[i];
      cl.points.push_back(ws.pts[k]);
      label_of_work[k] = static_cast<std::int32_t>(oc);
      if (at_border[i]) cl.touches_border = true;
    }
    seg.clusters.push_back(std::move(cl));
  }

  // Input indices of every cluster.
  if (ws.organized()) {
    const CropBox crop(config);
    // Each input pixel joins the cluster of its nearest working point when it is
    // itself an object point close to that working point.
    // Only the s x s blocks around labelled working points are visited.
    const int s = ws.step;
    // Each cluster's indices are written in place into room for s x s per member
    // (the blocks do not overlap), then cut to what was written: the same indices
    // in the same order as push_back, without an out-of-line call per pixel.
    std::vector<std::size_t> written(seg.clusters.size(), 0);
    for (Cluster& cl : seg.clusters) cl.indices.resize(cl.points.size() * static_cast<std::size_t>(s) * s);
    // Only object points can be labelled, and obj is in ascending grid order:
    // visiting obj (a row cursor for (gu, gv)) visits the labelled cells in the
    // order of a scan of the whole grid, so each cluster gets the same order.
    const std::size_t grid_w = static_cast<std::size_t>(ws.grid_w);
    std::size_t row_start = 0;
    int gv = 0;
    for (const std::uint32_t k : obj) {
      while (k >= row_start + grid_w) {
        row_start += grid_w;
        ++gv;
      }
      const int gu = static_cast<int>(k - row_start);
      const std::int32_t lab = label_of_work[k];
      if (lab < 0) continue;
      const int v0 = std::max(0, gv * s - s / 2), v1 = std::min<int>(static_cast<int>(cloud.height), gv * s - s / 2 + s);
      const int u0 = std::max(0, gu * s - s / 2), u1 = std::min<int>(static_cast<int>(cloud.width), gu * s - s / 2 + s);
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) {
          const std::size_t src = static_cast<std::size_t>(v) * cloud.width + u;
          const float* p = cloud.xyz + 3 * src;
          if (!crop.accepts(p)) continue;
          const Eigen::Vector3f q(p[0], p[1], p[2]);
          const double h = plane.distance(q.cast<double>());
          if (h < config.min_object_height_m || h > config.max_object_height_m) continue;
          if ((q - ws.pts[k]).squaredNorm() > tol2) continue;
          seg.clusters[lab].indices[written[lab]++] = static_cast<std::uint32_t>(src);
        }
    }
    for (std::size_t c = 0; c < seg.clusters.size(); ++c) seg.clusters[c].indices.resize(written[c]);
  } else {
    for (std::size_t i = 0; i < ws.voxel_of_input.size(); ++i) {
      const std::int32_t vox = ws.voxel_of_input[i];
      if (vox < 0 || label_of_work[vox] < 0) continue;
      seg.clusters[label_of_work[vox]].indices.push_back(static_cast<std::uint32_t>(i));
    }
  }
  // A notched footprint is evidence of several objects unless the notch is a
  // part hidden from the camera by another cluster (a box standing on or in
  // front of it): then it is occlusion, not shape.
  if (config.flag_merged_suspected) {
    // A few notch points: the plain scan is cheaper than binning every point;
    // many (clutter): the index, built once for the frame. Same fractions.
    std::unique_ptr<detail::OccluderIndex> occluders;
    // Which is cheaper, by its worst case in point tests: the plain scan tests
    // every notch point against every cluster point (a point not hidden, most
    // of them, scans all); the index bins every cluster point once (about as
    // dear as kIndexPerPoint tests each, plus its 80 k bins) and then visits
    // only the points near each ray. A fixed notch count (64) let the plain
    // scan cost ~22 M instructions on a 187 k-point unorganized frame (test58).
    constexpr std::size_t kIndexPerPoint = 4;
    constexpr std::size_t kIndexFixed = 80000;
    auto plain_is_cheaper = [&seg, kIndexPerPoint, kIndexFixed](std::size_t notch_points) {
      std::size_t cluster_points = 0;  // (counted here, when asked: a handful of clusters)
      for (const Cluster& c : seg.clusters) cluster_points += c.points.size();
      return notch_points * cluster_points <= kIndexPerPoint * cluster_points + kIndexFixed;
    };
    auto hidden_fraction = [&](const std::vector<Eigen::Vector3f>& pts, std::size_t oc, double cell_m) {
      if (!occluders && plain_is_cheaper(pts.size())) {
        std::vector<const Cluster*> others;
        for (std::size_t j = 0; j < seg.clusters.size(); ++j)
          if (j != oc) others.push_back(&seg.clusters[j]);
        return detail::occluded_fraction(pts, others, cell_m);
      }
      if (!occluders) occluders = std::make_unique<detail::OccluderIndex>(seg.clusters);
      return occluders->occluded_fraction(pts, oc, cell_m);
    };
    for (std::size_t oc = 0; oc < order.size(); ++oc) {
      const detail::MergeAnalysis& m = footprint[order[oc]];
      Cluster& cl = seg.clusters[oc];
      // Disjoint flat tops at one height, the only evidence: when most of the
      // gap between them (its empty cells and the cells seen below them) is
      // hidden by another cluster, they are the pieces of one top with an
      // object lying across it, as a notch hidden by another object is
      // occlusion, not shape.
      if (cl.merged_suspected && m.tops_only && !m.tops_gap_ccs.empty()) {
        const double empty_hidden = hidden_fraction(m.tops_gap_ccs, oc, m.cell_m);
        const double gap = static_cast<double>(m.tops_gap_ccs.size() + m.tops_gap_seen_cells);
        const double hidden = empty_hidden * static_cast<double>(m.tops_gap_ccs.size()) / gap;
        if (hidden >= 0.5) {
          cl.merged_suspected = false;
          cl.merge_reason += "(gap between the tops " + std::to_string(static_cast<int>(100 * hidden + 0.5)) +
                             " % hidden by another object: not counted); ";
        }
      }
      if (!m.footprint_suspected) continue;
      const double hidden = hidden_fraction(m.notch_ccs, oc, m.cell_m);
      if (hidden < 0.5) {
        cl.merged_suspected = true;
      } else {
        cl.merge_reason += "(notch " + std::to_string(static_cast<int>(100 * hidden + 0.5)) +
                           " % hidden by another object: not counted); ";
      }
    }
  }
  if (seg.clusters.empty()) seg.status = "nothing on the table (no cluster of at least cluster_min_points points)";
  t.cluster_ms = sw.lap_ms();
  return seg;
}

}  // namespace

namespace detail {

bool wants_regrid(const CloudView& cloud, const SegmenterConfig& config) {
  return config.regrid_unorganized && config.method == "organized" && !cloud.organized() && cloud.xyz != nullptr &&
         cloud.size() > 0;
}

void map_to_input(const RegriddedCloud& grid, Segmentation& seg) {
  // Every cluster's point indices, ascending (std::sort's order). The clusters'
  // pixels are marked in one bitmap over the grid, each with its cluster; the
  // set bits read out in pixel order hand every cluster its pixels ascending,
  // mapped to their points. A point list that kept the image's row-major order
  // (a NaN-stripped PCD) maps ascending pixels to ascending points, so only a
  // cluster whose points come out of order is sorted; a pixel in two clusters
  // (or twice in one) makes the bitmap useless and every cluster is sorted.
  const std::size_t pixels = grid.source.size(), nc = seg.clusters.size();
  std::vector<std::uint64_t> bits(pixels / 64 + 1, 0);
  const std::unique_ptr<std::uint32_t[]> owner(new std::uint32_t[pixels]);  // read only where a bit is set
  // No test per pixel for a pixel met twice: then fewer bits are set than
  // pixels were listed (one count at the end).
  std::size_t listed = 0, set = 0;
  for (std::size_t c = 0; c < nc; ++c) {
    listed += seg.clusters[c].indices.size();
    for (std::uint32_t px : seg.clusters[c].indices) {
      bits[px / 64] |= std::uint64_t{1} << (px % 64);
      owner[px] = static_cast<std::uint32_t>(c);
    }
  }
  for (std::uint64_t w : bits) set += static_cast<std::size_t>(__builtin_popcountll(w));
  const bool overlap = set != listed;
  if (overlap) {
    for (Cluster& c : seg.clusters) {
      for (std::uint32_t& i : c.indices) i = grid.source[i];
      std::sort(c.indices.begin(), c.indices.end());
    }
  } else {
    std::vector<std::uint32_t*> next(nc);
    std::vector<std::uint32_t> last(nc, 0);
    std::vector<unsigned char> unsorted(nc, 0);
    for (std::size_t c = 0; c < nc; ++c) next[c] = seg.clusters[c].indices.data();
    for (std::size_t w = 0; w < bits.size(); ++w)
      for (std::uint64_t b = bits[w]; b != 0; b &= b - 1) {
        const std::size_t px = 64 * w + static_cast<std::size_t>(__builtin_ctzll(b));
        const std::uint32_t c = owner[px], i = grid.source[px];
        unsorted[c] |= i < last[c];
        last[c] = i;
        *next[c]++ = i;
      }
    for (std::size_t c = 0; c < nc; ++c)
      if (unsorted[c]) std::sort(seg.clusters[c].indices.begin(), seg.clusters[c].indices.end());
  }
  seg.regrid = grid.stats;
}

void note_refusal(const RegridStats& stats, std::vector<std::string>& warnings) {
  warnings.push_back("unorganized cloud not given an image grid (" + stats.refused +
                     "): segmented by the voxel path, without the organized passes");
}

}  // namespace detail

Segmentation segment(const CloudView& cloud, const SegmenterConfig& config, StageTiming* timing, WorkerPool* pool) {
  validate(config);
  if (!detail::wants_regrid(cloud, config)) return segment_cloud(cloud, config, timing, pool);
  detail::Stopwatch sw;
  RegridOptions options;
  options.max_points = config.max_input_points;
  const RegriddedCloud grid = regrid_unorganized(cloud, options);
  const double regrid_ms = sw.lap_ms();
  if (!grid.ok) {
    Segmentation seg = segment_cloud(cloud, config, timing, pool);
    seg.regrid = grid.stats;
    detail::note_refusal(grid.stats, seg.warnings);
    return seg;
  }
  Segmentation seg = segment_cloud(grid.cloud.view(), config, timing, pool);
  if (timing) timing->crop_ms += regrid_ms;  // the pass is part of reading the input
  detail::map_to_input(grid, seg);
  return seg;
}

}  // namespace vacgrasp::perception
