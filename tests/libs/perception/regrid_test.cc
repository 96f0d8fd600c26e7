// Unorganized clouds given an image grid by re-projection (regrid.hpp): the
// organized path segments them as it segments the image they came from; a
// cloud that is not one view from the origin is refused and the refusal said.
#include <algorithm>
#include <filesystem>
#include <numeric>
#include <random>

#include <gtest/gtest.h>

#include "mosd_score.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/regrid.hpp"
#ifdef VACGRASP_TEST_HAS_PARAMS
#include "vacgrasp/params.hpp"
#endif

namespace vp = vacgrasp::perception;

namespace {

// The finite points of an organized cloud in a shuffled order (fixed seed),
// without intrinsics, as a NaN-stripped point list; order[j] = the pixel of point j.
vp::Cloud shuffled_points(const vp::Cloud& organized, std::vector<std::uint32_t>& order) {
  order.clear();
  for (std::uint32_t i = 0; i < organized.width * organized.height; ++i)
    if (organized.view().point(i).allFinite()) order.push_back(i);
  std::mt19937 rng(11);
  std::shuffle(order.begin(), order.end(), rng);
  vp::Cloud out;
  for (std::uint32_t i : order) {
    out.xyz.insert(out.xyz.end(), organized.xyz.begin() + 3 * i, organized.xyz.begin() + 3 * i + 3);
    if (!organized.rgb.empty()) out.rgb.insert(out.rgb.end(), organized.rgb.begin() + 3 * i, organized.rgb.begin() + 3 * i + 3);
  }
  out.width = static_cast<std::uint32_t>(order.size());
  out.height = 1;
  return out;
}

// Best IoU of `pixels` (organized pixel indices) against the clusters of an
// unorganized segmentation (point indices; pixel of point j = order[j]).
double best_iou(const std::vector<std::uint32_t>& pixels, const vp::Segmentation& seg, const std::vector<std::uint32_t>& order) {
  std::vector<std::uint32_t> a = pixels;
  std::sort(a.begin(), a.end());
  double best = 0;
  for (const vp::Cluster& c : seg.clusters) {
    std::vector<std::uint32_t> b;
    for (std::uint32_t j : c.indices) b.push_back(order[j]);
    std::sort(b.begin(), b.end());
    std::vector<std::uint32_t> both;
    std::set_intersection(a.begin(), a.end(), b.begin(), b.end(), std::back_inserter(both));
    best = std::max(best, double(both.size()) / double(a.size() + b.size() - both.size()));
  }
  return best;
}

// The finite points of `cloud` (CCS of its camera) in the CCS of another
// camera: T maps the first camera's frame to the second's.
std::vector<float> finite_points_in(const vp::Cloud& cloud, const Eigen::Isometry3d& T) {
  std::vector<float> out;
  for (std::size_t i = 0; i < cloud.width * cloud.height; ++i) {
    const Eigen::Vector3d p = cloud.view().point(i).cast<double>();
    if (!p.allFinite()) continue;
    const Eigen::Vector3f q = (T * p).cast<float>();
    out.insert(out.end(), {q.x(), q.y(), q.z()});
  }
  return out;
}

vp::Cloud point_list(std::vector<float> xyz) {
  vp::Cloud c;
  c.width = static_cast<std::uint32_t>(xyz.size() / 3);
  c.height = 1;
  c.xyz = std::move(xyz);
  return c;
}

}  // namespace

TEST(Regrid, ShuffledFullFrameComesBackAsTheSameImageAndTheSameObjects) {
  // The table fills the whole view: every pixel holds a point, so the grid is
  // the image itself and everything downstream is the same.
  vg_test::Scene sc = vg_test::three_object_scene(0.0015);
  sc.table_half_m = {3.0, 3.0};
  const vp::Cloud organized = vg_test::render(sc);
  std::vector<std::uint32_t> order;
  const vp::Cloud shuffled = shuffled_points(organized, order);
  ASSERT_EQ(shuffled.width, organized.width * organized.height);
  const vp::RegriddedCloud g = vp::regrid_unorganized(shuffled.view());
  ASSERT_TRUE(g.ok) << g.refused;
  ASSERT_EQ(g.cloud.width, organized.width);
  ASSERT_EQ(g.cloud.height, organized.height);
  for (std::size_t px = 0; px < g.source.size(); ++px) ASSERT_EQ(order[g.source[px]], px) << "pixel " << px;
  EXPECT_NEAR(g.cloud.intrinsics.fx, sc.fx, 1e-3 * sc.fx);
  EXPECT_NEAR(g.cloud.intrinsics.cx, sc.cx, 0.01);
  EXPECT_NEAR(g.cloud.intrinsics.cy, sc.cy, 0.01);
  EXPECT_GT(g.stats.lattice_u, 0.99);
  EXPECT_GT(g.stats.lattice_v, 0.99);

  const vp::SceneEstimate a = vp::perceive(organized.view(), {});
  const vp::SceneEstimate b = vp::perceive(shuffled.view(), {});
  ASSERT_TRUE(b.regrid.gridded) << b.regrid.refused;
  ASSERT_EQ(a.objects.size(), 3u);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    std::vector<std::uint32_t> back;
    for (std::uint32_t j : b.objects[k].indices) back.push_back(order[j]);
    std::sort(back.begin(), back.end());
    std::vector<std::uint32_t> ref = a.objects[k].indices;
    std::sort(ref.begin(), ref.end());
    EXPECT_EQ(back, ref) << k;
    EXPECT_LT((a.objects[k].scs_in_ccs.position - b.objects[k].scs_in_ccs.position).norm(), 1e-5) << k;
    EXPECT_LT((a.objects[k].dimensions_m - b.objects[k].dimensions_m).cwiseAbs().maxCoeff(), 1e-5) << k;
    EXPECT_NEAR(a.objects[k].mass_kg, b.objects[k].mass_kg, 1e-3 * a.objects[k].mass_kg) << k;
    EXPECT_EQ(a.objects[k].quality_flags, b.objects[k].quality_flags) << k;
  }
}

TEST(Regrid, ShuffledNaNFreeSceneSegmentsLikeTheOrganizedImage) {
  // The table ends inside the view (NaN beyond it): the grid is the points'
  // extent, not the image, so the organized path's pixel sub-grid (every
  // step-th pixel from the grid's corner) samples the surfaces at another
  // phase than in the image. Same clusters; estimates within what that
  // sampling moves them (a few mm: 5 mm dims, 3 mm origin).
  const vg_test::Scene sc = vg_test::three_object_scene(0.0015);
  const vp::Cloud organized = vg_test::render(sc);
  std::vector<std::uint32_t> order;
  const vp::Cloud shuffled = shuffled_points(organized, order);
  const vp::Segmentation ref = vp::segment(organized.view(), {});
  const vp::Segmentation seg = vp::segment(shuffled.view(), {});
  ASSERT_TRUE(seg.regrid.gridded) << seg.regrid.refused;
  EXPECT_TRUE(seg.warnings.empty());
  // The pinhole comes back from the rays alone (no intrinsics given).
  EXPECT_NEAR(seg.regrid.intrinsics.fx, sc.fx, 1e-3 * sc.fx);
  EXPECT_NEAR(seg.regrid.intrinsics.fy, sc.fy, 1e-3 * sc.fy);
  EXPECT_GT(seg.regrid.lattice_u, 0.99);
  EXPECT_EQ(seg.regrid.collisions, 0u);
  EXPECT_EQ(seg.regrid.placed, shuffled.width);
  ASSERT_TRUE(ref.table_found);
  ASSERT_TRUE(seg.table_found) << seg.status;
  EXPECT_NEAR(seg.table.normal.dot(ref.table.normal), 1.0, 1e-4);
  EXPECT_NEAR(seg.table.d, ref.table.d, 0.001);
  ASSERT_EQ(seg.clusters.size(), ref.clusters.size());
  for (const vp::Cluster& c : ref.clusters) EXPECT_GT(best_iou(c.indices, seg, order), 0.95);

  const vp::SceneEstimate a = vp::perceive(organized.view(), {});
  const vp::SceneEstimate b = vp::perceive(shuffled.view(), {});
  ASSERT_TRUE(b.regrid.gridded) << b.regrid.refused;
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t k = 0; k < a.objects.size(); ++k) {
    EXPECT_LT((a.objects[k].scs_in_ccs.position - b.objects[k].scs_in_ccs.position).norm(), 0.003) << k;
    EXPECT_LT((a.objects[k].dimensions_m - b.objects[k].dimensions_m).cwiseAbs().maxCoeff(), 0.005) << k;
    // Not cut by the border: the grid gets an empty line where the points thin out.
    EXPECT_EQ(a.objects[k].quality_flags, b.objects[k].quality_flags) << k;
  }
}

TEST(Regrid, CroppedCloudOfAnotherCameraGetsItsOwnPitch) {
  // A 1280 x 720 camera (fx 910, a RealSense D4xx class), cropped to the table
  // middle: the pitch follows the camera, the grid the crop.
  vg_test::Scene sc = vg_test::three_object_scene(0.0);
  sc.width = 1280, sc.height = 720, sc.fx = 910, sc.fy = 912, sc.cx = 641.3, sc.cy = 358.2;
  const vp::Cloud organized = vg_test::render(sc);
  std::vector<float> xyz;
  for (std::size_t i = 0; i < organized.width * organized.height; ++i) {
    const Eigen::Vector3f p = organized.view().point(i);
    if (p.allFinite() && std::abs(p.x()) < 0.3f) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
  }
  const vp::RegriddedCloud g = vp::regrid_unorganized(point_list(xyz).view());
  ASSERT_TRUE(g.ok) << g.refused;
  EXPECT_NEAR(g.cloud.intrinsics.fx, 910, 1.0);
  EXPECT_NEAR(g.cloud.intrinsics.fy, 912, 1.0);
  EXPECT_LT(g.cloud.width, 1280u);
  // Every point is back at its own pixel: x = (u - cx) z / fx with the estimated pinhole.
  std::size_t placed = 0;
  for (std::size_t px = 0; px < g.source.size(); ++px) {
    if (g.source[px] == vp::RegriddedCloud::kHole) continue;
    ++placed;
    const Eigen::Vector3f p = g.cloud.view().point(px);
    const double u = static_cast<double>(px % g.cloud.width), v = static_cast<double>(px / g.cloud.width);
    EXPECT_NEAR(g.cloud.intrinsics.fx * p.x() / p.z() + g.cloud.intrinsics.cx, u, 0.05);
    EXPECT_NEAR(g.cloud.intrinsics.fy * p.y() / p.z() + g.cloud.intrinsics.cy, v, 0.05);
  }
  EXPECT_EQ(placed, xyz.size() / 3);
}

TEST(Regrid, ColourStaysWithItsPointAndTheNearerPointWinsAPixel) {
  vg_test::Scene sc = vg_test::three_object_scene(0.0);
  sc.shapes[0].rgb = Eigen::Vector3i(200, 30, 30);
  sc.shapes[1].rgb = Eigen::Vector3i(30, 200, 30);
  const vp::Cloud organized = vg_test::render(sc);
  std::vector<std::uint32_t> order;
  vp::Cloud cloud = shuffled_points(organized, order);
  // Every 50th point again, 1 % farther along its own ray (same pixel) and blue.
  const std::size_t n = cloud.width;
  for (std::size_t j = 0; j < n; j += 50) {
    for (int a = 0; a < 3; ++a) cloud.xyz.push_back(1.01f * cloud.xyz[3 * j + a]);
    cloud.rgb.insert(cloud.rgb.end(), {0, 0, 255});
  }
  cloud.width = static_cast<std::uint32_t>(cloud.xyz.size() / 3);
  const vp::RegriddedCloud g = vp::regrid_unorganized(cloud.view());
  ASSERT_TRUE(g.ok) << g.refused;
  EXPECT_EQ(g.stats.collisions, (n + 49) / 50);
  EXPECT_EQ(g.stats.hidden, 0u);  // 1 % farther: the same surface, not behind it
  ASSERT_EQ(g.cloud.rgb.size(), g.cloud.xyz.size());
  std::size_t placed = 0;
  for (std::size_t px = 0; px < g.source.size(); ++px) {
    const std::uint32_t j = g.source[px];
    if (j == vp::RegriddedCloud::kHole) {
      EXPECT_FALSE(g.cloud.view().point(px).allFinite());
      continue;
    }
    ++placed;
    ASSERT_LT(j, n) << "a farther duplicate kept over the nearer point";
    for (int a = 0; a < 3; ++a) {
      EXPECT_EQ(g.cloud.xyz[3 * px + a], cloud.xyz[3 * j + a]);
      EXPECT_EQ(g.cloud.rgb[3 * px + a], cloud.rgb[3 * j + a]);
    }
  }
  EXPECT_EQ(placed, n);
}

TEST(Regrid, MergedTwoViewCloudIsRefusedAndTheVoxelPathSaysSo) {
  // The scene seen from two cameras 60 deg apart around the table, both views
  // in the first camera's frame: the second sees the far sides of the objects
  // and the table behind them, which lie behind nearer surfaces on the first
  // camera's rays.
  vg_test::Scene a = vg_test::three_object_scene(0.0015);
  vg_test::Scene b = a;
  b.cam_azimuth_deg = 60;
  b.seed = 2;
  std::vector<float> xyz = finite_points_in(vg_test::render(a), Eigen::Isometry3d::Identity());
  const std::vector<float> other =
      finite_points_in(vg_test::render(b), a.T_world_ccs().inverse() * b.T_world_ccs());
  xyz.insert(xyz.end(), other.begin(), other.end());
  const vp::Cloud merged = point_list(xyz);
  const vp::RegriddedCloud g = vp::regrid_unorganized(merged.view());
  EXPECT_FALSE(g.ok);
  EXPECT_FALSE(g.refused.empty());
  EXPECT_TRUE(g.cloud.xyz.empty());
  const vp::SceneEstimate s = vp::perceive(merged.view(), {});
  EXPECT_TRUE(s.regrid.attempted);
  EXPECT_FALSE(s.regrid.gridded);
  EXPECT_EQ(s.regrid.refused, g.refused);
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings.back().find("not given an image grid"), std::string::npos) << s.warnings.back();
  EXPECT_NE(s.warnings.back().find(g.refused), std::string::npos) << s.warnings.back();
  EXPECT_TRUE(s.table_found) << s.status;  // the voxel path still runs
}

TEST(Regrid, CloudInTheTableFrameIsRefusedAsNotACameraFrame) {
  const vg_test::Scene sc = vg_test::three_object_scene(0.0015);
  const vp::Cloud world = point_list(finite_points_in(vg_test::render(sc), sc.T_world_ccs()));
  const vp::RegriddedCloud g = vp::regrid_unorganized(world.view());
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.refused.find("camera"), std::string::npos) << g.refused;
}

TEST(Regrid, RandomPointsWithoutALatticeAreRefused) {
  // Points at random directions (a fused or resampled cloud): no pixel spacing.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.4f, 0.4f), z(0.8f, 1.0f);
  std::vector<float> xyz;
  for (int i = 0; i < 50000; ++i) xyz.insert(xyz.end(), {u(rng), u(rng), z(rng)});
  const vp::RegriddedCloud g = vp::regrid_unorganized(point_list(xyz).view());
  EXPECT_FALSE(g.ok);
  EXPECT_NE(g.refused.find("regular"), std::string::npos) << g.refused;
}

TEST(Regrid, EmptyAndDegenerateCloudsAreRefusedWithoutCrashing) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::vector<float>> clouds;
  clouds.push_back({});                                 // empty
  clouds.push_back({0.1f, 0.2f, 1.0f});                 // one point
  clouds.push_back(std::vector<float>(3000, nan));      // all NaN
  clouds.push_back({});
  for (int i = 0; i < 1000; ++i) clouds.back().insert(clouds.back().end(), {0.1f, 0.2f, 1.0f});  // one point, 1000 times
  clouds.push_back({});
  for (int i = 0; i < 1000; ++i) clouds.back().insert(clouds.back().end(), {0.0f, 0.001f * i, 1.0f});  // one column of rays
  clouds.push_back({});
  for (int i = 0; i < 1000; ++i) clouds.back().insert(clouds.back().end(), {0.001f * i, 0.0f, 0.0f});  // z = 0
  clouds.push_back({});
  for (int i = 0; i < 1000; ++i) clouds.back().insert(clouds.back().end(), {0.001f * i, 0.0f, 1e-6f});  // beyond 80 deg
  for (std::size_t k = 0; k < clouds.size(); ++k) {
    vp::Cloud c = point_list(clouds[k]);
    const vp::RegriddedCloud g = vp::regrid_unorganized(c.view());
    EXPECT_FALSE(g.ok) << k;
    EXPECT_FALSE(g.refused.empty()) << k;
    const vp::SceneEstimate s = vp::perceive(c.view(), {});
    EXPECT_FALSE(s.table_found) << k;
    EXPECT_TRUE(s.objects.empty()) << k;
  }
  // A null view with a size, and a 2 x 1 "image".
  vp::CloudView null_view;
  null_view.width = 10;
  null_view.height = 1;
  EXPECT_FALSE(vp::regrid_unorganized(null_view).ok);
  EXPECT_FALSE(vp::segment(null_view, {}).table_found);
}

TEST(Regrid, PaddedGridIsTheSameImageStartingThatManyPixelsEarlier) {
  // RegridOptions::pad_left_px / pad_top_px (the bench's --phase-shift on an
  // unorganized cloud): every point moves by the padding, the principal point
  // with it, the new lines are holes; nothing else of the grid changes.
  std::vector<std::uint32_t> order;
  const vp::Cloud shuffled = shuffled_points(vg_test::render(vg_test::three_object_scene(0.0015)), order);
  const vp::RegriddedCloud plain = vp::regrid_unorganized(shuffled.view());
  vp::RegridOptions zero;
  zero.pad_left_px = zero.pad_top_px = 0;
  const vp::RegriddedCloud same = vp::regrid_unorganized(shuffled.view(), zero);
  ASSERT_TRUE(plain.ok) << plain.refused;
  EXPECT_EQ(same.source, plain.source);  // no padding: the grid as before, point for point
  for (const auto& [dx, dy] : {std::pair<std::uint32_t, std::uint32_t>{1, 0}, {0, 2}, {2, 1}}) {
    vp::RegridOptions options;
    options.pad_left_px = dx;
    options.pad_top_px = dy;
    const vp::RegriddedCloud g = vp::regrid_unorganized(shuffled.view(), options);
    ASSERT_TRUE(g.ok) << g.refused;
    ASSERT_EQ(g.cloud.width, plain.cloud.width + dx);
    ASSERT_EQ(g.cloud.height, plain.cloud.height + dy);
    EXPECT_EQ(g.stats.width, g.cloud.width);
    EXPECT_EQ(g.cloud.intrinsics.fx, plain.cloud.intrinsics.fx);
    EXPECT_EQ(g.cloud.intrinsics.fy, plain.cloud.intrinsics.fy);
    EXPECT_DOUBLE_EQ(g.cloud.intrinsics.cx, plain.cloud.intrinsics.cx + dx);
    EXPECT_DOUBLE_EQ(g.cloud.intrinsics.cy, plain.cloud.intrinsics.cy + dy);
    EXPECT_EQ(g.stats.placed, plain.stats.placed);
    std::size_t points = 0;
    for (std::uint32_t v = 0; v < g.cloud.height; ++v)
      for (std::uint32_t u = 0; u < g.cloud.width; ++u) {
        const std::size_t px = std::size_t{v} * g.cloud.width + u;
        if (u < dx || v < dy) {
          ASSERT_EQ(g.source[px], vp::RegriddedCloud::kHole) << u << "," << v;
          ASSERT_FALSE(g.cloud.view().point(px).allFinite()) << u << "," << v;
          continue;
        }
        const std::size_t was = std::size_t{v - dy} * plain.cloud.width + (u - dx);
        ASSERT_EQ(g.source[px], plain.source[was]) << u << "," << v;
        if (g.source[px] == vp::RegriddedCloud::kHole) continue;
        ++points;
        for (int k = 0; k < 3; ++k) ASSERT_EQ(g.cloud.xyz[3 * px + k], plain.cloud.xyz[3 * was + k]);
      }
    EXPECT_EQ(points, shuffled.width);
    // The padded grid still segments into the scene's objects (the phase moves
    // the working sub-grid; the three objects stay three).
    EXPECT_EQ(vp::perceive(g.cloud.view(), {}).objects.size(), 3u) << dx << "," << dy;
  }
  // An absurd padding is refused with the values, not a huge allocation.
  vp::RegridOptions huge;
  huge.pad_left_px = 1u << 30;
  const vp::RegriddedCloud r = vp::regrid_unorganized(shuffled.view(), huge);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.refused.find("pad_left_px"), std::string::npos) << r.refused;
}

TEST(Regrid, OffByConfigurationKeepsTheVoxelPath) {
  std::vector<std::uint32_t> order;
  const vp::Cloud cloud = shuffled_points(vg_test::render(vg_test::three_object_scene(0.0015)), order);
  vp::SegmenterConfig off;
  off.regrid_unorganized = false;
  const vp::Segmentation seg = vp::segment(cloud.view(), off);
  EXPECT_FALSE(seg.regrid.attempted);
  EXPECT_TRUE(seg.warnings.empty());
  EXPECT_EQ(seg.clusters.size(), 3u);
  // Organized clouds never go through the pass.
  EXPECT_FALSE(vp::segment(vg_test::render(vg_test::three_object_scene(0.0015)).view(), {}).regrid.attempted);
#ifdef VACGRASP_TEST_HAS_PARAMS
  const vacgrasp::Params p = vacgrasp::Params::from_yaml_text("regrid_unorganized: false\n", "r.yaml", "component 'segmenter'");
  EXPECT_FALSE(vp::segmenter_config_from_params(p).regrid_unorganized);
#endif
}

TEST(Regrid, RealUnorganizedMosdScenesGetAGridAndTheirObjects) {
  // test56, test58: NaN-stripped Kinect clouds (no grid in the file). Gridded,
  // they go through the organized path; by object (label decade) at least as
  // many objects are found as the voxel path finds.
  const std::string dir = std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";
  if (!std::filesystem::exists(dir + "/test56.pcd")) GTEST_SKIP() << dir << " not found (not part of the project)";
  for (const char* name : {"test56", "test58"}) {
    const std::string path = dir + "/" + name + ".pcd";
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    ASSERT_EQ(cloud.height, 1u) << name;
    const std::vector<int> labels = vp::read_pcd_labels(path);
    const vp::Segmentation seg = vp::segment(cloud.view(), {});
    ASSERT_TRUE(seg.regrid.gridded) << name << ": " << seg.regrid.refused;
    EXPECT_GT(seg.regrid.lattice_u, 0.9) << name;  // a Kinect image: an exact lattice
    EXPECT_LT(seg.regrid.hidden, seg.regrid.points / 1000) << name;
    vp::SegmenterConfig off;
    off.regrid_unorganized = false;
    const vp::Segmentation voxel = vp::segment(cloud.view(), off);
    auto found = [&](const vp::Segmentation& s) {
      return vg_test::score_segmentation(labels, s, vg_test::Grouping::kObject).found;
    };
    EXPECT_GE(found(seg), found(voxel)) << name;
  }
}
