// A band of one top held by another cluster (libs/perception/src/band_join.cc):
// a box leaning on a flat object covers the middle of its top; along the box's
// lower edge the clustering sees no depth step and the box's cluster takes a
// strip of the top, leaving two pieces of it with that strip between them. The
// strip lies on the pieces' plane while the rest of the box does not: it goes
// back to the pieces, which join.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "band_join.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
namespace vd = vacgrasp::perception::detail;

namespace {

// The organized grid of test_scene.hpp (camera 1 m above the table, looking
// straight down, 5 mm per pixel). Clusters 0 and 1: the flat object's top at
// 5 cm in two pieces (columns 10-23 and 40-49, rows 15-44). Cluster 2: the
// leaning box over columns 24-39: its face at
// 17 cm on rows 0-29, the strip of the top it took on rows 30-44 at strip_m,
// and its foot down to the table on rows 50-59 (it stands on the table).
struct Scene : vg_test::GridScene {
  explicit Scene(double strip_m, int strip_v0 = 30) {
    top(10, 24, 15, 45, 0.05, 0);
    top(40, 50, 15, 45, 0.05, 1);
    top(24, 40, 0, strip_v0, 0.17, 2);
    top(24, 40, strip_v0, 45, strip_m, 2);
    wall(24, 40, 50, 10, 0.2, 0.05, 2);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (!std::isfinite(pts[static_cast<std::size_t>(v) * W + u].x())) top(u, u + 1, v, v + 1, 0.0, -1);
  }
  int count(int l) const { return static_cast<int>(std::count(label.begin(), label.end(), l)); }
};

}  // namespace

TEST(BandJoin, AStripOfATopInALeaningBoxsClusterGoesBackAndThePiecesJoin) {
  Scene s(0.05);
  // Premise (the code before this pass): no other join puts the pieces together.
  std::vector<std::string> before(3);
  const std::vector<int> rest = vd::join_resting_split_tops(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                            vp::SegmenterConfig{}, &before);
  EXPECT_NE(rest[0], rest[1]) << "premise: the box stands on the table, so the resting join leaves the pieces apart";
  const std::vector<int> frag = vd::join_surface_fragments(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                           vp::SegmenterConfig{}, &before);
  EXPECT_NE(frag[0], frag[1]) << "premise: the pieces do not touch";
  std::vector<std::string> reasons(3);
  const int box_before = s.count(2);
  const std::vector<int> g = vd::hand_back_top_bands(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                     vp::SegmenterConfig{}, &reasons);
  EXPECT_EQ(g[0], g[1]) << "the two pieces of the top join";
  EXPECT_NE(g[0], g[2]) << "the leaning box stays an object of its own";
  EXPECT_EQ(s.count(2), box_before - 16 * 15) << "the strip (16 x 15 pixels) left the box's cluster";
  EXPECT_EQ(s.label[static_cast<std::size_t>(40) * Scene::W + 30], 0) << "a strip pixel is the top's now";
  EXPECT_EQ(s.label[static_cast<std::size_t>(10) * Scene::W + 30], 2) << "the box's face stays the box's";
  EXPECT_NE(reasons[1], "");
}

TEST(BandJoin, AStripAboveTheTopsPlaneStaysWithTheBoxAndThePiecesApart) {
  // The box's lower part 3 cm above the pieces' plane: not the top's strip.
  Scene s(0.08);
  const int box_before = s.count(2);
  std::vector<std::string> reasons(3);
  const std::vector<int> g = vd::hand_back_top_bands(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                     vp::SegmenterConfig{}, &reasons);
  EXPECT_NE(g[0], g[1]);
  EXPECT_EQ(s.count(2), box_before);
}

TEST(BandJoin, AThirdTopOfTheSameHeightBetweenThemIsNotABand) {
  // Most of the middle cluster lies on the plane (a third box of one height,
  // rows 5-44, with a little of it higher): it is no strip of the others' top.
  Scene s(0.05, 5);
  const int box_before = s.count(2);
  std::vector<std::string> reasons(3);
  const std::vector<int> g = vd::hand_back_top_bands(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                     vp::SegmenterConfig{}, &reasons);
  EXPECT_NE(g[0], g[1]);
  EXPECT_EQ(s.count(2), box_before);
}

TEST(BandJoin, PiecesOfTwoColoursStayApart) {
  Scene s(0.05);
  s.paint({{0, {200, 40, 40}}, {1, {40, 40, 200}}, {2, {60, 160, 60}}});
  std::vector<std::string> reasons(3);
  const std::vector<int> g = vd::hand_back_top_bands(Scene::W, Scene::H, s.pts, s.label, 3, s.rgb, s.table,
                                                     vp::SegmenterConfig{}, &reasons);
  EXPECT_NE(g[0], g[1]);
}
