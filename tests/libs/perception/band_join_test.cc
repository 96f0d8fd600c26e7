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

// What every band test runs on its grid: clusters 0 and 1 are the pieces of a
// top, cluster 2 the box between them.
struct BandGrid : vg_test::GridScene {
  int count(int l) const { return static_cast<int>(std::count(label.begin(), label.end(), l)); }
  // The pass under test.
  std::vector<int> hand_back(std::vector<std::string>* reasons) {
    return vd::hand_back_top_bands(W, H, pts, label, 3, rgb, table, vp::SegmenterConfig{}, reasons);
  }
  // Premise (the code before this pass): no other join puts the pieces together.
  void expect_no_other_join(const char* resting_premise) const {
    std::vector<std::string> before(3);
    const std::vector<int> rest =
        vd::join_resting_split_tops(W, H, pts, label, 3, rgb, table, vp::SegmenterConfig{}, &before);
    EXPECT_NE(rest[0], rest[1]) << resting_premise;
    const std::vector<int> frag =
        vd::join_surface_fragments(W, H, pts, label, 3, rgb, table, vp::SegmenterConfig{}, &before);
    EXPECT_NE(frag[0], frag[1]) << "premise: the pieces do not touch";
  }
  // The pass hands the box's strip of the top (columns 24-39, strip_rows rows,
  // row strip_v among them) back to the pieces, which join; its reasons.
  std::vector<std::string> expect_strip_handed_back(int strip_rows, int strip_v, const char* join_message) {
    std::vector<std::string> reasons(3);
    const int box_before = count(2);
    const std::vector<int> g = hand_back(&reasons);
    EXPECT_EQ(g[0], g[1]) << join_message;
    EXPECT_NE(g[0], g[2]) << "the leaning box stays an object of its own";
    EXPECT_EQ(count(2), box_before - 16 * strip_rows)
        << "the strip (16 x " << strip_rows << " pixels) left the box's cluster";
    EXPECT_EQ(label[static_cast<std::size_t>(strip_v) * W + 30], 0) << "a strip pixel is the top's now";
    EXPECT_EQ(label[static_cast<std::size_t>(10) * W + 30], 2) << "the box's face stays the box's";
    return reasons;
  }
  // The pass leaves the pieces apart and the box's cluster as it was.
  void expect_apart() {
    const int box_before = count(2);
    std::vector<std::string> reasons(3);
    const std::vector<int> g = hand_back(&reasons);
    EXPECT_NE(g[0], g[1]);
    EXPECT_EQ(count(2), box_before);
  }
};

// The organized grid of test_scene.hpp (camera 1 m above the table, looking
// straight down, 5 mm per pixel). Clusters 0 and 1: the flat object's top at
// 5 cm in two pieces (columns 10-23 and 40-49, rows 15-44). Cluster 2: the
// leaning box over columns 24-39: its face at
// 17 cm on rows 0-29, the strip of the top it took on rows 30-44 at strip_m,
// and its foot down to the table on rows 50-59 (it stands on the table).
struct Scene : BandGrid {
  explicit Scene(double strip_m, int strip_v0 = 30) {
    stamp(vg_test::SplitTop{10, 24, 40, 50, 15, 45, 0.05});
    stamp({{24, 40, 0, strip_v0, 0.17, 2}, {24, 40, strip_v0, 45, strip_m, 2}});
    wall(24, 40, 50, 10, 0.2, 0.05, 2);
    table_around();
  }
};

// A board lying tilted under a leaning box (band56b; mOSD test56's object 11
// under box 12): the board's top rises along x at tilt_deg, height
// 0.06 + tan(tilt) x, 1.3-10.7 cm at 25 deg. Clusters 0 and 1: its two pieces
// (columns 10-23 and 40-49, rows 15-44). Cluster 2: the box over columns
// 24-39, its face at 20 cm on rows 0-(strip_v0-1), the strip it took on rows
// strip_v0-44 at strip_off_m above the board's plane (0: on it), its foot down
// to the table on rows 50-59.
struct TiltedScene : BandGrid {
  double slope;
  double board_m(int u) const { return 0.06 + slope * 0.005 * (u - 30); }
  void board(int u0, int u1, int v0, int v1, double off_m, int l) {
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) top(u, u + 1, v, v + 1, board_m(u) + off_m, l);
  }
  explicit TiltedScene(double tilt_deg, double strip_off_m = 0.0, int strip_v0 = 30)
      : slope(std::tan(tilt_deg * M_PI / 180.0)) {
    board(10, 24, 15, 45, 0.0, 0);
    board(40, 50, 15, 45, 0.0, 1);
    top(24, 40, 0, strip_v0, 0.20, 2);
    board(24, 40, strip_v0, 45, strip_off_m, 2);
    wall(24, 40, 50, 10, 0.2, 0.05, 2);
  }
};

// Two front faces of one vertical plane y = 0.1 (heights 17.5-3 cm down the
// rows 15-44), columns 10-23 and 40-49, and a box between them whose cluster
// holds a strip of that plane (rows 30-44) while its rest (rows 0-29) is 5 cm
// nearer: the tilted case's geometry turned upright.
struct FrontFaceScene : BandGrid {
  void face(int u0, int u1, int v0, int v1, double y_m, int l) {
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u)
        set(u, v, {0.005f * (u - 30), static_cast<float>(y_m), static_cast<float>(1.0 - (0.25 - 0.005 * v))}, l);
  }
  FrontFaceScene() {
    face(10, 24, 15, 45, 0.1, 0);
    face(40, 50, 15, 45, 0.1, 1);
    face(24, 40, 0, 30, 0.05, 2);
    face(24, 40, 30, 45, 0.1, 2);
  }
};

}  // namespace

TEST(BandJoin, AStripOfATopInALeaningBoxsClusterGoesBackAndThePiecesJoin) {
  Scene s(0.05);
  s.expect_no_other_join("premise: the box stands on the table, so the resting join leaves the pieces apart");
  const std::vector<std::string> reasons = s.expect_strip_handed_back(15, 40, "the two pieces of the top join");
  EXPECT_NE(reasons[1], "");
}

TEST(BandJoin, AStripAboveTheTopsPlaneStaysWithTheBoxAndThePiecesApart) {
  // The box's lower part 3 cm above the pieces' plane: not the top's strip.
  Scene(0.08).expect_apart();
}

TEST(BandJoin, AThirdTopOfTheSameHeightBetweenThemIsNotABand) {
  // Most of the middle cluster lies on the plane (a third box of one height,
  // rows 5-44, with a little of it higher): it is no strip of the others' top.
  Scene(0.05, 5).expect_apart();
}

TEST(BandJoin, PiecesOfTwoColoursStayApart) {
  Scene s(0.05);
  s.paint({{0, {200, 40, 40}}, {1, {40, 40, 200}}, {2, {60, 160, 60}}});
  std::vector<std::string> reasons(3);
  const std::vector<int> g = s.hand_back(&reasons);
  EXPECT_NE(g[0], g[1]);
}

TEST(BandJoin, AStripOfATiltedTopInALeaningBoxsClusterGoesBackAndThePiecesJoin) {
  // The strip is narrow (rows 40-44), as in test56 where box 12's cluster took
  // a band of 12-80 working-grid pixels along its lower edge: the box's 7 x 7
  // patches at the contact hold its face too, so the surface-fragment pass
  // finds no coplanar contact (a wide strip it would take into the box).
  TiltedScene s(25.0, 0.0, 40);
  // A wooden board under a blue box; the strip the box's cluster took is the
  // board's colour, so the box's cluster is not the board's colour (the
  // surface-fragment pass's colour test keeps it apart from the pieces; in
  // a grey grid that pass takes the coplanar strip, the pieces with it, into
  // the box's cluster, since no flat top of the tilted board shows
  // analyse_merge two objects).
  const Eigen::Vector3i board(170, 120, 70), box(40, 60, 190);
  s.paint({{0, board}, {1, board}, {2, box}});
  for (int v = 40; v < 45; ++v)
    for (int u = 24; u < 40; ++u) {
      const std::size_t k = static_cast<std::size_t>(v) * Scene::W + u;
      const int wobble = static_cast<int>((k * 7919) % 41) - 20;
      for (int ch = 0; ch < 3; ++ch) s.rgb[3 * k + ch] = static_cast<std::uint8_t>(board[ch] + wobble);
    }
  // Premise: the code before band56b.
  s.expect_no_other_join("premise: the resting join leaves the pieces apart");
  const std::vector<std::string> reasons = s.expect_strip_handed_back(5, 42, "the two pieces of the tilted top join");
  EXPECT_NE(reasons[1].find("tilted"), std::string::npos) << reasons[1];
}

TEST(BandJoin, TwoCoplanarFrontFacesWithABoxBetweenThemStayApart) {
  // A vertical plane is a side face, not a top (its normal 90 deg off the table's).
  FrontFaceScene().expect_apart();
}

TEST(BandJoin, TwoTiltedBoardsOfOnePlaneWithAnObjectBetweenThemOffThePlaneStayApart) {
  // The object between them holds no band of their plane (its lower part 3 cm above it).
  TiltedScene(25.0, 0.03).expect_apart();
}

TEST(BandJoin, AThirdTiltedBoardOfThePlaneBetweenThemIsNotABand) {
  // Most of the middle cluster lies on the plane (rows 5-44): a third board, no strip of the others.
  TiltedScene(25.0, 0.0, 5).expect_apart();
}
