// Surface fragments (docs/perception.md, "Surface fragments").
//
// The crease split cuts the organized grid along concave seams, the seam
// between two objects. On a real scan a seam of noise (a dent of disparity
// steps, a specular patch, the border of a printed label the depth camera sees
// as a small step) can also cut a piece off ONE surface: a wedge of a round
// box's lid, a strip of a carton's top, half of a small lying box. The piece is
// reported as an object of its own although nothing separates it from the rest
// of the surface: on the 31 mOSD scans that is about half of the false clusters.
//
// A cluster F is a fragment of the cluster T when:
//  - they TOUCH: pixels of F within kWindowPx working-grid pixels of a pixel of
//    T (the seam pixels the clustering dropped between them, and the mixed
//    pixels dropped where the seam meets an occluder's edge) at most
//    cluster_tolerance_m apart in 3-D: the distance under which the clustering
//    itself calls two points one surface;
//  - the contact is ONE SURFACE, not a crease: at least kMinContactLines contact
//    pixels with a normal on both sides (PCA of 7 x 7 pixels of each cluster's
//    own pixels) must be coplanar (normals within kMaxNormalAngleDeg, the
//    occlusion join's noise of a 7 x 7 normal at 1.5 m, and the two points on
//    their mean plane within ransac_distance_m, the sensor's height noise) or
//    meet in a clear convex edge (normals diverge: one solid's top and its side
//    wall), and they must be a clear majority (kMinConsistentFraction) of all
//    such contacts. Where two separate solids touch, the visible surface has a
//    concave valley (the seam the crease split cuts): it fails both tests;
//  - the union is ONE OBJECT for the touching-objects analysis (merge_check.cc,
//    analyse_merge with the split allowed): no flat tops at different heights
//    it would split (a flush stack: the upper box's front face is coplanar with
//    the lower box's) and no merged_suspected criterion the two pieces did not
//    already raise on their own (two tops at one height with a groove between:
//    two boxes side by side);
//  - where the cloud has colour, their mean chromaticities do not differ by
//    more than kChromaSpreads times their own spread (the occlusion join's
//    colour test): two plain objects of different colours stay apart.
// Pairs are joined strongest contact first; the analysis runs on the union of
// the groups joined so far. Every length is the segmenter's own tolerance or
// the sensor's noise band, every angle a normal's noise, so the rule holds for
// any depth camera and range; nothing was tuned to a scene.
#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

#include "internal.hpp"

namespace vacgrasp::perception::detail {

namespace {

// Image neighbourhood of a contact, in working-grid pixels: the crease pixels
// the clustering dilates by one and may drop (two on each side of the seam),
// and the veil of mixed pixels the depth camera leaves at an occluder's edge
// where the seam runs into it (one or two on each side): the side-wall pass's
// window (side_wall.cc). The window only bounds the search; the 3-D tolerance
// and the coplanarity below decide, so a wider window joins nothing that is
// farther apart than cluster_tolerance_m (a border-cut lid piece 7.6 mm from
// its lid, a box's near top strip 12 mm from the rest of its top around the
// box stacked on it, both 3 to 4 working pixels apart on the mOSD scans).
constexpr int kWindowPx = 4;
// Normals, enough contact and a clear majority of it coplanar, colour: the
// occlusion join's same-surface test (internal.hpp), one set for both passes.
using same_surface::kChromaSpreads;
using same_surface::kMaxNormalAngleDeg;
using same_surface::kMinConsistentFraction;
constexpr int kMinContactLines = same_surface::kMinLines;
// A clear edge, as the crease split's: (n_p - n_q) . unit(p - q) beyond 0.35, so
// the terraces of disparity quantisation on a curved surface do not count.
constexpr double kClearEdge = 0.35;

struct Contact {
  int lines = 0;       // contact pixels with a normal on both sides
  int consistent = 0;  // of those, coplanar across the contact
};

}  // namespace

LazyChroma::LazyChroma(int clusters, const std::vector<std::uint8_t>& rgb_in, std::size_t n_px)
    : rgb(rgb_in),
      colour(rgb_in.size() == 3 * n_px),
      chroma_of(static_cast<std::size_t>(clusters), Eigen::Vector3d::Zero()),
      chroma_n(static_cast<std::size_t>(clusters), 0),
      spread(static_cast<std::size_t>(clusters), 0.0),
      done(static_cast<std::size_t>(clusters), 0) {}

void LazyChroma::ensure(int l, const std::vector<std::size_t>& pix) {
  if (done[l]) return;
  done[l] = 1;
  if (!colour) return;  // all zero, as cluster_chromaticity leaves them
  // cluster_chromaticity's two passes over this cluster's pixels, in its order
  // (ascending grid index) and with its expressions: the same doubles.
  // (Each pixel's chromaticity is kept from the first pass for the second:
  // the same doubles, one division each instead of two.)
  Eigen::Vector3d& chroma = chroma_of[l];
  int& n = chroma_n[l];
  scratch.clear();
  for (const std::size_t k : pix) {
    const double sum = 1.0 * rgb[3 * k] + rgb[3 * k + 1] + rgb[3 * k + 2];
    if (sum < 30) continue;  // too dark for a chromaticity
    scratch.push_back(Eigen::Vector3d(rgb[3 * k], rgb[3 * k + 1], rgb[3 * k + 2]) / sum);
    chroma += scratch.back();
    ++n;
  }
  if (n == 0) return;
  chroma /= n;
  double s = 0.0;
  for (const Eigen::Vector3d& x : scratch) s += (x - chroma).squaredNorm();
  spread[l] = std::sqrt(s / n);
}

void row_label_range(int W, int H, const std::int32_t* label, int half, std::int32_t* lo, std::int32_t* hi,
                     std::int32_t* run_end) {
  constexpr std::int32_t kNone = std::numeric_limits<std::int32_t>::max();
  if (W <= 0 || H <= 0) return;
  half = std::max(half, 0);
  // A row is runs of one value (a label, or none). A pixel at least `half`
  // pixels inside its run sees that run alone, so its range is the run's
  // label (or none): no scan. The direct scan runs only within `half` pixels of
  // a change of value, the few pixels near an object's edge.
  for (int v = 0; v < H; ++v) {
    const std::int32_t* row = label + static_cast<std::size_t>(v) * W;
    std::int32_t* out_lo = lo + static_cast<std::size_t>(v) * W;
    std::int32_t* out_hi = hi + static_cast<std::size_t>(v) * W;
    auto scan = [&](int u) {
      std::int32_t l_lo = kNone, l_hi = -1;
      for (int x = std::max(0, u - half); x <= std::min(W - 1, u + half); ++x) {
        const std::int32_t l = row[x];
        if (l < 0) continue;
        l_lo = std::min(l_lo, l), l_hi = std::max(l_hi, l);
      }
      out_lo[u] = l_lo, out_hi[u] = l_hi;
    };
    for (int s = 0; s < W;) {
      const std::int32_t l = row[s] < 0 ? -1 : row[s];
      int e = s + 1;
      // (The run of one value as (row[e] < 0 ? -1 : row[e]) == l, one test each.)
      if (l < 0) {
        while (e < W && row[e] < 0) ++e;
      } else {
        while (e < W && row[e] == l) ++e;
      }
      // Run [s, e): its pixels u with s <= u - half and u + half < e, or with
      // the window clipped by the row's end instead, see it alone.
      const int in_s = s == 0 ? 0 : s + half, in_e = e == W ? W : e - half;
      for (int u = s; u < std::min(in_s, e); ++u) scan(u);
      for (int u = in_s; u < in_e; ++u) out_lo[u] = l < 0 ? kNone : l, out_hi[u] = l;
      for (int u = std::max(in_s, in_e); u < e; ++u) scan(u);
      if (run_end) std::fill(run_end + static_cast<std::size_t>(v) * W + s, run_end + static_cast<std::size_t>(v) * W + e, e);
      s = e;
    }
  }
}

std::vector<int> join_surface_fragments(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                        const std::vector<std::int32_t>& label, int clusters,
                                        const std::vector<std::uint8_t>& rgb, const Plane& table,
                                        const SegmenterConfig& c, std::vector<std::string>* reasons,
                                        const std::vector<std::uint32_t>* cells) {
  std::vector<int> group(static_cast<std::size_t>(clusters));
  std::iota(group.begin(), group.end(), 0);
  if (clusters < 2 || W <= 0 || H <= 0) return group;
  const float tol2 = static_cast<float>(c.cluster_tolerance_m * c.cluster_tolerance_m);
  const double cos_normal = std::cos(kMaxNormalAngleDeg * M_PI / 180.0);
  // Pixels with two clusters in their window: the labels' range along each row
  // of the window (row_label_range), so the window scan below reads only the
  // rows that hold another cluster (near contacts, a few % of the pixels), not
  // every row around every cluster pixel. (Every entry is written by
  // row_label_range: no fill first. run_end lets the scans step over a run of
  // one label, or of none, at once.)
  const std::unique_ptr<std::int32_t[]> row_min(new std::int32_t[label.size()]), row_max(new std::int32_t[label.size()]),
      run_end(new std::int32_t[label.size()]);
  row_label_range(W, H, label.data(), kWindowPx, row_min.get(), row_max.get(), run_end.get());
  // Normals of the contact pixels, each computed once (PCA of its 7 x 7 window).
  std::vector<Eigen::Vector3d> normal_cache(label.size());
  std::vector<std::uint8_t> normal_state(label.size(), 0);  // 0 not yet, 1 valid, 2 none
  auto normal_of = [&](int u, int v, Eigen::Vector3d& n) {
    const std::size_t k = static_cast<std::size_t>(v) * W + u;
    if (normal_state[k] == 0)
      normal_state[k] = grid_patch_normal(W, H, pts, label, u, v, label[k], normal_cache[k]) ? 1 : 2;
    n = normal_cache[k];
    return normal_state[k] == 1;
  };
  // Contacts: for each pixel of a, the nearest pixel of every other cluster b
  // within the window and the tolerance; its normals compared on both sides.
  struct Record {
    std::uint32_t k, kb;  // the contact pixel and the other cluster's nearest
  };
  std::vector<std::vector<std::pair<int, int>>> ids_of(static_cast<std::size_t>(clusters));  // lo: (hi, its records)
  std::vector<std::pair<int, int>> pair_of;
  std::vector<std::vector<Record>> records;
  constexpr int kWindow = (2 * kWindowPx + 1) * (2 * kWindowPx + 1);
  const std::int32_t* const grid = label.data();  // (in a local: the loop's stores may alias the vector)
  const std::int32_t* const ends = run_end.get();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * W + u;
      const std::int32_t a = grid[k];
      if (a < 0) {  // a run of unlabelled pixels: to its end at once
        u = ends[k] - 1;
        continue;
      }
      std::int32_t seen[kWindow];
      int best_u[kWindow], best_v[kWindow];
      float best_d2[kWindow];
      int nseen = 0;
      // (A pixel with no other label in its window, the contact filter's
      // "not near a contact", scans no row here and finds nothing.)
      for (int y = std::max(0, v - kWindowPx); y <= std::min(H - 1, v + kWindowPx); ++y) {
        // The row's window holds no label but a's (or none): nothing to find in
        // it (row_min / row_max are its labels' range, exactly).
        const std::size_t yk = static_cast<std::size_t>(y) * W + u;
        if (row_max[yk] < 0 || (row_min[yk] == a && row_max[yk] == a)) continue;
        const std::size_t row = static_cast<std::size_t>(y) * W;
        const int x1 = std::min(W - 1, u + kWindowPx);
        for (int x = std::max(0, u - kWindowPx); x <= x1; ++x) {
          const std::int32_t b = grid[row + x];  // a labelled pixel is a valid point
          if (b < 0 || b == a) {  // a's run or a run of none: the same pixels skipped, at once
            x = ends[row + x] - 1;
            continue;
          }
          const float d2 = (pts[static_cast<std::size_t>(y) * W + x] - pts[k]).squaredNorm();
          if (d2 > tol2) continue;
          int s = 0;
          while (s < nseen && seen[s] != b) ++s;
          if (s == nseen) seen[nseen] = b, best_d2[nseen] = 1e30f, ++nseen;
          if (d2 < best_d2[s]) best_d2[s] = d2, best_u[s] = x, best_v[s] = y;
        }
      }
      // The contact pixel and its nearest pixel of each other cluster, kept per
      // pair; the normals are compared below, pair by pair.
      for (int s = 0; s < nseen; ++s) {
        const int lo = std::min(a, seen[s]), hi = std::max(a, seen[s]);
        std::vector<std::pair<int, int>>& ids = ids_of[lo];
        std::size_t j = 0;
        while (j < ids.size() && ids[j].first != hi) ++j;
        if (j == ids.size()) ids.emplace_back(hi, static_cast<int>(pair_of.size())), pair_of.emplace_back(lo, hi), records.emplace_back();
        const int id = ids[j].second;
        records[id].push_back({static_cast<std::uint32_t>(k),
                               static_cast<std::uint32_t>(static_cast<std::size_t>(best_v[s]) * W + best_u[s])});
      }
    }
  // Each pair's contact lines: a line is a record with a normal on both sides,
  // consistent when coplanar or a clear convex edge. A pair that cannot pass the
  // candidate test below even if all its records still to come were consistent
  // lines is dropped there (its counts are not used; a consistent line is the
  // best a record can add to both tests, so the best case bounds every case).
  std::vector<std::pair<std::pair<int, int>, Contact>> pairs;
  for (std::size_t id = 0; id < records.size(); ++id) {
    Contact e;
    bool dropped = false;
    const std::vector<Record>& rec = records[id];
    for (std::size_t i = 0; i < rec.size(); ++i) {
      const int rest = static_cast<int>(rec.size() - i);
      const int best = e.consistent + rest, best_lines = e.lines + rest;
      if (best < kMinContactLines || best < kMinConsistentFraction * best_lines) {
        dropped = true;
        break;
      }
      const std::size_t k = rec[i].k, kb = rec[i].kb;
      Eigen::Vector3d na, nb;
      if (!normal_of(static_cast<int>(k % W), static_cast<int>(k / W), na)) continue;
      if (!normal_of(static_cast<int>(kb % W), static_cast<int>(kb / W), nb)) continue;
      ++e.lines;
      const Eigen::Vector3d p = pts[k].cast<double>();
      const Eigen::Vector3d q = pts[kb].cast<double>();
      const Eigen::Vector3d nm = (na + nb).normalized();
      const bool coplanar = na.dot(nb) >= cos_normal && std::abs(nm.dot(q - p)) <= c.ransac_distance_m;
      // A clear convex edge (normals diverge, the crease rule's clarity mirrored):
      // one solid's top and side; two solids touching meet in a concave valley.
      const Eigen::Vector3d dpq = (p - q).normalized();
      const bool convex = na.dot(nb) < cos_normal && (na - nb).dot(dpq) > kClearEdge;
      if (coplanar || convex) ++e.consistent;
    }
    if (!dropped && e.consistent >= kMinContactLines && e.consistent >= kMinConsistentFraction * e.lines)
      pairs.emplace_back(pair_of[id], e);
  }
  const bool colour = rgb.size() == 3 * pts.size();
  // Candidate pairs, the strongest contact first (the order is the sort's
  // alone: no two pairs are equal).
  if (pairs.empty()) return group;
  std::sort(pairs.begin(), pairs.end(), [](const auto& x, const auto& y) {
    return x.second.consistent != y.second.consistent ? x.second.consistent > y.second.consistent : x.first < y.first;
  });
  std::vector<std::vector<Eigen::Vector3f>> points(static_cast<std::size_t>(clusters));
  // Each cluster's pixels, ascending, for its chromaticity (computed only for the
  // clusters of candidate pairs: LazyChroma).
  std::vector<std::vector<std::size_t>> pix(static_cast<std::size_t>(clusters));
  // (Over the cells that may be labelled, when given: same points, same order.)
  if (cells) {
    for (const std::uint32_t k : *cells)
      if (label[k] >= 0) points[label[k]].push_back(pts[k]), pix[label[k]].push_back(k);
  } else {
    for (std::size_t k = 0; k < label.size(); ++k)
      if (label[k] >= 0) points[label[k]].push_back(pts[k]), pix[label[k]].push_back(k);
  }
  LazyChroma chroma(clusters, rgb, label.size());
  const std::vector<Eigen::Vector3d>& chroma_of = chroma.chroma_of;
  const std::vector<int>& chroma_n = chroma.chroma_n;
  const std::vector<double>& spread = chroma.spread;
  std::function<int(int)> find = [&](int x) { return group[x] == x ? x : group[x] = find(group[x]); };
  // The analysis of a group's points: one object, and whether it is suspected.
  auto one_object = [&](const std::vector<Eigen::Vector3f>& p) {
    const MergeAnalysis m = analyse_merge(p, table, c, true, false);
    return std::pair<bool, bool>(m.parts <= 1, m.merged_suspected);
  };
  std::map<int, bool> suspected_alone;  // per group root
  auto suspected_of = [&](int root) {
    auto it = suspected_alone.find(root);
    if (it == suspected_alone.end()) it = suspected_alone.emplace(root, one_object(points[root]).second).first;
    return it->second;
  };
  for (const auto& [pair, e] : pairs) {
    const int ca = pair.first, cb = pair.second;
    const int ra = find(ca), rb = find(cb);
    if (ra == rb) continue;
    chroma.ensure(ca, pix[ca]);
    chroma.ensure(cb, pix[cb]);
    const double chroma_m = colour && chroma_n[ca] > 0 && chroma_n[cb] > 0 ? (chroma_of[ca] - chroma_of[cb]).norm() : 0.0;
    const double spread_m = std::max(spread[ca], spread[cb]);
    if (chroma_m > 0 && chroma_m > kChromaSpreads * spread_m) continue;  // two colours: two objects
    std::vector<Eigen::Vector3f> both = points[ra];
    both.insert(both.end(), points[rb].begin(), points[rb].end());
    const auto [single, suspected] = one_object(both);
    if (!single) continue;                                              // tops at two heights: two objects
    if (suspected && !suspected_of(ra) && !suspected_of(rb)) continue;  // the union raises a flag: keep apart
    const int root = std::min(ra, rb), other = std::max(ra, rb);
    group[other] = root;
    points[root].swap(both);
    points[other].clear();
    suspected_alone[root] = suspected;
    if (reasons) {
      std::ostringstream why;
      why.precision(2);
      why << "fragment of one surface rejoined (" << e.consistent << " of " << e.lines << " contact pixels coplanar";
      if (colour) why << ", chromaticity difference " << chroma_m << " vs spread " << spread_m;
      why << "); ";
      (*reasons)[ca == root ? cb : ca] += why.str();
    }
  }
  for (int i = 0; i < clusters; ++i) group[i] = find(i);
  return group;
}

}  // namespace vacgrasp::perception::detail
