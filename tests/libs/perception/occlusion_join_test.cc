// Occluded objects seen in pieces (libs/perception/src/occlusion_join.cc): the
// pieces of one surface cut by a nearer object become one cluster; pieces of
// two objects that colour tells apart do not. The real case (mOSD) runs when
// ../shared/data/real is beside the source tree.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "mosd_score.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/cloud_io.hpp"

namespace vp = vacgrasp::perception;

namespace {

// A long lying box (0.30 x 0.08 x 0.06 m) 0.9 m from the camera with a pole
// (a standing cylinder 4 cm across, 0.25 m tall) in front of its middle: the
// camera sees the box's two ends left and right of the pole.
vg_test::Scene occluded_box_scene() {
  vg_test::Scene sc;
  vg_test::Shape box;
  box.size = {0.30, 0.08, 0.06};
  box.center_xy = {0.0, 0.06};
  vg_test::Shape pole;
  pole.kind = vg_test::Shape::kStandingCylinder;
  pole.size = {0.04, 0.04, 0.25};
  pole.center_xy = {0.0, -0.10};
  sc.shapes = {box, pole};
  sc.noise_sigma_at_1m = 0.0015;
  return sc;
}

// The box cut to 0.14 m, left of the pole, and a second one like it whose
// centre is at second_xy.
vg_test::Scene two_boxes_behind_pole(const Eigen::Vector2d& second_xy) {
  vg_test::Scene sc = occluded_box_scene();
  sc.shapes[0].size = {0.14, 0.08, 0.06};
  sc.shapes[0].center_xy = {-0.08, 0.06};
  vg_test::Shape second = sc.shapes[0];
  second.center_xy = second_xy;
  sc.shapes.push_back(second);
  return sc;
}

vp::Segmentation segment_scene(const vg_test::Scene& sc, bool join) {
  vp::SegmenterConfig config;
  config.join_occluded = join;
  const vp::Cloud cloud = vg_test::render(sc);
  return vp::segment(cloud.view(), config);
}

int joined_clusters(const vp::Segmentation& seg) {
  int n = 0;
  for (const auto& c : seg.clusters) n += c.merge_reason.find("across an occluder") != std::string::npos;
  return n;
}

}  // namespace

TEST(OcclusionJoin, BoxCutInTwoByAPoleInFrontIsOneCluster) {
  const vg_test::Scene sc = occluded_box_scene();
  // Without the join the pole cuts the box in two: three clusters.
  const vp::Segmentation apart = segment_scene(sc, false);
  ASSERT_TRUE(apart.table_found);
  ASSERT_EQ(apart.clusters.size(), 3u);
  const vp::Segmentation joined = segment_scene(sc, true);
  ASSERT_EQ(joined.clusters.size(), 2u);
  EXPECT_EQ(joined_clusters(joined), 1);
}

TEST(OcclusionJoin, JoinedBoxGetsOneEstimateSpanningBothEnds) {
  vp::PerceptionConfig config;
  const vp::Cloud cloud = vg_test::render(occluded_box_scene());
  const vp::SceneEstimate scene = vp::perceive(cloud.view(), config);
  ASSERT_EQ(scene.objects.size(), 2u);
  double longest = 0;
  for (const auto& o : scene.objects) longest = std::max(longest, o.dimensions_m.x());
  EXPECT_NEAR(longest, 0.30, 0.02);  // the box's length, not one end's
}

TEST(OcclusionJoin, BoxesBehindAPoleWithADepthGapStayApart) {
  // The same box and a second one 0.15 m further back: the pieces left and right
  // of the pole are at different depths (not one surface).
  const vp::Segmentation seg = segment_scene(two_boxes_behind_pole({0.08, 0.21}), true);
  EXPECT_EQ(seg.clusters.size(), 3u);
  EXPECT_EQ(joined_clusters(seg), 0);
}

TEST(OcclusionJoin, TwoColouredBoxesBehindAPoleStayApartWithColourOnly) {
  // Two equal boxes side by side, 2 cm apart, the pole hiding the gap: depth
  // alone sees one surface across the pole; their colours (red, blue) tell two.
  vg_test::Scene sc = two_boxes_behind_pole({0.08, 0.06});
  const vp::Segmentation depth_only = segment_scene(sc, true);
  EXPECT_EQ(depth_only.clusters.size(), 2u);  // documented limit without colour
  sc.shapes[0].rgb = Eigen::Vector3i(200, 40, 30);
  sc.shapes[2].rgb = Eigen::Vector3i(30, 60, 200);
  sc.shapes[1].rgb = Eigen::Vector3i(220, 220, 220);
  const vp::Segmentation coloured = segment_scene(sc, true);
  EXPECT_EQ(coloured.clusters.size(), 3u);
  EXPECT_EQ(joined_clusters(coloured), 0);
  // The same colour on both: joined again (colour only vetoes, never joins).
  sc.shapes[2].rgb = sc.shapes[0].rgb;
  EXPECT_EQ(segment_scene(sc, true).clusters.size(), 2u);
}

TEST(OcclusionJoin, OffOnTheVoxelPathAndForUnorganizedClouds) {
  // The voxel path has no image to walk through: nothing is joined (an
  // unorganized cloud reaches it when it is not re-gridded; regrid_test.cc
  // covers the re-gridded one, which the organized path segments).
  vp::Cloud cloud = vg_test::render(occluded_box_scene());
  vp::Cloud flat;
  for (std::size_t i = 0; i < cloud.xyz.size() / 3; ++i)
    if (std::isfinite(cloud.xyz[3 * i + 2]))
      flat.xyz.insert(flat.xyz.end(), cloud.xyz.begin() + 3 * i, cloud.xyz.begin() + 3 * i + 3);
  flat.width = static_cast<std::uint32_t>(flat.xyz.size() / 3);
  flat.height = 1;
  vp::SegmenterConfig voxel_path;
  voxel_path.regrid_unorganized = false;
  const vp::Segmentation seg = vp::segment(flat.view(), voxel_path);
  EXPECT_EQ(joined_clusters(seg), 0);
}

TEST(OcclusionJoin, RealOccludedMosdBoxesAreOneClusterEach) {
  // learn28, learn31: a box lying behind a nearer object that cuts it in two in
  // the image (the data set labels the two visible parts 30 and 31). By object
  // (label decade) both objects are found and no piece is a false cluster.
  const std::string dir = std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";
  if (!std::filesystem::exists(dir + "/learn28.pcd")) GTEST_SKIP() << dir << " not found (not part of the project)";
  for (const char* name : {"learn28", "learn31"}) {
    const std::string path = dir + "/" + name + ".pcd";
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    for (bool join : {false, true}) {
      vp::SegmenterConfig config;
      config.join_occluded = join;
      const vp::Segmentation seg = vp::segment(cloud.view(), config);
      const vg_test::SegmentationScore s = vg_test::score_segmentation(labels, seg, vg_test::Grouping::kObject);
      if (join) {
        EXPECT_EQ(s.found, s.objects) << name;
        EXPECT_EQ(s.false_clusters, 0) << name;
      } else {
        EXPECT_GT(s.false_clusters, 0) << name << ": the scene no longer shows the pieces (test premise)";
      }
    }
  }
}
