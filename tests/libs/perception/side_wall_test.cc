// Side-wall fragments (libs/perception/src/side_wall.cc, docs/perception.md
// "Side-wall fragments"): a steep cluster without a flat top joins the cluster
// whose top it stands under, or the round container whose rim it shares; a wall
// that ends where another object begins (what that object stands on) does not.
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <gtest/gtest.h>

#include "internal.hpp"
#include "mosd_score.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
namespace vd = vacgrasp::perception::detail;

namespace {

// The grid of test_scene.hpp, grouped by the side-wall pass.
struct Scene : vg_test::GridScene {
  std::vector<int> groups(int clusters) const {
    std::vector<std::string> reasons(static_cast<std::size_t>(clusters));
    return vd::attach_side_walls(W, H, pts, label, clusters, table, vp::SegmenterConfig{}, &reasons);
  }
};

// VACGRASP_MOSD_DIR overrides the place (a git worktree has no ../shared beside it).
const std::string kMosd = std::getenv("VACGRASP_MOSD_DIR") ? std::getenv("VACGRASP_MOSD_DIR")
                                                            : std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";

}  // namespace

// The front wall of a box, split off its top (grazing-angle spacing), hangs
// from the top's front edge: it joins the box.
TEST(SideWall, AFragmentUnderABoxTopJoinsThatBox) {
  Scene s;
  s.top(10, 50, 10, 30, 0.10, 0);                 // top at 10 cm, front edge y = -0.005 (row 29)
  s.wall(10, 50, 31, 14, -0.005, 0.098, 1);       // its front wall, 9.8 cm down to 3.3 cm
  const std::vector<int> g = s.groups(2);
  EXPECT_EQ(g[0], 0);
  EXPECT_EQ(g[1], 0) << "the wall under the box's top edge joins the box";
}

// Far from the top's footprint (a wall of something else standing in front of
// the box, 5 cm ahead of its front edge), or rising above the top: apart.
TEST(SideWall, AWallAwayFromTheTopOrAboveItStaysApart) {
  {
    Scene s;
    s.top(10, 50, 10, 30, 0.10, 0);
    s.wall(10, 50, 31, 14, 0.045, 0.098, 1);      // 5 cm in front of the front edge (in y)
    EXPECT_EQ(s.groups(2)[1], 1);
  }
  {
    Scene s;
    s.top(10, 50, 10, 30, 0.10, 0);
    s.wall(10, 50, 31, 20, -0.005, 0.14, 1);      // rises 4 cm above the top
    EXPECT_EQ(s.groups(2)[1], 1);
  }
}

// A tall steep surface (a bottle or can seen from the side) cut by a
// horizontal seam into two walls: the upper band starts where the lower one
// ends and stands on its footprint: one surface, it joins. A wall rising from
// a box's top (something steep standing on it, not the box) stays apart, and
// so does a wall set 3 cm behind the lower wall's line.
TEST(SideWall, AWallContinuingTheWallUnderItAcrossASeamJoinsIt) {
  {
    Scene s;
    s.wall(10, 50, 30, 14, -0.005, 0.20, 0);       // the lower band: 20 cm down to 13.5 cm
    s.wall(10, 50, 26, 4, -0.005, 0.22, 1);        // the upper band: 22 cm down to 20.5 cm
    EXPECT_EQ(s.groups(2)[1], 0) << "the upper band continues the lower one";
  }
  {
    Scene s;
    s.top(10, 50, 10, 26, 0.20, 0);                // a box: top at 20 cm
    s.wall(10, 50, 30, 14, -0.005, 0.20, 0);       // and its front wall
    s.wall(10, 50, 26, 4, -0.005, 0.22, 1);        // a steep thing rising from its top's front edge
    EXPECT_EQ(s.groups(2)[1], 1) << "standing on a top: not the box's wall";
  }
  {
    Scene s;
    s.wall(10, 50, 30, 14, -0.005, 0.20, 0);
    s.wall(10, 50, 26, 4, 0.025, 0.22, 1);         // 3 cm behind the lower wall's plane
    EXPECT_EQ(s.groups(2)[1], 1) << "off the lower wall's footprint";
  }
}

// A box with a second box stacked on its front part, their front faces flush:
// the upper box hides the front strip of the lower one's top, so the lower
// box's front wall hangs 35 mm outside its visible top and touches only the
// upper box in the image. The upper box's points are in front of the lower
// top's plane along their rays: the lower top may continue under them, and the
// wall hanging from that hidden edge joins the lower box. Guards: a wall 30 mm
// beyond where the upper box's rays meet that plane (past the occluder's
// reach), and the wall of a separate lower object under the occluder (its top
// 5 cm below the host's top, not hanging from it), stay apart.
TEST(SideWall, AWallUnderAHiddenPartOfItsHostsTopJoinsTheHost) {
  auto scene = [](double wall_y_m, int occluder_wall_rows, double wall_top_m) {
    Scene s;
    s.top(10, 50, 10, 21, 0.10, 0);                            // the lower box's visible top, y <= -0.05
    s.top(10, 50, 21, 27, 0.15, 1);                            // the stacked box's top at 15 cm
    s.wall(10, 50, 27, occluder_wall_rows, -0.015, 0.15, 1);   // and its front face at y = -0.015
    s.wall(10, 50, 27 + occluder_wall_rows, 12, wall_y_m, wall_top_m, 2);
    return s.groups(3);
  };
  const std::vector<int> hidden = scene(-0.015, 10, 0.10);     // the stacked face ends at 10.5 cm
  EXPECT_EQ(hidden[2], hidden[0]) << "the lower box's front wall, under its hidden top edge, joins it";
  EXPECT_NE(hidden[1], hidden[0]) << "the stacked box stays its own object";
  EXPECT_NE(scene(0.015, 10, 0.10)[2], 0) << "30 mm past the occluder's reach";
  EXPECT_NE(scene(-0.015, 20, 0.05)[2], 0) << "a separate lower object's wall under the occluder";
}

// A cluster in the same place, but BEHIND the top's plane along the rays (a
// low object at 5 cm, its points farther from the camera than the top's plane
// there): it cannot hide the top, so the footprint does not extend under it and
// the wall 35 mm outside the visible top stays apart (the wall rises 5 cm above
// the low object: not its side either).
TEST(SideWall, AClusterBehindTheTopsPlaneDoesNotExtendItsFootprint) {
  Scene s;
  s.top(10, 50, 10, 21, 0.10, 0);
  s.top(10, 50, 21, 31, 0.05, 1);                              // 5 cm below the top: not in front of it
  s.wall(10, 50, 31, 12, -0.015, 0.10, 2);
  EXPECT_NE(s.groups(3)[2], 0);
}

// An object lying on a box: the box's front wall ends where the object's points
// begin (it is what the object stands on), so it is not the object's side.
TEST(SideWall, AWallEndingWhereTheObjectAboveBeginsStaysApart) {
  Scene s;
  s.top(10, 50, 10, 30, 0.15, 0);                  // the lying object's top at 15 cm
  s.wall(10, 50, 30, 4, -0.005, 0.148, 0);         // its own front, 14.8 down to 13.3 cm
  s.wall(10, 50, 36, 20, -0.005, 0.12, 1);         // the box under it: 12 cm down to 2.5 cm
  const std::vector<int> g = s.groups(2);
  EXPECT_EQ(g[1], 1) << "the supporting box stays its own cluster";
}

// A bowl seen over its near rim: the outer near wall and the inside beyond the
// rim are apart in depth, but their rim points lie on one circle: one object.
// The same two walls on different circles (two objects of one height) stay apart.
TEST(SideWall, ARoundContainersNearWallAndInsideJoinOverTheirRim) {
  auto bowl = [](double far_radius_m, double far_centre_y_m) {
    Scene s;
    const double r = 0.08, rim = 0.09;
    // Near wall (label 0): the front half of a cylinder of radius r around (0, 0),
    // image rows 40..54; the inside (label 1): the back half of a circle of
    // radius far_radius_m, rows 20..38, its rim row next to the near wall's.
    for (int u = 0; u < Scene::W; ++u) {
      const double x = 0.005 * (u - 30);
      if (std::abs(x) < 0.95 * r) {
        const double y = std::sqrt(r * r - x * x);  // front: +y
        for (int k = 0; k < 15; ++k) s.set(u, 40 + k, {static_cast<float>(x), static_cast<float>(y), static_cast<float>(1.0 - (rim - 0.004 * k))}, 0);
      }
      if (std::abs(x) < 0.95 * far_radius_m) {
        const double y = -std::sqrt(far_radius_m * far_radius_m - x * x);  // back: -y
        for (int k = 0; k < 19; ++k)
          s.set(u, 38 - k, {static_cast<float>(x), static_cast<float>(far_centre_y_m + y * (1.0 - 0.04 * k)),
                            static_cast<float>(1.0 - (rim - 0.003 * k))}, 1);
      }
    }
    return s.groups(2);
  };
  const std::vector<int> one = bowl(0.08, 0.0);
  EXPECT_EQ(one[0], one[1]) << "near wall and inside of one bowl";
  const std::vector<int> wider = bowl(0.14, 0.0);
  EXPECT_NE(wider[0], wider[1]) << "the inside of a wider circle: two objects";
  const std::vector<int> behind = bowl(0.08, -0.10);
  EXPECT_NE(behind[0], behind[1]) << "a second bowl of one height right behind the first: two objects";
}

// The real scans: the bowls, the ring and the mug of mOSD learn33, learn36 and
// learn38 (outer wall and inside seen apart over the rim) are one cluster each
// with side walls attached, and were not without: no false cluster left.
TEST(SideWall, MosdContainersAreOneClusterEach) {
  if (!std::filesystem::exists(kMosd)) GTEST_SKIP() << "real data not found at " << kMosd;
  int false_on = 0, false_off = 0, found_on = 0, objects = 0;
  for (const char* name : {"learn33", "learn36", "learn38"}) {
    const std::string path = kMosd + "/" + name + ".pcd";
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    for (bool on : {true, false}) {
      vp::SegmenterConfig c;
      c.attach_side_walls = on;
      const vp::Segmentation seg = vp::segment(cloud.view(), c);
      const vg_test::SegmentationScore sc = vg_test::score_segmentation(labels, seg);
      (on ? false_on : false_off) += sc.false_clusters;
      if (on) found_on += sc.found, objects += sc.objects;
    }
  }
  EXPECT_EQ(false_on, 0);
  EXPECT_EQ(found_on, objects);
  EXPECT_GT(false_off, 0) << "the rule is what joins them";
}
