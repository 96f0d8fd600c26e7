// Tops split by an object resting on them (libs/perception/src/resting_join.cc,
// docs/perception.md "Tops split by a resting object"): a flat box with a can
// lying across its top is seen as two top pieces with the can between them.
// Where the can rests on the top there is no depth step (its underside touches
// the top), so the occlusion join's walk neither starts there nor passes its
// in-front test; the two pieces are one top when they lie in one plane parallel
// to the table, the object between them rests on that plane (none of it below
// it), and no line between them sees past that plane.
#include <cmath>
#include <initializer_list>
#include <optional>
#include <string>

#include <gtest/gtest.h>

#include "internal.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
namespace vd = vacgrasp::perception::detail;

namespace {

// The can of Scene::lying_can below, as cluster 2.
struct LyingCan {
  int u0, u1, v0, v1;
  double base_m;
};

// The organized grid of test_scene.hpp (camera 1 m above the table, looking
// straight down, 5 mm per pixel): clusters 0 and 1 are the two top pieces.
struct Scene : vg_test::GridScene {
  Scene() = default;
  // The two pieces, what rests between them (flat tops, then a can as cluster
  // 2), and the table on every pixel left.
  Scene(const vg_test::SplitTop& pieces, std::initializer_list<vg_test::FlatTop> between,
        std::optional<LyingCan> can = std::nullopt) {
    stamp(pieces);
    stamp(between);
    if (can) lying_can(can->u0, can->u1, can->v0, can->v1, can->base_m, 2);
    table_around();
  }
  // A lying can of radius r_m resting on the top at base_m over columns
  // [u0, u1) and rows [v0, v1), its axis along v: its visible surface is the
  // upper half-cylinder (the camera looks straight down).
  void lying_can(int u0, int u1, int v0, int v1, double base_m, int l) {
    const double r = 0.0025 * (u1 - u0), uc = 0.5 * (u0 + u1 - 1);
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) {
        const double x = 0.005 * (u - uc);
        const double h = base_m + r + std::sqrt(std::max(0.0, r * r - x * x));
        set(u, v, {0.005f * (u - 30), 0.005f * (v - 30), static_cast<float>(1.0 - h)}, l);
      }
  }
  std::vector<int> groups(int clusters, std::vector<std::string>* reasons = nullptr) const {
    std::vector<std::string> own(static_cast<std::size_t>(clusters));
    return vd::join_resting_split_tops(W, H, pts, label, clusters, rgb, table, vp::SegmenterConfig{},
                                       reasons ? reasons : &own);
  }
};

// The flat box of the can tests (5 cm high, columns 10-49, rows 15-44) seen in
// two pieces either side of columns 24-39, and that of the lying-box tests
// (3 cm, columns 5-54) either side of columns 20-39.
const vg_test::SplitTop kBoxUnderCan{10, 24, 40, 50, 15, 45, 0.05};
const vg_test::SplitTop kFlatBox{5, 20, 40, 55, 15, 45, 0.03};

}  // namespace

TEST(RestingJoin, TwoPiecesOfATopWithACanLyingAcrossThemAreOneObject) {
  // A 5 cm high box top over columns 10-49, rows 15-44; a can (radius 4 cm)
  // lying on it across rows 10-49, columns 25-38, splits it into two pieces.
  // Along the can's contact (columns 24 and 39) the clustering dropped
  // the top's own pixels (the concave seam between the can and the top, as on
  // the mOSD scans test53 and test62): points of no cluster at the top's height.
  Scene s(kBoxUnderCan, {{24, 25, 15, 45, 0.05, -1}, {39, 40, 15, 45, 0.05, -1}}, LyingCan{25, 39, 10, 50, 0.05});
  // Premise (the code before this pass): no depth step where the can rests, so
  // the occlusion join finds no walk across it, and the pieces do not touch.
  std::vector<std::string> before(3);
  const std::vector<int> occ = vd::join_occluded_parts(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb,
                                                       vp::SegmenterConfig{}, &before, &s.table);
  EXPECT_NE(occ[0], occ[1]) << "premise: the occlusion join leaves the pieces apart";
  const std::vector<int> frag = vd::join_surface_fragments(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                           vp::SegmenterConfig{}, &before);
  EXPECT_NE(frag[0], frag[1]) << "premise: the surface-fragment pass leaves the pieces apart";
  std::vector<std::string> reasons(3);
  const std::vector<int> g = s.groups(3, &reasons);
  EXPECT_EQ(g[0], g[1]) << "the two pieces of the top rejoin";
  EXPECT_NE(g[0], g[2]) << "the can stays an object of its own";
  EXPECT_NE(reasons[0] + reasons[1], "");
}

TEST(RestingJoin, TwoBoxesOfOneHeightWithACanStandingOnTheTableBetweenThemStayApart) {
  // The same layout, but the object between them stands on the table (its
  // side is seen down to the table on the rows outside the boxes): not resting
  // on the tops, so the pieces are two boxes.
  Scene s;
  s.stamp(kBoxUnderCan);
  s.lying_can(24, 40, 10, 50, 0.05, 2);
  for (int u = 24; u < 40; ++u) s.wall(u, u + 1, 50, 10, 0.1, 0.05, 2);  // its side down to the table
  s.table_around();
  const std::vector<int> g = s.groups(3);
  EXPECT_NE(g[0], g[1]);
}

TEST(RestingJoin, TwoBoxesOfOneHeightWithTheTableSeenBetweenThemStayApart) {
  // The can covers the gap between two boxes on rows 15-29 only: below it the
  // table is seen between them, which one top would hide.
  const std::vector<int> g = Scene(kBoxUnderCan, {}, LyingCan{24, 40, 10, 30, 0.05}).groups(3);
  EXPECT_NE(g[0], g[1]);
}

TEST(RestingJoin, PiecesAtTwoHeightsStayApart) {
  // Tops 2 cm apart in height: two objects, whatever rests between them.
  const vg_test::SplitTop pieces{10, 24, 40, 50, 15, 45, 0.05, 0.07};
  const std::vector<int> g = Scene(pieces, {}, LyingCan{24, 40, 10, 50, 0.07}).groups(3);
  EXPECT_NE(g[0], g[1]);
}

TEST(RestingJoin, AFlatBoxWithACanLyingAcrossItsTopStaysOneClusterEndToEnd) {
  // The ray-caster's view (0.9 m, 50 deg elevation, no mixed pixels) of a flat
  // box (25 x 20 x 5 cm) with a can (6 cm across) lying across its middle: the
  // occlusion join already joins this noise-free case (the can's bulge makes a
  // depth step at its near edge); with the resting join after it, segment()
  // still gives the box one cluster and the can another.
  vg_test::Scene sc;
  vg_test::Shape box;
  box.size = {0.25, 0.20, 0.05};
  vg_test::Shape can;
  can.kind = vg_test::Shape::kLyingCylinder;
  can.size = {0.26, 0.06, 0.06};
  can.yaw_rad = M_PI / 2;  // its axis along y: across the box's length
  can.base_z = 0.05;
  sc.shapes = {box, can};
  sc.noise_sigma_at_1m = 0.0015;
  const vp::Cloud cloud = vg_test::render(sc);
  const vp::Segmentation seg = vp::segment(cloud.view(), vp::SegmenterConfig{});
  ASSERT_TRUE(seg.table_found);
  // Each cluster's share of the box's points (below the can's base + 1 cm, world).
  const Eigen::Isometry3d T = sc.T_world_ccs();
  int box_clusters = 0;
  for (const vp::Cluster& c : seg.clusters) {
    std::size_t low = 0;
    for (const auto& p : c.points) low += (T * p.cast<double>()).z() < 0.06 ? 1 : 0;
    if (low * 2 > c.points.size()) ++box_clusters;
  }
  EXPECT_EQ(box_clusters, 1) << seg.clusters.size() << " clusters";
  EXPECT_EQ(seg.clusters.size(), 2u);
}

TEST(RestingJoin, TwoBoxesLyingSideBySideAcrossAFlatBoxEachTouchingOnePieceJoinTheTop) {
  // A flat box 3 cm high over columns 5-54, rows 15-44; two boxes lying side
  // by side across it (columns 20-29 and 30-39, rows 10-49, tops at 7 and
  // 6.5 cm) hide its middle. The left piece touches only the first box, the
  // right piece only the second: no one resting cluster is next to both (the
  // mOSD scan test61's object 5), yet every line between them crosses only
  // what rests on the top.
  const Scene s(kFlatBox, {{20, 30, 10, 50, 0.07, 2}, {30, 40, 10, 50, 0.065, 3}});
  std::vector<std::string> reasons(4);
  const std::vector<int> g = s.groups(4, &reasons);
  EXPECT_EQ(g[0], g[1]) << "the two pieces of the flat box rejoin";
  EXPECT_NE(g[0], g[2]);
  EXPECT_NE(g[0], g[3]);
  EXPECT_NE(g[2], g[3]) << "the two lying boxes stay two";
}

TEST(RestingJoin, TwoBoxesOfOneHeightEachWithItsOwnRestingBoxAndTheTableSeenBetweenThemStayApart) {
  // Guard for the filter above: each box has a box resting on it (next to
  // one piece only, as above), but between the two boxes the table is seen
  // on every line: two objects.
  const std::vector<int> g = Scene(kFlatBox, {{10, 20, 10, 50, 0.07, 2}, {40, 50, 10, 50, 0.065, 3}}).groups(4);
  EXPECT_NE(g[0], g[1]);
}

TEST(RestingJoin, TwoBoxesWithAStepBetweenTheirTopsUnderABoxRestingAcrossBothStayApart) {
  // Two boxes side by side (columns 10-29 at 5 cm, 30-49 at 5.8 cm: a step
  // within the band of one height, as on the mOSD scan test56 at phase 2,0), a
  // box resting across both hides their seam over their whole depth (columns
  // 20-39, rows 10-49): every line between the visible parts crosses only the
  // resting box, and no line sees past them; the step between the tops
  // says two.
  const vg_test::SplitTop pieces{10, 20, 40, 50, 15, 45, 0.05, 0.058};
  const std::vector<int> g = Scene(pieces, {{20, 40, 10, 50, 0.09, 2}}).groups(3);
  EXPECT_NE(g[0], g[1]);
}

TEST(RestingJoin, PointsOfARestingObjectTheClusteringDroppedCountAsResting) {
  // A flat box 3 cm high (columns 5-54, rows 15-44) with a box lying across it
  // (columns 20-39, rows 10-49, top at 7 cm). Along the lying box's middle
  // (columns 28-31) the clustering dropped its points (a crease band or a
  // veil, as s61 found on test61): points of no cluster, 4 cm above the top,
  // whose nearest clustered pixels are the lying box's. They are the resting
  // object's, not something else between the pieces.
  const Scene s(kFlatBox, {{20, 28, 10, 50, 0.07, 2}, {28, 32, 10, 50, 0.07, -1}, {32, 40, 10, 50, 0.07, 2}});
  const std::vector<int> g = s.groups(3);
  EXPECT_EQ(g[0], g[1]) << "the two pieces of the flat box rejoin";
  EXPECT_NE(g[0], g[2]);
}

TEST(RestingJoin, PointsAboveTheTopOfNoObjectNearbyDoNotCountAsResting) {
  // Guard: the same layout, but between the pieces a band of unclustered
  // points above the top (columns 24-35) with no clustered pixel within 4
  // pixels of its middle: nothing says they rest there.
  const std::vector<int> g =
      Scene(kFlatBox, {{20, 24, 10, 50, 0.07, 2}, {24, 36, 10, 50, 0.07, -1}, {36, 40, 10, 50, 0.07, 2}}).groups(3);
  EXPECT_NE(g[0], g[1]);
}
