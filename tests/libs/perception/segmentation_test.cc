// Segmentation stages against analytic scenes and every bad input.
#include <chrono>
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
using vg_test::Scene;
using vg_test::Shape;

namespace {

Shape box(double l, double w, double h, double x, double y, double yaw = 0, double base = 0) {
  Shape s;
  s.size = {l, w, h};
  s.center_xy = {x, y};
  s.yaw_rad = yaw;
  s.base_z = base;
  return s;
}

}  // namespace

TEST(Segmentation, EmptyCloudGivesStatusNotCrash) {
  const vp::Cloud cloud;
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  EXPECT_FALSE(seg.table_found);
  EXPECT_TRUE(seg.clusters.empty());
  EXPECT_NE(seg.status.find("empty"), std::string::npos) << seg.status;
}

TEST(Segmentation, AllNaNCloudSaysNoFinitePoint) {
  vp::Cloud cloud;
  cloud.width = 64;
  cloud.height = 48;
  cloud.xyz.assign(3 * 64 * 48, std::numeric_limits<float>::quiet_NaN());
  const vp::SceneEstimate s = vp::perceive(cloud.view(), {});
  EXPECT_FALSE(s.table_found);
  EXPECT_TRUE(s.objects.empty());
  EXPECT_NE(s.status.find("no finite point"), std::string::npos) << s.status;
}

TEST(Segmentation, MillimetreCloudIsDetectedAndSaid) {
  vp::Cloud cloud = vg_test::render(vg_test::three_object_scene(0.0));
  for (float& v : cloud.xyz) v *= 1000.0f;
  const vp::SceneEstimate s = vp::perceive(cloud.view(), {});
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings.front().find("millimetres"), std::string::npos) << s.warnings.front();
  EXPECT_NE(s.status.find("millimetres"), std::string::npos) << s.status;
  EXPECT_TRUE(s.objects.empty());
}

TEST(Segmentation, NoTableWhenNoLargePlaneIsVisible) {
  Scene sc;
  sc.table_half_m = {0.05, 0.05};  // a 10 x 10 cm plate: smaller than min_table_area_m2
  const vp::Cloud cloud = vg_test::render(sc);
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  EXPECT_FALSE(seg.table_found);
  EXPECT_NE(seg.status.find("no table found"), std::string::npos) << seg.status;
}

TEST(Segmentation, EmptyTableGivesNoClustersAndSaysSo) {
  Scene sc;
  sc.noise_sigma_at_1m = 0.0015;
  const vp::Cloud cloud = vg_test::render(sc);
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  ASSERT_TRUE(seg.table_found) << seg.status;
  EXPECT_TRUE(seg.clusters.empty());
  EXPECT_NE(seg.status.find("nothing on the table"), std::string::npos) << seg.status;
}

TEST(Segmentation, TablePlaneMatchesTruth) {
  const Scene sc = vg_test::three_object_scene(0.0015);
  const vp::Cloud cloud = vg_test::render(sc);
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  ASSERT_TRUE(seg.table_found) << seg.status;
  const vp::Plane truth = sc.table_ccs();
  EXPECT_GT(seg.table.normal.dot(truth.normal), std::cos(0.5 * M_PI / 180));
  EXPECT_NEAR(seg.table.d, truth.d, 0.002);
}

TEST(Segmentation, FindsThreeObjectsWithBothMethods) {
  const Scene sc = vg_test::three_object_scene(0.0015);
  const vp::Cloud cloud = vg_test::render(sc);
  for (const char* method : {"organized", "pcl_classic"}) {
    vp::SegmenterConfig cfg;
    cfg.method = method;
    const vp::Segmentation seg = vp::segment(cloud.view(), cfg);
    ASSERT_TRUE(seg.table_found) << method << ": " << seg.status;
    EXPECT_EQ(seg.clusters.size(), 3u) << method;
    for (const auto& c : seg.clusters) EXPECT_FALSE(c.indices.empty()) << method;
  }
}

TEST(Segmentation, VoxelPathHandlesUnorganizedClouds) {
  const Scene sc = vg_test::three_object_scene(0.0015);
  vp::Cloud cloud = vg_test::render(sc);
  cloud.width = cloud.width * cloud.height;
  cloud.height = 1;
  const vp::Segmentation seg = vp::segment(cloud.view(), {});
  ASSERT_TRUE(seg.table_found) << seg.status;
  EXPECT_EQ(seg.clusters.size(), 3u);
}

TEST(Segmentation, FloorWithMorePointsThanTheTableIsNotTheTable) {
  Scene sc;
  sc.cam_distance_m = 1.3;
  sc.table_half_m = {0.25, 0.2};
  sc.floor_z = -0.75;
  sc.shapes = {box(0.1, 0.08, 0.1, 0.0, 0.0)};
  const vp::Cloud cloud = vg_test::render(sc);
  vp::SegmenterConfig cfg;
  cfg.crop_max_m.z() = 3.0;  // keep the floor in view: the plane choice must handle it
  const vp::Segmentation seg = vp::segment(cloud.view(), cfg);
  ASSERT_TRUE(seg.table_found) << seg.status;
  EXPECT_NEAR(seg.table.d, sc.table_ccs().d, 0.005) << "picked the floor?";
  EXPECT_EQ(seg.clusters.size(), 1u);
}

TEST(Segmentation, CropLimitsApplyOnAllThreeAxes) {
  const Scene sc = vg_test::three_object_scene(0.0);
  const vp::Cloud cloud = vg_test::render(sc);
  vp::SegmenterConfig cfg;
  cfg.crop_min_m = {-0.05, -0.3, 0.5};
  cfg.crop_max_m = {0.30, 0.4, 1.3};
  const vp::Segmentation seg = vp::segment(cloud.view(), cfg);
  for (const auto& c : seg.clusters)
    for (const auto& p : c.points)
      for (int a = 0; a < 3; ++a) {
        EXPECT_GE(p[a], cfg.crop_min_m[a] - 1e-6);
        EXPECT_LE(p[a], cfg.crop_max_m[a] + 1e-6);
      }
  // The box at world x = -0.15 is left of the camera: CCS x < -0.05, so it is cropped away.
  EXPECT_LT(seg.clusters.size(), 3u);
}

TEST(Segmentation, BoxStandingOnABoxIsSplitWhereEuclideanClusteringMergesIt) {
  Scene sc;
  sc.noise_sigma_at_1m = 0.0015;
  sc.shapes = {box(0.25, 0.18, 0.06, 0.0, 0.0), box(0.08, 0.06, 0.15, 0.02, 0.01, 0.3, 0.06)};
  const vp::Cloud cloud = vg_test::render(sc);
  vp::SegmenterConfig organized;
  const vp::Segmentation ours = vp::segment(cloud.view(), organized);
  EXPECT_EQ(ours.clusters.size(), 2u);
  vp::SegmenterConfig classic;
  classic.method = "pcl_classic";
  const vp::Segmentation pcl = vp::segment(cloud.view(), classic);
  EXPECT_EQ(pcl.clusters.size(), 1u) << "the classic chain was expected to merge stacked boxes";
}

TEST(Segmentation, ConvexObjectIsNotSplitAtItsOwnEdges) {
  Scene sc;
  sc.noise_sigma_at_1m = 0.0015;
  sc.shapes = {box(0.12, 0.09, 0.1, 0.0, 0.0, 0.5)};
  const vp::Segmentation seg = vp::segment(vg_test::render(sc).view(), {});
  EXPECT_EQ(seg.clusters.size(), 1u);
}

TEST(Segmentation, ObjectCutByTheImageBorderIsFlagged) {
  Scene sc;
  sc.shapes = {box(0.1, 0.08, 0.1, 0.0, 0.0), box(0.1, 0.08, 0.1, 0.5, 0.05)};  // the second leaves the image
  const vp::Cloud cloud = vg_test::render(sc);
  const vp::SceneEstimate s = vp::perceive(cloud.view(), {});
  ASSERT_EQ(s.objects.size(), 2u) << s.status;
  int cut = 0;
  for (const auto& o : s.objects) cut += (o.quality_flags & vp::kCutByBorder) ? 1 : 0;
  EXPECT_EQ(cut, 1);
  // Objects are ordered left to right: the cut one is the right one.
  EXPECT_TRUE(s.objects[1].quality_flags & vp::kCutByBorder);
}

TEST(Segmentation, ATenMillionPointCloudIsSegmentedIntoItsOneObject) {
  // An unorganized 10-million-point cloud: a table plane with a box on it.
  vp::Cloud cloud;
  const std::size_t n = 10'000'000;
  cloud.width = static_cast<std::uint32_t>(n);
  cloud.height = 1;
  cloud.xyz.resize(3 * n);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f);
  for (std::size_t i = 0; i < n; ++i) {
    float x = u(rng), y = u(rng), h = 0.0f;
    if (i % 10 == 0) { x *= 0.1f; y *= 0.1f; h = 0.05f + 0.05f * (u(rng) + 0.4f); }  // a 8x8x5 cm block
    // Table seen from 1 m straight above: camera z = 1 - h.
    cloud.xyz[3 * i] = x;
    cloud.xyz[3 * i + 1] = y;
    cloud.xyz[3 * i + 2] = 1.0f - h;
  }
  vp::SegmenterConfig cfg;
  cfg.up_direction_ccs = {0, 0, -1};
  const auto t0 = std::chrono::steady_clock::now();
  const vp::SceneEstimate s = vp::perceive(cloud.view(), {cfg, {}, {}});
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  // No timing assert (the machine's load decides it; speed lives in bench/perception): the time is
  // recorded in the test's XML output for a look.
  ::testing::Test::RecordProperty("perceive_s", std::to_string(sec));
  ASSERT_TRUE(s.table_found) << s.status;
  EXPECT_EQ(s.objects.size(), 1u);
}

TEST(Segmentation, BadConfigurationNamesTheField) {
  vp::SegmenterConfig cfg;
  cfg.leaf_size_m = -1;
  try {
    vp::segment(vg_test::render(Scene{}).view(), cfg);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("leaf_size_m"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-1"), std::string::npos) << e.what();
  }
}

TEST(Segmentation, ATenMillionPixelOrganizedCloudIsStridedAndFindsItsCube) {
  // 4000 x 2500 organized: a table 1 m below a camera looking straight down, a 10 cm cube on it.
  vp::Cloud cloud;
  cloud.width = 4000;
  cloud.height = 2500;
  cloud.xyz.resize(3ull * cloud.width * cloud.height);
  const double f = 3000.0;
  for (std::uint32_t v = 0; v < cloud.height; ++v)
    for (std::uint32_t u = 0; u < cloud.width; ++u) {
      const double rx = (u - 2000.0) / f, ry = (v - 1250.0) / f;
      double z = 1.0;
      if (std::abs(rx * 0.9) < 0.05 && std::abs(ry * 0.9) < 0.05) z = 0.9;  // the cube's top
      const std::size_t i = 3ull * (static_cast<std::size_t>(v) * cloud.width + u);
      cloud.xyz[i] = static_cast<float>(rx * z);
      cloud.xyz[i + 1] = static_cast<float>(ry * z);
      cloud.xyz[i + 2] = static_cast<float>(z);
    }
  vp::PerceptionConfig cfg;
  cfg.segmenter.up_direction_ccs = {0, 0, -1};
  const auto t0 = std::chrono::steady_clock::now();
  const vp::SceneEstimate s = vp::perceive(cloud.view(), cfg);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ::testing::Test::RecordProperty("perceive_s", std::to_string(sec));  // speed: bench/perception, not here
  ASSERT_TRUE(s.table_found) << s.status;
  ASSERT_EQ(s.objects.size(), 1u);
  EXPECT_NEAR(s.objects[0].dimensions_m.z(), 0.1, 0.01);
}
