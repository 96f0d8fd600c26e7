// A band of one top held by another cluster (docs/perception.md, "A band of a
// top held by the object leaning on it").
//
// A box leaning on a flat object (its lower edge on the object's top, its foot
// on the table) covers the middle of that top in the image; where the box's
// lower face meets the top the clustering sees no depth step, so the box's
// cluster takes the strip of the top along the contact and the top is left in
// two pieces, the strip between them. No join sees them as one: they do not
// touch (the surface-fragment pass), the leaning box stands on the table (the
// resting join's object rests on the top), and the strip is at the top's own
// depth (the occlusion join's gap pixels are in front of the hidden surface).
// The evidence that the strip is the top's, and the pieces one object:
//  - ONE TOP: pieces A and B both have a flat top parallel to the table (the
//    resting join's test), at one height (within ransac_distance_m), colours
//    not clearly different (the shared same-surface test), and they are not
//    next to each other (kNextToPx): only the band separates them;
//  - THE BAND LIES ON IT: the pixels of a third cluster R within
//    ransac_distance_m of that height form a connected set (8-neighbour) next
//    to both A and B (within kNextToPx, the crease pixels the clustering may
//    drop on each side);
//  - THE REST OF R DOES NOT: R's top rises above the plane by more than
//    cluster_tolerance_m, the median distance of R's other pixels to the plane
//    is more than cluster_tolerance_m, and the band is the smaller part of R. A
//    leaning or resting object touches a top along a line (its edge or its
//    underside's curve); it does not hold a plane strip of the top, so a strip
//    of R on A's and B's plane between them is theirs;
//  - where the cloud has colour, the band's chromaticity is the pieces' (the
//    same-surface test), and the union is one object for the touching-objects
//    analysis.
// Then the band goes to the pieces and they join. Every length is the
// segmenter's own tolerance or the sensor's noise band.
#include <algorithm>
#include <cmath>
#include <functional>
#include <memory>
#include <numeric>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "band_join.hpp"

namespace vacgrasp::perception::detail {

namespace {

using same_surface::kChromaSpreads;
using same_surface::kMaxNormalAngleDeg;
// A flat top needs a normal, and a band a size: at least this many points (the
// 7 x 7 patch of the other passes holds 12 of 49).
constexpr std::size_t kMinPoints = 12;
// Image neighbourhood (working-grid pixels) in which two clusters are next to
// each other: the crease pixels the clustering dilates by one and may drop on
// each side (resting_join.cc).
constexpr int kNextToPx = 2;

// Mean chromaticity (r, g, b over their sum) of some grid pixels; false
// without colour.
bool chroma_of_pixels(const std::vector<std::uint8_t>& rgb, const std::vector<std::size_t>& pix, Eigen::Vector3d& out) {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::size_t k : pix) {
    const Eigen::Vector3d c(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]);
    const double s = c.sum();
    if (s <= 0) continue;
    sum += c / s;
    ++n;
  }
  if (n == 0) return false;
  out = sum / n;
  return true;
}


// --- Tilted tops (band56b) ---------------------------------------------------
// A top "nearer the table's normal than a side face's": the plane's normal
// within 45 deg of the table normal, half way between a top (0 deg) and a
// side face (90 deg). A box lying tilted under another is tilted by far less
// (a top is graspable from above up to about that tilt); a vertical front face
// is 90 deg off and never passes.
constexpr double kMaxTopTiltDeg = 45.0;
// The fit of the plane and the pieces' residuals use at most this many pixels
// of each piece, an even stride over its pixel list (deterministic): a plane
// is fixed by a few hundred points to far below the sensor's noise, and the
// pass must not cost the pieces' whole pixel count per candidate pair.
constexpr std::size_t kMaxFitPixels = 150;
// Trimming rounds of the plane fit (each refits to the points nearer the
// plane than max(band, median)): a side face caught in a piece is outvoted in
// two or three; five leave it out for any piece at least half top.
constexpr int kFitRounds = 5;

// Every stride-th pixel of a list, at most kMaxFitPixels of them.
std::vector<std::size_t> sample_pixels(const std::vector<std::size_t>& pix) {
  const std::size_t stride = std::max<std::size_t>(1, (pix.size() + kMaxFitPixels - 1) / kMaxFitPixels);
  std::vector<std::size_t> out;
  out.reserve(pix.size() / stride + 1);
  for (std::size_t i = 0; i < pix.size(); i += stride) out.push_back(pix[i]);
  return out;
}

double median_of(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// One plane through two pieces' sampled pixels: least squares, refitted to the
// points within max(band, the median residual) of it (trimmed least squares,
// deterministic). False when too few points are left.
// fit_plane (internal.hpp) with only the covariance's lower triangle summed:
// SelfAdjointEigenSolver reads only that triangle (it copies it with
// triangularView<Lower> and zeroes the rest), and each of its six entries is the
// same sum of the same products in the same order, so the plane is fit_plane's
// bit for bit at two thirds of the multiply-adds.
bool fit_plane_lower(const std::vector<Eigen::Vector3f>& pts, Plane& plane) {
  if (pts.size() < 3) return false;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p.cast<double>();
  mean /= static_cast<double>(pts.size());
  double c00 = 0, c10 = 0, c20 = 0, c11 = 0, c21 = 0, c22 = 0;
  for (const auto& p : pts) {
    const Eigen::Vector3d q = p.cast<double>() - mean;
    c00 += q(0) * q(0), c10 += q(1) * q(0), c20 += q(2) * q(0);
    c11 += q(1) * q(1), c21 += q(2) * q(1), c22 += q(2) * q(2);
  }
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  cov(0, 0) = c00, cov(1, 0) = c10, cov(2, 0) = c20, cov(1, 1) = c11, cov(2, 1) = c21, cov(2, 2) = c22;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  if (es.info() != Eigen::Success) return false;
  plane.normal = es.eigenvectors().col(0).normalized();
  plane.d = -plane.normal.dot(mean);
  return true;
}

bool fit_common_plane(const std::vector<Eigen::Vector3f>& pts, const std::vector<std::size_t>& sa,
                      const std::vector<std::size_t>& sb, double band, Plane& plane) {
  std::vector<Eigen::Vector3f> all;
  all.reserve(sa.size() + sb.size());
  for (std::size_t k : sa) all.push_back(pts[k]);
  for (std::size_t k : sb) all.push_back(pts[k]);
  std::vector<Eigen::Vector3f> set;
  std::vector<double> r(all.size());
  std::vector<char> in(all.size(), 1), next(all.size());
  for (int round = 0; round <= kFitRounds; ++round) {
    set.clear();
    for (std::size_t i = 0; i < all.size(); ++i)
      if (in[i]) set.push_back(all[i]);
    if (set.size() < kMinPoints || !fit_plane_lower(set, plane)) return false;
    if (round == kFitRounds) break;
    for (std::size_t i = 0; i < all.size(); ++i) r[i] = std::abs(plane.distance(all[i].cast<double>()));
    const double keep = std::max(band, median_of(r));
    for (std::size_t i = 0; i < all.size(); ++i) next[i] = r[i] <= keep;
    // Converged: the plane is already the fit to the points it keeps, and
    // every later round would refit the same set to the same plane.
    if (next == in) break;
    in.swap(next);
  }
  return true;
}

// A piece lies on the plane: its median distance to it within the band, and
// the normal of its points on the plane (their own least-squares plane) the
// plane's within kMaxNormalAngleDeg. The second test keeps two flat tops at
// two heights apart: a tilted plane through both holds a strip of each, but
// each strip is flat, its normal the table's, not the tilted plane's.
bool piece_on_plane(const std::vector<Eigen::Vector3f>& pts, const std::vector<std::size_t>& sample, const Plane& plane,
                    double band, double cos_normal, double& median_m) {
  std::vector<double> r;
  std::vector<Eigen::Vector3f> on;
  r.reserve(sample.size());
  for (std::size_t k : sample) {
    const double d = std::abs(plane.distance(pts[k].cast<double>()));
    r.push_back(d);
    if (d <= band) on.push_back(pts[k]);
  }
  median_m = median_of(r);
  if (!(median_m <= band)) return false;
  Plane own;
  return on.size() >= kMinPoints && fit_plane_lower(on, own) && std::abs(own.normal.dot(plane.normal)) >= cos_normal;
}
}  // namespace

std::vector<int> hand_back_top_bands(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                     std::vector<std::int32_t>& label, int clusters,
                                     const std::vector<std::uint8_t>& rgb, const Plane& table,
                                     const SegmenterConfig& c, std::vector<std::string>* reasons) {
  std::vector<int> group(static_cast<std::size_t>(clusters));
  std::iota(group.begin(), group.end(), 0);
  if (clusters < 3 || W <= 0 || H <= 0) return group;  // two pieces and the band's cluster
  const double band = c.ransac_distance_m, margin = c.cluster_tolerance_m;
  const double cos_normal = std::cos(kMaxNormalAngleDeg * M_PI / 180.0);
  const std::size_t n_px = static_cast<std::size_t>(W) * H;
  // Heights of the labelled pixels, the only ones read (every index below
  // comes from pix), so the array is not filled first.
  const std::unique_ptr<double[]> height(new double[n_px]);
  std::vector<std::vector<std::size_t>> pix(static_cast<std::size_t>(clusters));
  // Most of the grid is unlabelled: skipped 8 at a time (internal.hpp's
  // skip_unlabelled, as the other joins' walks); the same pixels visited in the
  // same order.
  const int n_cells = static_cast<int>(n_px);
  for (int k = skip_unlabelled(label.data(), 0, n_cells); k < n_cells; k = skip_unlabelled(label.data(), k + 1, n_cells))
    if (label[k] >= 0) {
      height[k] = table.distance(pts[k].cast<double>());
      pix[label[k]].push_back(static_cast<std::size_t>(k));
    }
  std::vector<double> top_m(static_cast<std::size_t>(clusters), 0.0);
  std::vector<bool> flat(static_cast<std::size_t>(clusters), false);
  for (int l = 0; l < clusters; ++l) {
    if (pix[l].empty()) continue;
    // The 98th-percentile height: the value a full sort puts at that rank,
    // which nth_element gives.
    std::vector<double> h;
    h.reserve(pix[l].size());
    for (std::size_t k : pix[l]) h.push_back(height[k]);
    const auto top_rank = h.begin() + static_cast<std::ptrdiff_t>(0.98 * (h.size() - 1));
    std::nth_element(h.begin(), top_rank, h.end());
    top_m[l] = *top_rank;
  }
  // A cluster's flatness matters only in a pair of tops at one height (the
  // pair loop's first test), so the PCA runs only for a cluster with another
  // at its height.
  auto has_height_partner = [&](int l, const std::vector<bool>* need_flat) {
    for (int m = 0; m < clusters; ++m)
      if (m != l && !pix[m].empty() && (!need_flat || (*need_flat)[m]) &&
          !(std::abs(top_m[l] - top_m[m]) > band))  // the pair loop's test, negated as written (NaN included)
        return true;
    return false;
  };
  for (int l = 0; l < clusters; ++l) {
    if (pix[l].empty() || !has_height_partner(l, nullptr)) continue;
    std::vector<std::size_t> top;
    for (std::size_t k : pix[l])
      if (height[k] >= top_m[l] - band) top.push_back(k);
    if (top.size() < kMinPoints) continue;
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (std::size_t k : top) mean += pts[k].cast<double>();
    mean /= static_cast<double>(top.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t k : top) {
      const Eigen::Vector3d d = pts[k].cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    flat[l] = es.info() == Eigen::Success && std::abs(es.eigenvectors().col(0).dot(table.normal)) >= cos_normal;
  }
  // pairs[l]: l is in a pair of flat tops at one height (the first loop's
  // case). No early return when there is none: the tilted loop below judges
  // pairs that are not flat at one height, and reads every piece's next_to.
  std::vector<char> pairs(static_cast<std::size_t>(clusters), 0);
  for (int l = 0; l < clusters; ++l) pairs[l] = flat[l] && has_height_partner(l, &flat);
  // Which clusters are next to which in the image (boundary pixels only), for
  // the clusters either loop may take as a piece (no other list is read).
  std::vector<std::vector<int>> next_to(static_cast<std::size_t>(clusters));
  auto near_label = [&](std::size_t k, std::int32_t want) {
    const int u = static_cast<int>(k % W), v = static_cast<int>(k / W);
    for (int y = std::max(0, v - kNextToPx); y <= std::min(H - 1, v + kNextToPx); ++y)
      for (int x = std::max(0, u - kNextToPx); x <= std::min(W - 1, u + kNextToPx); ++x)
        if (label[static_cast<std::size_t>(y) * W + x] == want) return true;
    return false;
  };
  // Each such cluster's own pixels in scan order (pix[a] is ascending), so
  // each list gets its entries in the order a scan of the whole grid gives.
  // listed[b] == a: b is in next_to[a] already (each a's list is made in one
  // go, so this is the std::find of the list, without the search).
  std::vector<int> listed(static_cast<std::size_t>(clusters), -1);
  for (int a = 0; a < clusters; ++a) {
    // A piece of either loop: a flat top in a pair, or any cluster the tilted
    // loop may take as a piece (at least kMinPoints pixels).
    if (!pairs[a] && pix[a].size() < kMinPoints) continue;
    for (std::size_t k : pix[a]) {
      const int u = static_cast<int>(k % W), v = static_cast<int>(k / W);
      bool boundary = false;
      if (u >= 1 && v >= 1 && u + 1 < W && v + 1 < H) {
        // Away from the grid's edge: the 8 neighbours by offset, no clamping.
        const std::int32_t* up = &label[k - W];
        const std::int32_t* row = &label[k];
        const std::int32_t* down = &label[k + W];
        boundary = up[-1] != a || up[0] != a || up[1] != a || row[-1] != a || row[1] != a || down[-1] != a ||
                   down[0] != a || down[1] != a;
      } else {
        for (int y = std::max(0, v - 1); y <= std::min(H - 1, v + 1) && !boundary; ++y)
          for (int x = std::max(0, u - 1); x <= std::min(W - 1, u + 1); ++x)
            if (label[static_cast<std::size_t>(y) * W + x] != a) boundary = true;
      }
      if (!boundary) continue;
      const int x0 = std::max(0, u - kNextToPx), x1 = std::min(W - 1, u + kNextToPx);
      for (int y = std::max(0, v - kNextToPx); y <= std::min(H - 1, v + kNextToPx); ++y) {
        const std::int32_t* row = &label[static_cast<std::size_t>(y) * W];
        for (int x = x0; x <= x1; ++x) {
          const std::int32_t b = row[x];
          if (b < 0 || b == a || listed[b] == a) continue;
          listed[b] = a;
          next_to[a].push_back(b);
        }
      }
    }
  }

  // Each cluster's chromaticity when a pair first asks for it, from its pixel
  // list (ascending until a hand-back changes it: a hand-back first fixes the
  // figures of the two clusters it changes, so all are the labels' before any
  // band moved, cluster_chromaticity's bit for bit).
  LazyChroma chroma(clusters, rgb, n_px);
  const std::vector<Eigen::Vector3d>& chroma_of = chroma.chroma_of;
  const std::vector<int>& chroma_n = chroma.chroma_n;
  const std::vector<double>& spread = chroma.spread;
  const bool colour = rgb.size() == 3 * pts.size();
  std::vector<std::vector<Eigen::Vector3f>> points;  // built for the first pair that holds a band
  std::function<int(int)> find = [&](int x) { return group[x] == x ? x : group[x] = find(group[x]); };
  std::vector<std::uint8_t> seen(n_px, 0);
  // What both loops ask of a candidate R between pieces a and b once R rises
  // off their plane, and the hand-back when it passes: R's pixels on the plane
  // (off[i]: the signed distance of pix[r][i] to it, the only thing the two
  // loops' planes differ in) in 8-connected sets, those next to both pieces
  // the band; the band the smaller part of R and at least kMinPoints; R's rest
  // off the plane (median distance above cluster_tolerance_m); the band's
  // chromaticity the pieces'; the union one object (analyse_merge). On
  // success the band is relabelled to a, the groups of a and b joined, the
  // point and pixel lists updated, and the figures of the reason returned.
  struct BandFound {
    std::size_t band_px = 0;
    double rest_median_m = 0, band_chroma_m = 0;
  };
  auto hand_back = [&](int a, int b, int r, const std::vector<double>& off, double spread_m, BandFound& found) {
    std::vector<std::size_t> on_plane, band_px;
    for (std::size_t i = 0; i < pix[r].size(); ++i)
      if (std::abs(off[i]) <= band) on_plane.push_back(pix[r][i]);
    if (on_plane.size() < kMinPoints) return false;
    // A bound before the connected sets: R's rest (R without the band, B of
    // its on-plane pixels) has its median |off| above margin only if at most
    // (P - B) / 2 of the rest are within margin (P = R's size; median_of's
    // element (n / 2)). With band <= margin every band pixel is within margin,
    // so the rest has C - B of them (C: all of R's within margin); C - B -
    // (P - B) / 2 does not grow with B, so if it is positive at the largest B
    // the tests below allow (min(on-plane, (P - 1) / 2)), every band fails.
    if (band <= margin) {
      const std::size_t P = pix[r].size();
      const std::size_t b_max = std::min(on_plane.size(), (P - 1) / 2);
      if (b_max < kMinPoints) return false;  // the band-size tests below fail
      std::size_t C = 0;
      for (const double d : off) C += std::abs(d) <= margin ? 1 : 0;
      if (C - b_max > (P - b_max) / 2) return false;
    }
    for (std::size_t k : on_plane) seen[k] = 1;  // 1: on the plane, not yet visited
    for (std::size_t start : on_plane) {
      if (seen[start] != 1) continue;
      std::vector<std::size_t> comp{start};
      seen[start] = 2;
      for (std::size_t i = 0; i < comp.size(); ++i) {
        const int u = static_cast<int>(comp[i] % W), v = static_cast<int>(comp[i] / W);
        for (int y = std::max(0, v - 1); y <= std::min(H - 1, v + 1); ++y)
          for (int x = std::max(0, u - 1); x <= std::min(W - 1, u + 1); ++x) {
            const std::size_t q = static_cast<std::size_t>(y) * W + x;
            if (seen[q] == 1) {
              seen[q] = 2;
              comp.push_back(q);
            }
          }
      }
      bool by_a = false, by_b = false;
      // Only the set's edge pixels are asked (an 8-neighbour off the plane or
      // off the grid): the set's pixel nearest (Chebyshev) to a pixel of a or
      // b is on its edge, as an inner pixel's neighbour towards it is in the
      // set and nearer; so "within kNextToPx of a" is the same answer.
      for (std::size_t k : comp) {
        const int u = static_cast<int>(k % W), v = static_cast<int>(k / W);
        if (u >= 1 && v >= 1 && u + 1 < W && v + 1 < H && seen[k - W - 1] && seen[k - W] && seen[k - W + 1] &&
            seen[k - 1] && seen[k + 1] && seen[k + W - 1] && seen[k + W] && seen[k + W + 1])
          continue;
        by_a = by_a || near_label(k, a);
        by_b = by_b || near_label(k, b);
        if (by_a && by_b) break;
      }
      if (by_a && by_b) band_px.insert(band_px.end(), comp.begin(), comp.end());
    }
    for (std::size_t k : on_plane) seen[k] = 0;
    if (band_px.size() < kMinPoints || 2 * band_px.size() >= pix[r].size()) return false;
    // The rest of R is off the plane. (R's distances are those of labelled,
    // hence finite, points: the flat loop's `<= margin` and the tilted loop's
    // `!(> margin)` were one test.)
    std::sort(band_px.begin(), band_px.end());
    std::vector<double> rest;
    for (std::size_t i = 0; i < pix[r].size(); ++i)
      if (!std::binary_search(band_px.begin(), band_px.end(), pix[r][i])) rest.push_back(std::abs(off[i]));
    const double rest_median_m = median_of(rest);
    if (!(rest_median_m > margin)) return false;
    // The band's colour is the pieces'.
    Eigen::Vector3d band_chroma;
    double band_chroma_m = 0;
    if (colour && chroma_n[a] > 0 && chroma_n[b] > 0 && chroma_of_pixels(rgb, band_px, band_chroma)) {
      const Eigen::Vector3d pieces = (chroma_n[a] * chroma_of[a] + chroma_n[b] * chroma_of[b]) / (chroma_n[a] + chroma_n[b]);
      band_chroma_m = (band_chroma - pieces).norm();
      if (band_chroma_m > kChromaSpreads * spread_m) return false;
    }
    // The union must be one object for the touching-objects analysis.
    const int ra = find(a), rb = find(b);
    if (points.empty()) {
      points.resize(static_cast<std::size_t>(clusters));
      for (std::size_t k = 0; k < n_px; ++k)
        if (label[k] >= 0) points[find(label[k])].push_back(pts[k]);
    }
    std::vector<Eigen::Vector3f> both = points[ra];
    both.insert(both.end(), points[rb].begin(), points[rb].end());
    for (std::size_t k : band_px) both.push_back(pts[k]);
    if (analyse_merge(both, table, c, true, false).parts > 1) return false;
    const int root = std::min(ra, rb), other = std::max(ra, rb);
    group[other] = root;
    points[root].swap(both);
    points[other].clear();
    // The band leaves R's points (rebuilt without it) and pixel list.
    chroma.ensure(a, pix[a]);
    chroma.ensure(r, pix[r]);
    for (std::size_t k : band_px) label[k] = a;
    std::vector<std::size_t> kept_r;
    for (std::size_t k : pix[r])
      if (!std::binary_search(band_px.begin(), band_px.end(), k)) kept_r.push_back(k);
    pix[r].swap(kept_r);
    pix[a].insert(pix[a].end(), band_px.begin(), band_px.end());
    const int rr = find(r);
    points[rr].clear();
    for (int l = 0; l < clusters; ++l)
      if (find(l) == rr)
        for (std::size_t k : pix[l]) points[rr].push_back(pts[k]);
    found.band_px = band_px.size();
    found.rest_median_m = rest_median_m;
    found.band_chroma_m = band_chroma_m;
    return true;
  };
  for (int a = 0; a < clusters; ++a) {
    if (!flat[a]) continue;
    for (int b = a + 1; b < clusters; ++b) {
      if (!flat[b] || std::abs(top_m[a] - top_m[b]) > band) continue;
      if (find(a) == find(b)) continue;
      // Separated only by the band: pieces that touch each other have a seam
      // of their own between them (the fragment pass's case, or two objects).
      if (std::find(next_to[a].begin(), next_to[a].end(), b) != next_to[a].end()) continue;
      const double h = 0.5 * (top_m[a] + top_m[b]);
      chroma.ensure(a, pix[a]);
      chroma.ensure(b, pix[b]);
      const double chroma_m = colour && chroma_n[a] > 0 && chroma_n[b] > 0 ? (chroma_of[a] - chroma_of[b]).norm() : 0.0;
      const double spread_m = std::max(spread[a], spread[b]);
      if (chroma_m > 0 && chroma_m > kChromaSpreads * spread_m) continue;  // two colours: two objects
      for (int r : next_to[a]) {
        if (r == b || std::find(next_to[b].begin(), next_to[b].end(), r) == next_to[b].end()) continue;
        if (find(r) == find(a) || find(r) == find(b)) continue;
        if (top_m[r] <= h + margin) continue;  // R does not rise off the plane: not a leaning object
        std::vector<double> off;  // R's pixels' heights above the plane of the tops
        off.reserve(pix[r].size());
        for (std::size_t k : pix[r]) off.push_back(height[k] - h);
        BandFound found;
        if (!hand_back(a, b, r, off, spread_m, found)) continue;
        if (reasons) {
          std::ostringstream why;
          why.precision(2);
          why << "pieces of one top with a band of it (" << found.band_px
              << " px on their plane) in a leaning object's cluster, the rest of that cluster " << found.rest_median_m
              << " m off it";
          if (colour) why << ", chromaticity difference " << chroma_m << " / band " << found.band_chroma_m << " vs spread " << spread_m;
          why << "; ";
          (*reasons)[b] += why.str();
        }
        break;
      }
    }
  }

  // Tilted tops (band56b): an object lying tilted under another, its top in
  // two pieces with the other's band between them. The pieces' 98th
  // percentiles are not one height and their top bands not one horizontal
  // plane, so the loop above never pairs them; the same evidence is asked of
  // one plane fitted to both pieces together: each piece lies on it (median
  // distance within ransac_distance_m, the sensor's noise band that every
  // plane test of the segmenter uses), it is a top (kMaxTopTiltDeg), R rises
  // above it by more than cluster_tolerance_m, R's pixels on it form a
  // connected band next to both pieces, the smaller part of R, and R's rest is
  // off it. Pairs the loop above judged (both flat at one height) are left to it.
  const double cos_top = std::cos(kMaxTopTiltDeg * M_PI / 180.0);
  for (int a = 0; a < clusters; ++a) {
    if (pix[a].size() < kMinPoints) continue;
    for (int b = a + 1; b < clusters; ++b) {
      if (pix[b].size() < kMinPoints) continue;
      if (flat[a] && flat[b] && std::abs(top_m[a] - top_m[b]) <= band) continue;  // the horizontal case, above
      if (find(a) == find(b)) continue;
      if (std::find(next_to[a].begin(), next_to[a].end(), b) != next_to[a].end()) continue;
      // A candidate R before the plane fit: the R loop's tests that do not
      // depend on the plane, and hand_back's (at least kMinPoints band pixels,
      // fewer than half of R's: R has more than 2 kMinPoints). Without one the
      // loop below finds nothing, so the fit is not made.
      bool any_r = false;
      for (int r : next_to[a])
        any_r = any_r || (r != b && pix[r].size() > 2 * kMinPoints &&
                          std::find(next_to[b].begin(), next_to[b].end(), r) != next_to[b].end() &&
                          find(r) != find(a) && find(r) != find(b));
      if (!any_r) continue;
      chroma.ensure(a, pix[a]);
      chroma.ensure(b, pix[b]);
      const double chroma_m = colour && chroma_n[a] > 0 && chroma_n[b] > 0 ? (chroma_of[a] - chroma_of[b]).norm() : 0.0;
      const double spread_m = std::max(spread[a], spread[b]);
      if (chroma_m > 0 && chroma_m > kChromaSpreads * spread_m) continue;  // two colours: two objects
      const std::vector<std::size_t> sa = sample_pixels(pix[a]), sb = sample_pixels(pix[b]);
      Plane plane;
      if (!fit_common_plane(pts, sa, sb, band, plane)) continue;
      if (plane.normal.dot(table.normal) < 0) {  // its normal up, as the table's
        plane.normal = -plane.normal;
        plane.d = -plane.d;
      }
      if (plane.normal.dot(table.normal) < cos_top) continue;  // a side face, not a top
      double med_a = 0, med_b = 0;
      if (!piece_on_plane(pts, sa, plane, band, cos_normal, med_a) ||
          !piece_on_plane(pts, sb, plane, band, cos_normal, med_b))
        continue;
      for (int r : next_to[a]) {
        if (r == b || std::find(next_to[b].begin(), next_to[b].end(), r) == next_to[b].end()) continue;
        if (find(r) == find(a) || find(r) == find(b) || pix[r].size() < kMinPoints) continue;
        std::vector<double> up;
        up.reserve(pix[r].size());
        for (std::size_t k : pix[r]) up.push_back(plane.distance(pts[k].cast<double>()));
        {
          // R does not rise off it: its 98th percentile (the element at rank
          // i98 of the sorted distances) within the margin, i.e. more than
          // i98 of its pixels within it; counted, not sorted (R may be the
          // largest cluster of the frame, and is met once per pair).
          const std::size_t i98 = static_cast<std::size_t>(0.98 * (up.size() - 1));
          const auto low = static_cast<std::size_t>(std::count_if(up.begin(), up.end(), [&](double d) { return d <= margin; }));
          if (low > i98) continue;
        }
        BandFound found;
        if (!hand_back(a, b, r, up, spread_m, found)) continue;
        if (reasons) {
          std::ostringstream why;
          why.precision(2);
          why << "pieces of one tilted top (" << std::acos(std::min(1.0, plane.normal.dot(table.normal))) * 180.0 / M_PI
              << " deg; pieces " << med_a << " / " << med_b << " m median off one plane) with a band of it ("
              << found.band_px << " px) in a leaning object's cluster, the rest of that cluster " << found.rest_median_m
              << " m off it";
          if (colour) why << ", chromaticity difference " << chroma_m << " / band " << found.band_chroma_m << " vs spread " << spread_m;
          why << "; ";
          (*reasons)[b] += why.str();
        }
        break;
      }
    }
  }
  for (int i = 0; i < clusters; ++i) group[i] = find(i);
  return group;
}

}  // namespace vacgrasp::perception::detail
