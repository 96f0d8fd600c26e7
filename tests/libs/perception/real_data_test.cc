// The pipeline on real Kinect-class scans in ../shared/data/real (relative to
// the project root). Skipped, saying so, when the folder is absent.
#include <filesystem>

#include <gtest/gtest.h>

#include "mosd_score.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;

namespace {

const std::string kRealDir = std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real";

#define SKIP_WITHOUT(path)                                                                  \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real data not found at " << (path) \
                                                   << " (../shared/data/real is not part of the project)"

}  // namespace

TEST(RealData, MosdObjectsAreFoundAsTheirOwnClusters) {
  const std::string dir = kRealDir + "/mosd";
  SKIP_WITHOUT(dir);
  int objects = 0, found = 0, falses = 0, scenes = 0;
  for (const char* name : {"learn0", "learn5", "learn10", "learn17", "learn20", "learn25", "learn33", "learn38", "learn44"}) {
    const std::string path = dir + "/" + name + ".pcd";
    if (!std::filesystem::exists(path)) continue;
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    ASSERT_EQ(labels.size(), cloud.view().size()) << name;
    const vp::Segmentation seg = vp::segment(cloud.view(), {});
    ASSERT_TRUE(seg.table_found) << name << ": " << seg.status;
    const vg_test::SegmentationScore s = vg_test::score_segmentation(labels, seg);
    objects += s.objects;
    found += s.found;
    falses += s.false_clusters;
    ++scenes;
  }
  ASSERT_GT(scenes, 0);
  // 24 labelled objects in the 9 scenes, stacked and touching boxes included.
  EXPECT_GE(found, objects * 8 / 10) << found << " of " << objects;
  EXPECT_LE(falses, objects / 2) << falses << " false clusters";
}

TEST(RealData, StackedMosdBoxesAreSeparated) {
  const std::string path = kRealDir + "/mosd/learn20.pcd";
  SKIP_WITHOUT(path);
  const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  const vg_test::SegmentationScore s = vg_test::score_segmentation(vp::read_pcd_labels(path), seg);
  EXPECT_EQ(s.found, s.objects);
}

TEST(RealData, PclFrameCardboardBoxIsAboutNineCentimetresTall) {
  const std::string path = kRealDir + "/pcl/frame_20121214T142255.814212.pcd";
  SKIP_WITHOUT(path);
  const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
  const vp::SceneEstimate s = vp::perceive(cloud.view(), {});
  ASSERT_TRUE(s.table_found) << s.status;
  // The floor holds the box and the laptop: the chosen plane must be the floor, not the laptop's top.
  int boxes = 0;
  for (const auto& o : s.objects)
    if (!(o.quality_flags & (vp::kNoFlatTop | vp::kCutByBorder)) && std::abs(o.dimensions_m.z() - 0.09) < 0.015) ++boxes;
  EXPECT_GE(boxes, 1);
}

TEST(RealData, MugOnTableIsFoundDespiteTheLargerBackgroundPlane) {
  const std::string path = kRealDir + "/pcl/table_scene_mug_stereo_textured.pcd";
  SKIP_WITHOUT(path);
  const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
  const vp::SceneEstimate s = vp::perceive(cloud.view(), {});
  ASSERT_TRUE(s.table_found) << s.status;
  ASSERT_GE(s.objects.size(), 1u);
  // A mug: about 8-12 cm tall, standing on the table.
  bool mug = false;
  for (const auto& o : s.objects) mug |= o.dimensions_m.z() > 0.06 && o.dimensions_m.z() < 0.14;
  EXPECT_TRUE(mug);
}

// Every labelled mOSD scene, clutter included: the plane the segmenter takes as
// the table is the labelled table (within 2 degrees and 1 cm at the labelled
// table's centre), never a plane through object tops or tilted through clutter.
TEST(RealData, TableIsTheLabelledTableOnEveryMosdScene) {
  const std::string dir = kRealDir + "/mosd";
  SKIP_WITHOUT(dir);
  int scenes = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".pcd") continue;
    const std::string path = entry.path().string();
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    vg_test::LabelledTable truth;
    ASSERT_TRUE(vg_test::fit_labelled_table(cloud, labels, truth)) << path;
    const vp::Segmentation seg = vp::segment(cloud.view(), {});
    ASSERT_TRUE(seg.table_found) << path << ": " << seg.status;
    const double angle_deg = std::acos(std::min(1.0, seg.table.normal.dot(truth.normal))) * 180.0 / M_PI;
    EXPECT_LT(angle_deg, 2.0) << path;
    // The labelled table's centre: the point of its plane nearest the camera axis is enough here.
    const Eigen::Vector3d centre = -truth.d * truth.normal;
    EXPECT_LT(std::abs(seg.table.distance(centre)), 0.01) << path;
    ++scenes;
  }
  EXPECT_GE(scenes, 9);
}
