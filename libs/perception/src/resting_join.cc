// Tops split by an object resting on them (docs/perception.md, "Tops split by
// a resting object").
//
// A can lying across a flat box, a bowl standing on it: the object resting on
// the top hides a strip of it, and the clustering sees the rest of the top as
// two (or more) pieces with the resting object between them. The occlusion
// join (occlusion_join.cc) cannot join them: where the resting object touches
// the top there is no depth step (its underside is ON the top), so no walk
// starts from that edge, and a walk from the far piece meets the resting
// object's contact at the top's own depth, which fails its "every gap pixel in
// front of the hidden surface" test. The evidence that pieces A and B are one
// top, and not two objects:
//  - ONE TOP: both have a flat top parallel to the table (the PCA normal of
//    their top points, the points within ransac_distance_m of their
//    98th-percentile height, within kMaxNormalAngleDeg of the table's), at one
//    height (the two top heights within ransac_distance_m, the sensor's height
//    noise: two ends parallel to the table are compared by their heights, as
//    the occlusion join does), and no step between them (the medians of their
//    top points within half that band: two boxes side by side under one box
//    resting across both);
//  - each piece next to some cluster resting at that height (several objects
//    may rest side by side across the top, each touching one piece only);
//  - RESTING between them: the image lines between A's and B's top pixels
//    cross a cluster that rests at that height (its 2nd-percentile height at
//    least the top height minus ransac_distance_m: none of it reaches below the
//    top, so it stands on the top, not on the table in front of the pieces or
//    between two boxes), or pixels without a point (its shadow), or points of
//    no cluster above the top whose nearest clustered pixel is a resting
//    object's (its points the clustering dropped), and nothing
//    else that is not A or B: no other object in front (the occlusion join's
//    case) and no open surface (A and B touch: the surface-fragment pass's
//    case). A clear majority (kMinConsistentFraction, at least kMinLines) of
//    the lines must do so;
//  - NOT SEEN THROUGH: one convex top holds the straight segment between any
//    two of its points, so a pixel on the image line between them sees the top
//    or something nearer. A pixel farther than that segment by more than
//    cluster_tolerance_m (the table between two boxes of one height that the
//    resting object covers only partly) proves them apart; more than
//    kMaxSeenThroughFraction of the lines with one refuse the pair;
//  - where the cloud has colour, no clear colour difference (the shared
//    same-surface test), and the union is one object for the touching-objects
//    analysis (no flat tops at two heights it would split).
// Every length is the segmenter's own tolerance or the sensor's noise band,
// every angle a normal's noise, so the rule holds for any depth camera and range.
#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <memory>
#include <numeric>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "internal.hpp"

namespace vacgrasp::perception::detail {

namespace {

using same_surface::kChromaSpreads;
using same_surface::kMaxNormalAngleDeg;
using same_surface::kMinConsistentFraction;
using same_surface::kMinLines;
// Lines between two pieces of one convex top see nothing past it: the top
// hides what is below it on every line, so any line that sees farther is
// evidence of two objects; 2 % (5 of 256 lines) allows for a mixed pixel of
// noise at the resting object's edge.
constexpr double kMaxSeenThroughFraction = 0.02;
// Two pieces of one top: their median top heights within this many
// ransac_distance_m (the per-point noise band) of each other; see the pair loop.
constexpr double kMaxTopStepBands = 0.5;
// Pixels sampled from each piece's top (spread over it in scan order), every
// pair of them a line: 16 x 16 = 256 lines per candidate pair.
constexpr std::size_t kSamples = 16;
// A flat top needs a normal: at least this many top points (the 7 x 7 patch of
// the other passes holds 12 of 49).
constexpr std::size_t kMinTopPoints = 12;
// Image neighbourhood (working-grid pixels) in which a piece and the resting
// object are next to each other: the crease pixels the clustering dilates by
// one and may drop on each side.
constexpr int kNextToPx = 2;
// How far (working-grid pixels) an unclustered point's nearest clustered pixel
// is looked for: twice kNextToPx, a dropped crease band on both sides.
constexpr int kNearestPx = 2 * kNextToPx;

using Pixels = std::vector<std::pair<int, int>>;  // (u, v)

struct Piece {
  double top_m = 0, bottom_m = 0;  // 98th- and 2nd-percentile heights above the table
  double top_median_m = 0;         // the median height of its top pixels
  bool flat_top = false;           // a top parallel to the table
  Pixels top;                      // its top pixels, scan order
};

}  // namespace

std::vector<int> join_resting_split_tops(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                         const std::vector<std::int32_t>& label, int clusters,
                                         const std::vector<std::uint8_t>& rgb, const Plane& table,
                                         const SegmenterConfig& c, std::vector<std::string>* reasons,
                                         const std::vector<std::uint32_t>* cells) {
  std::vector<int> group(static_cast<std::size_t>(clusters));
  std::iota(group.begin(), group.end(), 0);
  if (clusters < 3 || W <= 0 || H <= 0) return group;  // two pieces and what rests on them
  const double band = c.ransac_distance_m, margin = c.cluster_tolerance_m;
  const double cos_normal = std::cos(kMaxNormalAngleDeg * M_PI / 180.0);
  auto at = [&](int u, int v) -> const Eigen::Vector3f& { return pts[static_cast<std::size_t>(v) * W + u]; };
  auto lab = [&](int u, int v) { return label[static_cast<std::size_t>(v) * W + u]; };

  // Each cluster's heights, top and bottom. Every labelled pixel's height is
  // kept for the top pixels' pass below (computed once); the two percentiles
  // are the values a full sort puts at their ranks, which nth_element gives.
  // Read for labelled pixels only (from pix below), so not filled first.
  const std::unique_ptr<double[]> height_of(new double[label.size()]);
  std::vector<std::vector<double>> heights(static_cast<std::size_t>(clusters));
  // Each cluster's pixels in scan order: the passes below visit one cluster's
  // pixels in the order a scan of the whole grid visits them.
  std::vector<std::vector<std::size_t>> pix(static_cast<std::size_t>(clusters));
  // (The grid's size and data in locals: the push_backs' stores may alias the
  // vector, which the loop would read again for every pixel.)
  const std::size_t n_px = label.size();
  const std::int32_t* const grid = label.data();
  auto take = [&](std::size_t k) {
    if (grid[k] >= 0) {
      heights[grid[k]].push_back(height_of[k] = table.distance(pts[k].cast<double>()));
      pix[grid[k]].push_back(k);
    }
  };
  // (The ascending cells that may be labelled, when given: the same pixels in
  // the same order as the whole grid's scan, fewer tested.)
  if (cells) {
    for (const std::uint32_t k : *cells) take(k);
  } else {
    for (std::size_t k = 0; k < n_px; ++k) take(k);
  }
  std::vector<Piece> piece(static_cast<std::size_t>(clusters));
  for (int l = 0; l < clusters; ++l) {
    std::vector<double>& h = heights[l];
    if (h.empty()) continue;
    const auto top_rank = h.begin() + static_cast<std::ptrdiff_t>(0.98 * (h.size() - 1));
    const auto bottom_rank = h.begin() + static_cast<std::ptrdiff_t>(0.02 * (h.size() - 1));
    std::nth_element(h.begin(), top_rank, h.end());
    piece[l].top_m = *top_rank;
    std::nth_element(h.begin(), bottom_rank, top_rank);  // bottom_rank <= top_rank
    piece[l].bottom_m = *bottom_rank;
  }
  for (int l = 0; l < clusters; ++l)
    for (std::size_t k : pix[l])
      if (height_of[k] >= piece[l].top_m - band)
        piece[l].top.emplace_back(static_cast<int>(k % static_cast<std::size_t>(W)), static_cast<int>(k / static_cast<std::size_t>(W)));
  for (Piece& p : piece) {
    if (p.top.size() < kMinTopPoints) continue;
    std::vector<double> h;
    h.reserve(p.top.size());
    for (const auto& [u, v] : p.top) h.push_back(height_of[static_cast<std::size_t>(v) * W + u]);
    std::nth_element(h.begin(), h.begin() + static_cast<std::ptrdiff_t>(h.size() / 2), h.end());
    p.top_median_m = h[h.size() / 2];
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& [u, v] : p.top) mean += at(u, v).cast<double>();
    mean /= static_cast<double>(p.top.size());
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (const auto& [u, v] : p.top) {
      const Eigen::Vector3d d = at(u, v).cast<double>() - mean;
      cov += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    p.flat_top = es.info() == Eigen::Success && std::abs(es.eigenvectors().col(0).dot(table.normal)) >= cos_normal;
  }
  // A cluster rests on a top at height h when none of it reaches below h and it
  // rises above h (by the band): an object standing or lying on that top, not a
  // piece of the top itself nor an object standing on the table.
  auto rests_at = [&](std::int32_t l, double h) {
    return l >= 0 && piece[l].bottom_m >= h - band && piece[l].top_m >= h + band;
  };

  // Which clusters each flat-topped cluster is next to in the image: a pair is a
  // candidate only when both are next to one cluster resting at their height.
  std::vector<std::vector<int>> next_to(static_cast<std::size_t>(clusters));
  // A flat top at whose height no cluster rests has no pixel to scan for.
  std::vector<char> any_resting(static_cast<std::size_t>(clusters), 0);
  for (int a = 0; a < clusters; ++a)
    for (int b = 0; b < clusters && piece[a].flat_top && !any_resting[a]; ++b)
      any_resting[a] = b != a && rests_at(b, piece[a].top_m);
  // Nor one that has no flat top at its height to pair with: the pair loop
  // reads a's list only for such a pair (its first test, negated as written).
  for (int a = 0; a < clusters; ++a) {
    bool partner = false;
    for (int b = 0; b < clusters && any_resting[a] && !partner; ++b)
      partner = b != a && piece[b].flat_top && !(std::abs(piece[a].top_m - piece[b].top_m) > band);
    any_resting[a] = partner;
  }
  // listed[b] == a: b is in next_to[a] already (each a's list is made in one
  // go, so this is the std::find of the list, without the search).
  std::vector<int> listed(static_cast<std::size_t>(clusters), -1);
  for (int a = 0; a < clusters; ++a) {
    if (!any_resting[a]) continue;
    for (std::size_t k : pix[a]) {
      const int u = static_cast<int>(k % static_cast<std::size_t>(W)), v = static_cast<int>(k / static_cast<std::size_t>(W));
      // Only a boundary pixel of a (another label or none among its 8
      // neighbours) needs the window: a pixel of b within kNextToPx of an inner
      // pixel of a is as near to a boundary pixel between them. Exact, cheaper.
      bool boundary = false;
      if (u >= 1 && v >= 1 && u + 1 < W && v + 1 < H) {  // the 8 neighbours by offset (the band join's test)
        const std::int32_t* up = grid + k - W;
        const std::int32_t* row = grid + k;
        const std::int32_t* down = grid + k + W;
        boundary = up[-1] != a || up[0] != a || up[1] != a || row[-1] != a || row[1] != a || down[-1] != a ||
                   down[0] != a || down[1] != a;
      } else {
        for (int y = std::max(0, v - 1); y <= std::min(H - 1, v + 1) && !boundary; ++y)
          for (int x = std::max(0, u - 1); x <= std::min(W - 1, u + 1); ++x)
            if (lab(x, y) != a) boundary = true;
      }
      if (!boundary) continue;
      const int x0 = std::max(0, u - kNextToPx), x1 = std::min(W - 1, u + kNextToPx);
      for (int y = std::max(0, v - kNextToPx); y <= std::min(H - 1, v + kNextToPx); ++y) {
        const std::int32_t* row = grid + static_cast<std::size_t>(y) * W;
        for (int x = x0; x <= x1; ++x) {
          const std::int32_t b = row[x];
          if (b < 0 || b == a || listed[b] == a || !rests_at(b, piece[a].top_m)) continue;
          listed[b] = a;
          next_to[a].push_back(b);
        }
      }
    }
  }

  // The label of the clustered pixel nearest to (x, y) within kNearestPx
  // (ring by ring, Chebyshev distance), or -1.
  auto nearest_label = [&](int x, int y) -> std::int32_t {
    for (int r = 1; r <= kNearestPx; ++r)
      for (int yy = y - r; yy <= y + r; ++yy)
        for (int xx = x - r; xx <= x + r; ++xx) {
          if (std::max(std::abs(xx - x), std::abs(yy - y)) != r || xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
          if (lab(xx, yy) >= 0) return lab(xx, yy);
        }
    return -1;
  };
  // One image line from a top pixel of A to one of B: 0 resting between them
  // only, 1 something else between them, 2 seen through.
  auto line_kind = [&](int ua, int va, int ub, int vb, std::int32_t a, std::int32_t b, double top_m) {
    const Eigen::Vector3d p = at(ua, va).cast<double>(), pq = at(ub, vb).cast<double>() - p;
    const int n = std::max(std::abs(ub - ua), std::abs(vb - va));
    bool rest = false, other = false;
    // Step s's pixel is (ua, va) + lround(s * (ub - ua, vb - va) / n), rounded
    // half away from zero. In integers: round(s |d| / n) = floor((2 s |d| + n) /
    // (2 n)), kept as a quotient and a remainder that grow by 2 |d| a step (at
    // most one carry: |d| <= n). The same pixels as lround of the double
    // quotient: that quotient is exact when s d / n is a half-integer, and
    // otherwise at least 1 / (2 n) from one, far beyond its rounding error.
    const int adu = std::abs(ub - ua), adv = std::abs(vb - va), sx = ub < ua ? -1 : 1, sy = vb < va ? -1 : 1;
    int qx = 0, rx = n, qy = 0, ry = n;
    for (int s = 1; s < n; ++s) {
      rx += 2 * adu, ry += 2 * adv;
      if (rx >= 2 * n) rx -= 2 * n, ++qx;
      if (ry >= 2 * n) ry -= 2 * n, ++qy;
      const int x = ua + sx * qx, y = va + sy * qy;
      const Eigen::Vector3f& q = at(x, y);
      if (!std::isfinite(q.x())) continue;  // a shadow or a hole says nothing
      const std::int32_t l = lab(x, y);
      if (l == a || l == b) continue;
      // The segment's point on this pixel's ray (seen_through in occlusion_join.cc).
      const Eigen::Vector3d seen = q.cast<double>();
      const double range = seen.norm();
      if (!(range > 0)) continue;
      const Eigen::Vector3d ray = seen / range, across = pq.cross(ray);
      if (across.squaredNorm() > 0) {
        const double t = std::clamp(-p.cross(ray).dot(across) / across.squaredNorm(), 0.0, 1.0);
        if (range > (p + t * pq).dot(ray) + margin) return 2;
      }
      // A point of no cluster at the top's height (within the band) is the top
      // itself: the pixels the clustering dropped along the resting object's
      // contact (a concave seam to the crease split).
      if (l < 0 && std::abs(table.distance(seen) - top_m) <= band) continue;
      // A point of no cluster above the top whose nearest clustered pixel is
      // a resting object's: that object's own point the clustering dropped (a
      // crease band or a veil along its edge), so it rests there too.
      if (l < 0 && table.distance(seen) > top_m + band) {
        const std::int32_t near = nearest_label(x, y);
        if (near >= 0 && rests_at(near, top_m)) {
          rest = true;
          continue;
        }
      }
      if (rests_at(l, top_m)) rest = true;
      else other = true;
    }
    return rest && !other ? 0 : 1;
  };
  auto pick = [](const Pixels& all) {
    Pixels some;
    const std::size_t n = std::min(all.size(), kSamples);
    for (std::size_t i = 0; i < n; ++i) some.push_back(all[(2 * i + 1) * all.size() / (2 * n)]);
    return some;
  };

  // Each cluster's chromaticity when a pair first asks for it (pix[l] is
  // ascending: cluster_chromaticity's figures bit for bit).
  LazyChroma chroma(clusters, rgb, label.size());
  const std::vector<Eigen::Vector3d>& chroma_of = chroma.chroma_of;
  const std::vector<int>& chroma_n = chroma.chroma_n;
  const std::vector<double>& spread = chroma.spread;
  const bool colour = rgb.size() == 3 * pts.size();
  std::vector<std::vector<Eigen::Vector3f>> points;  // built for the first pair that passes the line test
  std::function<int(int)> find = [&](int x) { return group[x] == x ? x : group[x] = find(group[x]); };
  for (int a = 0; a < clusters; ++a) {
    if (!piece[a].flat_top) continue;
    for (int b = a + 1; b < clusters; ++b) {
      if (!piece[b].flat_top || std::abs(piece[a].top_m - piece[b].top_m) > band) continue;
      // A height step between the two tops: two boxes side by side under one
      // resting across both (their top percentiles may still lie within the
      // band of each other). The median of a top's points lies on its surface
      // to a fraction of the per-point noise (12 points or more), so two
      // pieces of one top have medians well within half the band of each
      // other; a step of half the band or more is two tops.
      if (std::abs(piece[a].top_median_m - piece[b].top_median_m) > kMaxTopStepBands * band) continue;
      const double top_m = 0.5 * (piece[a].top_m + piece[b].top_m);
      // Each piece next to some cluster resting at their height: the objects
      // resting on a top may be several side by side (two boxes lying across
      // one flat box, each touching one piece only); the line test below
      // requires that all between the pieces rests on the top.
      auto next_to_resting = [&](int x) {
        return std::any_of(next_to[x].begin(), next_to[x].end(), [&](int r) { return rests_at(r, top_m); });
      };
      if (!next_to_resting(a) || !next_to_resting(b)) continue;
      const int ra = find(a), rb = find(b);
      if (ra == rb) continue;
      chroma.ensure(a, pix[a]);
      chroma.ensure(b, pix[b]);
      const double chroma_m = colour && chroma_n[a] > 0 && chroma_n[b] > 0 ? (chroma_of[a] - chroma_of[b]).norm() : 0.0;
      const double spread_m = std::max(spread[a], spread[b]);
      if (chroma_m > 0 && chroma_m > kChromaSpreads * spread_m) continue;  // two colours: two objects
      int lines = 0, resting = 0, through = 0;
      const Pixels from_a = pick(piece[a].top), from_b = pick(piece[b].top);
      const int all_lines = static_cast<int>(from_a.size() * from_b.size());
      // The pair is refused as soon as the lines left cannot save it (too many
      // seen through, or too few resting even if all the rest were): the tests
      // below would refuse it, and a refused pair's counts are not used.
      bool refused = false;
      for (std::size_t i = 0; i < from_a.size() && !refused; ++i)
        for (std::size_t j = 0; j < from_b.size(); ++j) {
          const int kind = line_kind(from_a[i].first, from_a[i].second, from_b[j].first, from_b[j].second, a, b, top_m);
          ++lines;
          resting += kind == 0 ? 1 : 0;
          through += kind == 2 ? 1 : 0;
          const int best = resting + (all_lines - lines);
          if (through > kMaxSeenThroughFraction * all_lines || best < kMinLines ||
              best < kMinConsistentFraction * all_lines) {
            refused = true;
            break;
          }
        }
      if (refused) continue;
      if (resting < kMinLines || resting < kMinConsistentFraction * lines) continue;
      if (through > kMaxSeenThroughFraction * lines) continue;
      // The union must be one object for the touching-objects analysis.
      if (points.empty()) {
        points.resize(static_cast<std::size_t>(clusters));
        // (Each cluster's pixels in scan order are pix[l]: no scan of the grid.)
        for (int l = 0; l < clusters; ++l) {
          points[l].reserve(pix[l].size());
          for (const std::size_t k : pix[l]) points[l].push_back(pts[k]);
        }
      }
      std::vector<Eigen::Vector3f> both = points[ra];
      both.insert(both.end(), points[rb].begin(), points[rb].end());
      if (analyse_merge(both, table, c, true, false).parts > 1) continue;
      const int root = std::min(ra, rb), other = std::max(ra, rb);
      group[other] = root;
      points[root].swap(both);
      points[other].clear();
      if (reasons) {
        std::ostringstream why;
        why.precision(2);
        why << "pieces of one top split by an object resting on it (" << resting << " of " << lines
            << " lines across it, " << through << " seen through";
        if (colour) why << ", chromaticity difference " << chroma_m << " vs spread " << spread_m;
        why << "); ";
        (*reasons)[b] += why.str();
      }
    }
  }
  for (int i = 0; i < clusters; ++i) group[i] = find(i);
  return group;
}

}  // namespace vacgrasp::perception::detail
