// Internal helpers shared by the perception sources.
#pragma once

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/regrid.hpp"

namespace vacgrasp::perception::detail {

class Stopwatch {
 public:
  Stopwatch() : start_(std::chrono::steady_clock::now()) {}
  double lap_ms() {
    const auto now = std::chrono::steady_clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - start_).count();
    start_ = now;
    return ms;
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

inline bool finite3(const float* p) { return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]); }

// Least-squares plane through points (PCA); normal is the smallest eigenvector.
template <class Points>
inline bool fit_plane(const Points& pts, Plane& plane) {
  if (pts.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p.template cast<double>();
  mean /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) {
    const Eigen::Vector3d q = p.template cast<double>() - mean;
    cov += q * q.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (es.info() != Eigen::Success) return false;
  plane.normal = es.eigenvectors().col(0).normalized();
  plane.d = -plane.normal.dot(mean);
  return true;
}

// Orients a plane so the camera origin is on its positive side (d > 0).
inline void orient_towards_camera(Plane& plane) {
  if (plane.d < 0) {
    plane.normal = -plane.normal;
    plane.d = -plane.d;
  }
}

// The table frame: Z = table normal (up); e1, e2 span the plane (e1 from CCS x,
// or CCS z when the table faces along x); p0 = the plane point nearest the camera.
struct TableFrame {
  Eigen::Vector3d e1, e2, Z, p0;
};
inline TableFrame table_frame(const Plane& table) {
  TableFrame f;
  f.Z = table.normal.normalized();
  f.e1 = Eigen::Vector3d::UnitX() - f.Z * f.Z.x();
  if (f.e1.norm() < 0.3) f.e1 = Eigen::Vector3d::UnitZ() - f.Z * f.Z.z();
  f.e1.normalize();
  f.e2 = f.Z.cross(f.e1);
  f.p0 = -table.d * f.Z;
  return f;
}

// Uniform doubles in [a, b) from a std::mt19937: bit for bit the numbers that
// std::uniform_real_distribution<double>(a, b)(rng) gives with libstdc++
// (generate_canonical<double, 53>: two 32-bit words, the first one low, scaled
// by 2^-64, kept below 1), without that template's two long-double logarithms
// per call, which were a third of the estimator's instructions (4000 filling-
// rate samples per object). Test: FillRateSamplerDrawsWhatTheStandardDistributionDraws.
class UniformSampler {
 public:
  explicit UniformSampler(std::uint32_t seed) : rng_(seed) {}
  double operator()(double a, double b) {
    const double lo = static_cast<double>(rng_() - std::mt19937::min());
    const double hi = static_cast<double>(rng_() - std::mt19937::min());
    double unit = (lo + hi * 4294967296.0) / 18446744073709551616.0;  // / 2^64: exact
    if (__builtin_expect(unit >= 1.0, 0)) unit = std::nextafter(1.0, 0.0);
    return unit * (b - a) + a;
  }

 private:
  std::mt19937 rng_;
};

// The filling rate's K_T points in the unit cube for one seed, made once per
// frame and shared by every object (read only, so also by the threads of a
// WorkerPool): the Halton sequence of bases 2, 3, 5 from index 1, shifted
// (Cranley-Patterson) by the first three draws of UniformSampler(seed); see
// halton_unit (cluster_geometry.hpp) for why a sequence and not draws. Every
// object uses the same points, and making them per object (three radical
// inverses per point) was a third of a 20-object frame's estimation
// instructions. Test FillPointsAreTheShiftedHaltonSequence.
class FillPoints {
 public:
  FillPoints(std::uint32_t seed, int count);
  std::uint32_t seed() const { return seed_; }
  int size() const { return static_cast<int>(points_.size()); }
  // Point k (0-based: the sequence's index k + 1), each coordinate in [0, 1).
  const std::array<double, 3>& operator[](int k) const { return points_[static_cast<std::size_t>(k)]; }

 private:
  std::uint32_t seed_;
  std::vector<std::array<double, 3>> points_;
};

// estimate_object() with the frame's shared filling-rate points (made from
// config.fill_seed and config.fill_samples): what the public estimate_object()
// gives, exactly.
ObjectEstimate estimate_object(const Cluster& cluster, const Plane& table, const EstimatorConfig& config,
                               std::uint32_t id, const FillPoints& fill_points);

// Warns when a cloud's depths look like millimetres. Returns the median |z| of a sample.
double median_abs_depth(const CloudView& cloud, std::size_t max_samples = 4096);

// For cells given in ascending order on a grid of width x height (row-major),
// whether each lies on the grid's outer ring (u or v first or last): what
// u = k % width, v = k / width then the four compares give, without two
// divisions per cell (a row cursor follows the ascending cells).
std::vector<unsigned char> on_grid_border(const std::vector<std::uint32_t>& ascending_cells, int width, int height);

// Touching objects (merge_check.cc): the top-view analysis of one cluster.
// part_of_point: 0..parts-1 per point (all 0 when not split). allow_split =
// split_touching; footprint_reliable = the cluster is not cut by the image
// border or the crop (then its footprint shape says nothing).
struct MergeAnalysis {
  std::vector<int> part_of_point;
  int parts = 1;
  bool merged_suspected = false;
  std::string reason;  // which criteria fired, with their numbers (empty: none)
  // The footprint criterion apart: its notch may be a part hidden by another
  // cluster (the caller checks, it knows the other clusters).
  bool footprint_suspected = false;
  std::vector<Eigen::Vector3f> notch_ccs;  // centres of the uncovered squares, CCS, at the cluster's top
  double cell_m = 0;                       // the top-view raster cell
  // Disjoint flat tops at one height apart: the gap between them may be a part
  // of one top hidden by another cluster (an object lying across it; the caller
  // checks). tops_only: no other criterion raised merged_suspected.
  bool tops_only = false;
  std::vector<Eigen::Vector3f> tops_gap_ccs;  // empty cells between the tops, CCS, at the tops' height
  std::size_t tops_gap_seen_cells = 0;        // cells between the tops seen lower than them (a valley)
};
// Share of the notch points hidden from the camera (at the CCS origin) by a point
// of `others`: a point nearer to the camera within the angle a cell subtends.
double occluded_fraction(const std::vector<Eigen::Vector3f>& notch_ccs, const std::vector<const Cluster*>& others,
                         double cell_m);
// The same as occluded_fraction() over every cluster but one, for all clusters
// of a frame at once: their points binned by direction from the camera, so a
// notch point's ray meets only the points near it instead of every point of
// every other cluster (which cost notch points x cluster points: 60 % of the
// instructions of a cluttered mOSD frame). Exactly the same result: the bins
// only skip points that cannot pass the test (tested against occluded_fraction).
class OccluderIndex {
 public:
  explicit OccluderIndex(const std::vector<Cluster>& clusters);
  double occluded_fraction(const std::vector<Eigen::Vector3f>& notch_ccs, std::size_t skip_cluster, double cell_m) const;

 private:
  struct Entry {
    Eigen::Vector3f q;
    std::uint32_t cluster;
  };
  static constexpr int kBins = 200;             // per axis over [-1, 1] of the unit direction's x and y
  static constexpr double kBin = 2.0 / kBins;   // bin size in unit-vector coordinates
  std::vector<std::uint32_t> start_;            // CSR over 2 hemispheres (unit z >= 0, < 0) x kBins x kBins
  std::vector<Entry> entries_;
  std::vector<Entry> unbinned_;                 // at the camera centre or not finite: always tested
  float min_range_ = 0;
};
MergeAnalysis analyse_merge(const std::vector<Eigen::Vector3f>& points, const Plane& table, const SegmenterConfig& c,
                            bool allow_split, bool footprint_reliable);

// One surface or two, the test every pass that joins clusters of the organized
// grid makes (occlusion_join.cc across an occluder, surface_fragment.cc across a
// contact): one set, so the passes agree on what "the same surface" means.
namespace same_surface {
// Two ends of one face: their normals within this angle (the normal of a 7 x 7
// patch carries a few degrees of noise at 1.5 m on a Kinect-class sensor).
constexpr double kMaxNormalAngleDeg = 20.0;
// Enough evidence: at least this many lines (walks across a gap, or contact
// pixels) coplanar...
constexpr int kMinLines = 3;
// ... and a clear majority of all of them: two objects side by side whose faces
// happen to line up give about half.
constexpr double kMinConsistentFraction = 0.6;
// Colour: two pieces whose mean chromaticities differ by more than this many
// times the larger of their own spreads are two objects (a plain red box and a
// plain blue one). A printed carton spreads widely and is never split by it.
constexpr double kChromaSpreads = 3.0;
}  // namespace same_surface

// Occluded objects seen in pieces (occlusion_join.cc): clusters of the
// organized working grid (W x H points, label = cluster per grid pixel, -1
// none) that are pieces of one surface seen across a nearer occluder. rgb: 3
// bytes per grid pixel, or empty. Returns the group (lowest cluster id) of each
// cluster; reasons[i] gets why cluster i was joined. table (when known): two
// ends parallel to it are compared by their heights above it (see the .cc).
std::vector<int> join_occluded_parts(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                     const std::vector<std::int32_t>& label, int clusters,
                                     const std::vector<std::uint8_t>& rgb, const SegmenterConfig& c,
                                     std::vector<std::string>* reasons, const Plane* table = nullptr);

// Shared by the passes over the organized working grid (occlusion_join.cc):
// each cluster's mean chromaticity, its pixel count and its spread (rgb: 3 bytes
// per grid pixel; all zero when empty), and the normal (PCA of the 7 x 7 pixels
// of cluster l around (u, v), oriented to the camera; false: too few pixels).
void cluster_chromaticity(const std::vector<std::int32_t>& label, int clusters, const std::vector<std::uint8_t>& rgb,
                          std::vector<Eigen::Vector3d>& chroma_of, std::vector<int>& chroma_n, std::vector<double>& spread);
bool grid_patch_normal(int W, int H, const std::vector<Eigen::Vector3f>& pts, const std::vector<std::int32_t>& label,
                       int u, int v, std::int32_t l, Eigen::Vector3d& n);
// cluster_chromaticity's figures for one cluster at a time, computed the first
// time a join asks for them (surface_fragment.cc): the fragment, band and resting
// joins compare the colours of a few candidate pairs, not of every cluster.
// `pix`: the cluster's grid pixels, ascending (the whole-grid pass's order, so
// every sum is the same bit for bit); n_px: the grid's size.
struct LazyChroma {
  LazyChroma(int clusters, const std::vector<std::uint8_t>& rgb, std::size_t n_px);
  void ensure(int l, const std::vector<std::size_t>& pix);
  const std::vector<std::uint8_t>& rgb;
  bool colour;  // rgb holds 3 bytes a grid pixel
  std::vector<Eigen::Vector3d> chroma_of;
  std::vector<int> chroma_n;
  std::vector<double> spread;
  std::vector<char> done;
  std::vector<Eigen::Vector3d> scratch;  // ensure's per-pixel chromaticities
};
// The unit eigenvector of the smallest eigenvalue of a symmetric positive
// semi-definite 3 x 3 matrix (a patch covariance: only its lower triangle is
// read), in closed form (occlusion_join.cc): the smallest root of the
// characteristic cubic by Newton's method, the vector from the cofactors of
// (cov - lambda I). Where the two smallest eigenvalues are too close for that
// (a relative gap under 1e-3: the vector is ill-defined, a line or a blob of
// points) and on non-finite input it is Eigen's iterative solver's column 0.
// Either sign. Within 1e-8 rad of the iterative solver's vector
// (internals_test.cc); false where that solver fails.
bool smallest_eigenvector(const Eigen::Matrix3d& cov, Eigen::Vector3d& n);
// The first u' >= u of a grid row (W labels, -1 none) from which the next 8
// labels are not all -1: the walks over a whole label grid skip the unlabelled
// pixels (most of a frame) 8 at a time and test the rest one by one as before.
inline int skip_unlabelled(const std::int32_t* row, int u, int W) {
  for (; u + 8 <= W; u += 8) {
    std::uint64_t w[4];
    std::memcpy(w, row + u, sizeof w);
    if ((w[0] & w[1] & w[2] & w[3]) != ~std::uint64_t{0}) break;  // all bits set: all four pairs -1
  }
  return u;
}

// Tops split by an object resting on them (resting_join.cc): clusters of the
// organized working grid (as join_occluded_parts) that are pieces of one flat
// top parallel to the table with an object resting on that top between them
// (none of it below the top), no line between them seeing past the top, colour
// and the touching-objects analysis agreeing. Returns the group of each
// cluster; reasons[c] says why c was joined.
// `cells`, when given: the grid cells, ascending, outside which no pixel is
// labelled (segment.cc's object points); the passes over the labelled pixels
// visit these instead of the whole grid, in the same order.
std::vector<int> join_resting_split_tops(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                         const std::vector<std::int32_t>& label, int clusters,
                                         const std::vector<std::uint8_t>& rgb, const Plane& table,
                                         const SegmenterConfig& c, std::vector<std::string>* reasons,
                                         const std::vector<std::uint32_t>* cells = nullptr);

// Surface fragments (surface_fragment.cc): clusters of the organized working
// grid (as join_occluded_parts) that touch another within cluster_tolerance_m
// on the same surface (coplanar across the contact), a seam of noise having cut
// them apart, and whose union the touching-objects analysis keeps as one object
// and colour does not separate. Returns the group of each cluster; reasons[c]
// says why c was joined.
// `cells`: as join_resting_split_tops'.
std::vector<int> join_surface_fragments(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                        const std::vector<std::int32_t>& label, int clusters,
                                        const std::vector<std::uint8_t>& rgb, const Plane& table,
                                        const SegmenterConfig& c, std::vector<std::string>* reasons,
                                        const std::vector<std::uint32_t>* cells = nullptr);
// The row pass of its contact filter: for each pixel (u, v) of a W x H label
// grid (-1 none), the least and the greatest label >= 0 among the pixels
// u - half .. u + half of its row (clipped to the grid), or INT32_MAX and -1
// when there is none. What the direct scan of the 2 half + 1 pixels gives; the
// scan runs only within `half` pixels of a change of value along the row (a
// pixel deeper inside a run of one value sees that run alone). run_end, when
// given: for each pixel, the column one past the end of its run (one label, or
// none) along its row.
void row_label_range(int W, int H, const std::int32_t* label, int half, std::int32_t* lo, std::int32_t* hi,
                     std::int32_t* run_end = nullptr);

// Side-wall fragments (side_wall.cc): clusters of the organized working grid
// (as join_occluded_parts) that are steep pieces of another cluster's side,
// under its top. Returns the group of each cluster: its host, or itself;
// reasons[host] gets why each wall was joined.
std::vector<int> attach_side_walls(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                   const std::vector<std::int32_t>& label, int clusters, const Plane& table,
                                   const SegmenterConfig& c, std::vector<std::string>* reasons);

// Unorganized clouds (segment.cc, regrid.hpp): whether segment() gives `cloud`
// an image grid first; the clusters of a segmentation of grid.cloud as input
// indices (ascending), with the grid's stats; the warning of a refusal.
bool wants_regrid(const CloudView& cloud, const SegmenterConfig& config);
void map_to_input(const RegriddedCloud& grid, Segmentation& seg);
void note_refusal(const RegridStats& stats, std::vector<std::string>& warnings);

// The PCL classic chain (segment_pcl.cc).
Segmentation segment_pcl_classic(const CloudView& cloud, const SegmenterConfig& config, StageTiming* timing);
// Input indices of its clusters (nearest clustered point within the leaf); not part of the timing.
void assign_input_indices(const CloudView& cloud, const SegmenterConfig& config, Segmentation& seg);

}  // namespace vacgrasp::perception::detail

namespace vacgrasp::perception {
// The cloud without the pixels find_mixed_pixels() rejects (mixed_pixels.cc): `cloud`
// itself when the filter is off, the cloud unorganized or nothing is rejected; else a
// view of `storage`, a copy with those pixels NaN. `rejected` = their number.
CloudView without_mixed_pixels(const CloudView& cloud, const MixedPixelFilterConfig& config,
                               std::vector<float>& storage, std::size_t& rejected);
}  // namespace vacgrasp::perception
