// The occlusion join's same-surface test on the organized working grid of
// test_scene.hpp (libs/perception/src/occlusion_join.cc, detail::join_occluded_parts):
// a camera 1 m above the table looking straight down, two tops left and right
// of a taller occluder between them.
#include <cmath>
#include <initializer_list>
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
  // Left piece 0 (columns 4-21), right piece 1 (38-55), rows 20-39; occluder 2
  // (columns 22-37, rows 10-49) 0.15 m tall: the gap is 16 pixels (8 cm).
  static vg_test::SplitTop pieces(double right_height_m) { return {4, 22, 38, 56, 20, 40, 0.05, right_height_m}; }
  void occluder() { top(22, 38, 10, 50, 0.15, 2); }
  // The pieces tilted by tilt_deg along u, 5 cm high 2 pixels in from the
  // occluder (columns 19 and 40).
  void tilted_pieces(double tilt_deg) {
    tilted_top(4, 22, 20, 40, 0.05, 19, tilt_deg, 0);
    tilted_top(38, 56, 20, 40, 0.05, 40, tilt_deg, 1);
  }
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
  sc.tilted_pieces(15.0);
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
  sc.stamp(Scene::pieces(0.08));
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
  sc.tilted_pieces(30.0);
  sc.occluder();
  const std::vector<int> g = sc.groups(true);
  EXPECT_NE(g[0], g[1]);
}

TEST(OcclusionJoinGrid, PiecesWhoseWholeSpanTheOccluderHidesJoinWithTheTableAround) {
  // The occluder hides every row of both pieces: each line between them crosses
  // the occluder, none sees the table (one object behind it).
  Scene sc;
  sc.stamp(Scene::pieces(0.05));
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
  sc.stamp(vg_test::SplitTop{4, 22, 38, 56, 20, 50, 0.05});
  sc.stamp(vg_test::FlatTop{22, 38, 10, 26, 0.15, 2});
  sc.table_around();
  std::vector<std::string> reasons(3);
  const std::vector<int> g = vd::join_occluded_parts(Scene::W, Scene::H, sc.pts, sc.label, 3, sc.rgb,
                                                     vp::SegmenterConfig{}, &reasons, &sc.table);
  EXPECT_NE(g[0], g[1]) << reasons[0];
}

namespace {

// The camera looking at the table 50 deg off its normal (a cell camera's
// oblique view): the table through the centre pixel's ray at 1 m, its normal
// tilted about the image's x axis, so a top recedes from the camera up the
// image. Each pixel's point is where its ray (5 mm per pixel at 1 m) meets the
// plane parallel to the table at the given height.
struct ObliqueScene : vg_test::GridScene {
  static constexpr double kTiltDeg = 50.0;
  // The tops, then the table on every pixel left.
  explicit ObliqueScene(std::initializer_list<vg_test::FlatTop> tops) {
    const double t = kTiltDeg * M_PI / 180.0;
    table.normal = Eigen::Vector3d(0, -std::sin(t), -std::cos(t));
    table.d = std::cos(t);
    for (const vg_test::FlatTop& f : tops) top_at(f.u0, f.u1, f.v0, f.v1, f.height_m, f.label);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (!std::isfinite(pts[static_cast<std::size_t>(v) * W + u].x())) top_at(u, u + 1, v, v + 1, 0.0, -1);
  }
  void top_at(int u0, int u1, int v0, int v1, double height_m, int l) {
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) {
        const Eigen::Vector3d ray(0.005 * (u - 30), 0.005 * (v - 30), 1.0);
        const double range_along = (height_m - table.d) / table.normal.dot(ray);
        set(u, v, (range_along * ray).cast<float>(), l);
      }
  }
  std::vector<int> groups() const {
    std::vector<std::string> reasons(3);
    return vd::join_occluded_parts(W, H, pts, label, 3, rgb, vp::SegmenterConfig{}, &reasons, &table);
  }
};

}  // namespace

TEST(OcclusionJoinGrid, ObliqueTopAcrossATallerOccluderWhoseFarTopIsBeyondItsRangeJoins) {
  // One top 5 cm high seen in two pieces, near (rows 40-55) and far (rows 3-14),
  // a box 10 cm high in front of its middle (rows 15-39) over the pieces' whole
  // width. Seen 50 deg off the table's normal, the occluder's top recedes: its
  // rows above ~27 are farther from the camera than the near piece's edge, so
  // a walk measured against that edge's range stops on them. Against the plane
  // of the near piece's top they are nearer (an occluder) and the walk reaches
  // the far piece at the same height; no line between the pieces sees the table.
  const std::vector<int> g =
      ObliqueScene({{10, 50, 40, 56, 0.05, 0}, {10, 50, 3, 15, 0.05, 1}, {10, 50, 15, 40, 0.10, 2}}).groups();
  EXPECT_EQ(g[0], g[1]);
  EXPECT_NE(g[0], g[2]);  // not the occluder
}

TEST(OcclusionJoinGrid, ObliqueBoxStandingBeyondTheOccluderWithTheTableBesideItStaysApart) {
  // The same view, but the far top is another box of the same height standing
  // past the near box's hidden far edge (the test56 case): it reaches right of
  // the occluder (columns 44-53), where the table is seen between it and the
  // near box (columns 10-43). About 30 % of the lines between the pieces see
  // that table, the rest cross the occluder only: under the majority that
  // refuses two boxes beside each other, but one object would show its own top
  // there, and a join only the top-plane walk supports must not see through.
  const std::vector<int> g =
      ObliqueScene({{10, 44, 40, 56, 0.05, 0}, {30, 54, 3, 15, 0.05, 1}, {10, 44, 15, 40, 0.10, 2}}).groups();
  EXPECT_NE(g[0], g[1]);
  EXPECT_NE(g[0], g[2]);
}
