// The occlusion join's same-surface test on the organized working grid of
// test_scene.hpp (libs/perception/src/occlusion_join.cc, detail::join_occluded_parts):
// a camera 1 m above the table looking straight down, two tops left and right
// of a taller occluder between them.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "internal.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
namespace vd = vacgrasp::perception::detail;

namespace {

struct Scene : vg_test::GridScene {
  // A top over [u0, u1) x [v0, v1) whose height is height_m at column u_ref and
  // rises by tan(tilt_deg) per metre along u (a patch normal tilted by noise).
  void tilted_top(int u0, int u1, int v0, int v1, double height_m, int u_ref, double tilt_deg, int l) {
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) {
        const double h = height_m + std::tan(tilt_deg * M_PI / 180.0) * 0.005 * (u - u_ref);
        set(u, v, {0.005f * (u - 30), 0.005f * (v - 30), static_cast<float>(1.0 - h)}, l);
      }
  }
  // The table (height 0, no cluster) on every pixel not set yet.
  void table_around() {
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (!std::isfinite(pts[static_cast<std::size_t>(v) * W + u].x())) top(u, u + 1, v, v + 1, 0.0, -1);
  }
  // Left piece 0 (columns 4-21), right piece 1 (38-55), rows 20-39; occluder 2
  // (columns 22-37, rows 10-49) 0.15 m tall: the gap is 16 pixels (8 cm).
  void occluder() { top(22, 38, 10, 50, 0.15, 2); }
  std::vector<int> groups(bool with_table) const {
    std::vector<std::string> reasons(3);
    return vd::join_occluded_parts(W, H, pts, label, 3, rgb, vp::SegmenterConfig{}, &reasons,
                                   with_table ? &table : nullptr);
  }
};

}  // namespace

TEST(OcclusionJoinGrid, TopsAtOneHeightWithTiltedPatchNormalsJoinByTheirHeightAboveTheTable) {
  // Both pieces' patches (2 pixels in from the occluder: columns 19 and 40) at
  // 5 cm above the table, their normals tilted 15 deg the same way: along the
  // mean of the two normals the ends are 0.105 m x sin 15 deg = 27 mm apart,
  // over the band (10 mm + tan 5 deg x 0.105 m = 19 mm); above the table 0 mm.
  Scene sc;
  sc.tilted_top(4, 22, 20, 40, 0.05, 19, 15.0, 0);
  sc.tilted_top(38, 56, 20, 40, 0.05, 40, 15.0, 1);
  sc.occluder();
  const std::vector<int> without_table = sc.groups(false);
  EXPECT_NE(without_table[0], without_table[1]) << "premise: the mean-plane offset refuses the pair";
  const std::vector<int> with_table = sc.groups(true);
  EXPECT_EQ(with_table[0], with_table[1]);
  EXPECT_NE(with_table[0], with_table[2]);  // not the occluder
}

TEST(OcclusionJoinGrid, FlatTopsAtDifferentHeightsBehindAnOccluderStayApart) {
  // Two flat tops 3 cm apart in height (two objects): over the band by the
  // table's measure too.
  Scene sc;
  sc.top(4, 22, 20, 40, 0.05, 0);
  sc.top(38, 56, 20, 40, 0.08, 1);
  sc.occluder();
  for (bool with_table : {false, true}) {
    const std::vector<int> g = sc.groups(with_table);
    EXPECT_NE(g[0], g[1]) << "with table " << with_table;
  }
}

TEST(OcclusionJoinGrid, TiltedFacesAtOneHeightAreNotComparedAboveTheTable) {
  // Ends tilted 30 deg (not tops: a sloping face) at the same height keep the
  // mean-plane test, which refuses them.
  Scene sc;
  sc.tilted_top(4, 22, 20, 40, 0.05, 19, 30.0, 0);
  sc.tilted_top(38, 56, 20, 40, 0.05, 40, 30.0, 1);
  sc.occluder();
  const std::vector<int> g = sc.groups(true);
  EXPECT_NE(g[0], g[1]);
}

TEST(OcclusionJoinGrid, PiecesWhoseWholeSpanTheOccluderHidesJoinWithTheTableAround) {
  // The occluder hides every row of both pieces: each line between them crosses
  // the occluder, none sees the table (one object behind it).
  Scene sc;
  sc.top(4, 22, 20, 40, 0.05, 0);
  sc.top(38, 56, 20, 40, 0.05, 1);
  sc.occluder();
  sc.table_around();
  const std::vector<int> g = sc.groups(true);
  EXPECT_EQ(g[0], g[1]);
  EXPECT_NE(g[0], g[2]);
}

TEST(OcclusionJoinGrid, TwoTopsOfOneHeightWithTheTableSeenBetweenThemStayApart) {
  // Two boxes of one height (rows 20-49) beside a taller one (columns 22-37)
  // that stands between them on rows 10-25 only: the rows 20-25 walk across it
  // from top to top (one plane, so every one of those lines is consistent), but
  // below row 25 the table is seen between them. One convex object would hide
  // the table on every line between its pixels: most of these lines see it.
  Scene sc;
  sc.top(4, 22, 20, 50, 0.05, 0);
  sc.top(38, 56, 20, 50, 0.05, 1);
  sc.top(22, 38, 10, 26, 0.15, 2);
  sc.table_around();
  std::vector<std::string> reasons(3);
  const std::vector<int> g = vd::join_occluded_parts(Scene::W, Scene::H, sc.pts, sc.label, 3, sc.rgb,
                                                     vp::SegmenterConfig{}, &reasons, &sc.table);
  EXPECT_NE(g[0], g[1]) << reasons[0];
}
