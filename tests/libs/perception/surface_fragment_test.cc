// Surface fragments (libs/perception/src/surface_fragment.cc, docs/perception.md
// "Surface fragments"): a cluster that touches another within the cluster
// tolerance on one surface (coplanar, or over a clear convex edge) rejoins it;
// a concave crease, a height step the touching-objects analysis splits, or a
// clear colour difference keeps them apart.
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>

#include <gtest/gtest.h>

#include "internal.hpp"
#include "mosd_score.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
namespace vd = vacgrasp::perception::detail;

namespace {

// The grid of test_scene.hpp, grouped by the surface-fragment pass.
struct Scene : vg_test::GridScene {
  std::vector<int> groups(int clusters) const {
    std::vector<std::string> reasons(static_cast<std::size_t>(clusters));
    return vd::join_surface_fragments(W, H, pts, label, clusters, rgb, table, vp::SegmenterConfig{}, &reasons);
  }
};

// VACGRASP_MOSD_DIR overrides the place (a git worktree has no ../shared beside it).
const std::string kMosd = std::getenv("VACGRASP_MOSD_DIR") ? std::getenv("VACGRASP_MOSD_DIR")
                                                            : std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";

}  // namespace

// A strip of a box's top cut off by a seam of noise: same plane, touching: one object.
TEST(SurfaceFragment, APieceOfOneTopCutOffBySeamRejoinsIt) {
  Scene s;
  s.top(10, 40, 10, 40, 0.10, 0);
  s.top(40, 50, 10, 40, 0.10, 1);
  const std::vector<int> g = s.groups(2);
  EXPECT_EQ(g[0], 0);
  EXPECT_EQ(g[1], 0) << "the strip of the same top rejoins it";
}

// A strip of a top (3 rows, 12 mm: too narrow to hold a cup, like a border-cut
// lid piece or a box's near top strip beside the box stacked on it; a wider
// piece is a second top for the merge analysis) with a seam of two dropped
// working-grid rows between it and the rest of the top (the mixed pixels at an
// occluder's edge where the seam meets it), so their facing pixels are 3
// pixels apart: at 4 mm pixel spacing 12 mm in 3-D, within the cluster
// tolerance (15 mm): one surface, they rejoin. The same seam at 6 mm spacing
// (facing pixels 18 mm apart) is not one surface by the clustering's own
// distance: the pieces stay apart.
TEST(SurfaceFragment, AStripOfATopAcrossASeamOfDroppedPixelsWithinTheToleranceRejoins) {
  auto pieces = [](float spacing_m) {
    Scene s;
    for (int v = 10; v < 45; ++v)
      for (int u = 10; u < 50; ++u) {
        if (v == 40 || v == 41) continue;  // the seam: two dropped rows
        s.set(u, v, {spacing_m * (u - 30), spacing_m * (v - 30), 0.90f}, v < 40 ? 0 : 1);
      }
    return s.groups(2);
  };
  EXPECT_EQ(pieces(0.004f)[1], 0) << "facing edges 12 mm apart: one top";
  EXPECT_EQ(pieces(0.006f)[1], 1) << "facing edges 18 mm apart: beyond the cluster tolerance";
}

// A box's top and its front wall meet in a convex edge (normals diverge): the
// faces of one solid, even when the wall came out as a cluster of its own.
TEST(SurfaceFragment, ATopAndTheWallUnderItsConvexEdgeAreOneObject) {
  Scene s;
  s.top(10, 50, 10, 30, 0.10, 0);            // front edge y = -0.005 (row 29)
  s.wall(10, 50, 30, 14, -0.005, 0.098, 1);  // its front wall, 9.8 cm down
  EXPECT_EQ(s.groups(2)[1], 0);
}

// A low box's top against the front wall of a taller box behind it: they meet
// in a concave crease (normals converge), the seam between two objects.
TEST(SurfaceFragment, ATopAgainstATallerBoxsWallIsAConcaveCreaseAndStaysApart) {
  Scene s;
  s.top(10, 50, 30, 50, 0.05, 0);  // the low box's top, y = 0 .. 0.095
  for (int r = 0; r < 14; ++r)      // the taller box's front wall, y = -0.0025, rising from 5.2 cm (row 29) up
    for (int u = 10; u < 50; ++u)
      s.set(u, 29 - r, {0.005f * (u - 30), -0.0025f, static_cast<float>(1.0 - (0.052 + 0.005 * r))}, 1);
  EXPECT_EQ(s.groups(2)[1], 1);
}

// Two boxes of different heights side by side with flush front faces: the
// front faces are one plane across their contact, but the union has flat tops
// at two heights, which the touching-objects analysis splits: two objects.
TEST(SurfaceFragment, BoxesOfTwoHeightsWithFlushFrontFacesStayApart) {
  Scene s;
  s.top(5, 30, 5, 30, 0.10, 0);              // box A: 10 cm
  s.wall(5, 30, 30, 14, -0.005, 0.098, 0);   // its front face, 9.8 .. 3.3 cm
  s.top(30, 55, 5, 30, 0.06, 1);             // box B: 6 cm, its top 4 cm below A's (no contact)
  s.wall(30, 55, 38, 6, -0.005, 0.058, 1);   // its front face in A's front plane, 5.8 .. 3.3 cm
  EXPECT_EQ(s.groups(2)[1], 1) << "the flat tops at 10 and 6 cm are two objects";
}

// Colour: two plain objects of clearly different colours stay apart even on
// one plane; one printed colour (spread) on both pieces does not keep them apart.
TEST(SurfaceFragment, AClearColourDifferenceKeepsCoplanarPiecesApart) {
  {
    Scene s;
    s.top(10, 40, 10, 40, 0.10, 0);
    s.top(40, 50, 10, 40, 0.10, 1);
    s.paint({{0, {200, 40, 40}}, {1, {40, 40, 200}}});
    EXPECT_EQ(s.groups(2)[1], 1) << "red and blue: two objects";
  }
  {
    Scene s;
    s.top(10, 40, 10, 40, 0.10, 0);
    s.top(40, 50, 10, 40, 0.10, 1);
    s.paint({{0, {180, 120, 60}}, {1, {180, 120, 60}}});
    EXPECT_EQ(s.groups(2)[1], 0) << "one colour: one object";
  }
}

// On the real scans: every cluster the pass makes is a union of pieces of ONE
// labelled object (each piece's majority object is the same), and the pass
// reduces the false clusters of the scenes where it joins something.
TEST(SurfaceFragment, MosdFragmentsRejoinOnlyTheirOwnObject) {
  if (!std::filesystem::exists(kMosd)) GTEST_SKIP() << "real data not found at " << kMosd;
  int false_before = 0, false_after = 0, joins = 0;
  for (const std::string name : {"learn22", "test45", "test47", "test53", "test59", "test61"}) {
    const std::string path = kMosd + "/" + name + ".pcd";
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    ASSERT_EQ(labels.size(), cloud.xyz.size() / 3) << name;
    vp::SegmenterConfig off;
    off.join_surface_fragments = false;
    const vp::Segmentation before = vp::segment(cloud.view(), off);
    const vp::Segmentation after = vp::segment(cloud.view(), vp::SegmenterConfig{});
    auto majority = [&](const vp::Cluster& c) {
      std::map<int, std::size_t> n;
      for (std::uint32_t i : c.indices) ++n[labels[i] >= 20 ? labels[i] / 10 : 0];
      int best = 0;
      std::size_t best_n = 0;
      for (const auto& [l, k] : n)
        if (k > best_n) best = l, best_n = k;
      return best;
    };
    std::vector<int> piece_of(labels.size(), -1);
    for (std::size_t c = 0; c < before.clusters.size(); ++c)
      for (std::uint32_t i : before.clusters[c].indices) piece_of[i] = static_cast<int>(c);
    for (const vp::Cluster& c : after.clusters) {
      if (c.merge_reason.find("fragment of one surface") == std::string::npos) continue;
      ++joins;
      std::map<int, int> pieces;  // before-cluster -> its majority object
      for (std::uint32_t i : c.indices)
        if (piece_of[i] >= 0) pieces.emplace(piece_of[i], majority(before.clusters[piece_of[i]]));
      for (const auto& [piece, object] : pieces)
        EXPECT_EQ(object, pieces.begin()->second) << name << ": a piece of object " << object << " joined one of object "
                                                  << pieces.begin()->second;
    }
    auto false_of = [&](const vp::Segmentation& seg) {
      return vg_test::score_segmentation(labels, seg).false_clusters;
    };
    false_before += false_of(before);
    false_after += false_of(after);
  }
  EXPECT_GT(joins, 0);
  EXPECT_LT(false_after, false_before);
}
