// Unorganized clouds given an image grid by re-projection (regrid.hpp): the
// organized path segments them as it segments the image they came from; a
// cloud that is not one view from the origin is refused and the refusal said.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>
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

// ------------------------------------------------------------------ reference
// The pass as it was at 1a21e2e (session 14's rewrite must give the same grid,
// bit for bit): three roundings of every ray, the 5 x 5 cell search, a range
// per pixel. Kept verbatim but for the namespace and finite3.
namespace base_regrid {
using namespace vacgrasp::perception;
// The pitch is a median over neighbour pairs; below this many points no object
// of cluster_min_points (default 50) and a table could be in the cloud anyway.
constexpr std::size_t kMinPoints = 100;
// |x/z| or |y/z| beyond tan 80 deg: a pinhole grid there stretches pixels by
// more than 30x; no depth camera sees that wide (the widest ToF: +-60 deg).
constexpr double kMaxRayTan = 5.671;
// Points whose neighbours give the pitch: the median of 4096 spacings is exact
// on a lattice and within ~1 % of the middle on a distorted one, for little work.
constexpr std::size_t kPitchSamples = 4096;
// A neighbour is along an axis when its offset is within atan(0.5) = 26.57 deg of
// it: the lattice's diagonals (45 deg) and, with holes, the knight's move
// (exactly 26.57 deg, excluded by the strict test) are not spacings.
constexpr double kConeTan = 0.5;
// Regular spacing: the share of spacings within 25 % of the median. A pinhole
// lattice, holes and all, gives > 0.9, a lens-distorted one (+-10 % pitch) > 0.8;
// rays without a lattice (views merged, voxel centroids) give Rayleigh-like
// spacings, about 0.35 of them in that band.
constexpr double kRegularBand = 0.25;
constexpr double kMinRegularity = 0.5;
// Points per grid pixel: a depth image cropped to its table and stripped of
// NaNs keeps far more than 1 in 16 of its pixels (the mOSD clouds: 1 in 2); a
// sparser grid means the pitch is much finer than the points: not an image.
constexpr double kMinFill = 1.0 / 16;
// A dropped point farther than the kept one of its pixel by more than 10 pitches
// times the range is not on the kept point's surface (a surface at 84 deg to the
// ray, tan 84 deg = 9.5, changes depth by less across one pixel): it is behind
// another surface on the same ray, which one viewpoint cannot see.
constexpr double kHiddenSlope = 10.0;
// A single view meets that only where a collision (a distorted lattice) falls on
// a depth edge: far below 1 % of the points. Merged views: the other view's back
// faces and the table in the objects' shadows, several % at least.
constexpr double kMaxHiddenShare = 0.01;

// Padding bound (RegridOptions::pad_left_px / pad_top_px): a phase needs fewer
// lines than the organized path's step; the bound keeps the grid's size in range.
constexpr std::uint32_t kMaxPadPx = 4096;

// Nearest integer, halves away from zero (std::lround's rule), inline: std::round
// and std::lround are library calls without SSE4.1, 20+ instructions per point.
inline long round_to_long(double x) { return static_cast<long>(x + (x >= 0 ? 0.5 : -0.5)); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

RegriddedCloud refuse(RegriddedCloud out, const std::string& why) {
  out.ok = false;
  out.refused = why;
  out.cloud = Cloud{};
  out.source.clear();
  out.stats.gridded = false;
  out.stats.refused = why;
  return out;
}

std::string percent(double share) {
  std::ostringstream s;
  s.precision(share < 0.1 ? 2 : 3);
  s << 100.0 * share << " %";
  return s.str();
}

// Pixel coordinate of every ray on one axis: the least-squares line
// ray = pitch * k + offset through the rounded pixel numbers k (ray / pitch -
// phase), refined once. Returns the refined pitch and offset.
void fit_axis(const std::vector<double>& ray, double& pitch, double& offset) {
  for (int pass = 0; pass < 2; ++pass) {
    double sk = 0, sr = 0, skk = 0, skr = 0;
    const double inv = 1.0 / pitch;
    for (double r : ray) {
      const auto k = static_cast<double>(round_to_long((r - offset) * inv));
      sk += k, sr += r, skk += k * k, skr += k * r;
    }
    const double n = static_cast<double>(ray.size());
    const double det = n * skk - sk * sk;
    if (!(det > 0)) return;
    const double p = (n * skr - sk * sr) / det;
    if (!(p > 0) || std::abs(p / pitch - 1.0) > 0.05) return;  // a fit that moves the pitch 5 % is not a refinement
    pitch = p;
    offset = (sr - p * sk) / n;
  }
}

RegriddedCloud regrid_unorganized(const CloudView& cloud, const RegridOptions& options) {
  RegriddedCloud out;
  out.stats.attempted = true;
  const std::size_t n_in = cloud.xyz ? cloud.size() : 0;
  if (options.pad_left_px > kMaxPadPx || options.pad_top_px > kMaxPadPx)
    return refuse(std::move(out), "pad_left_px / pad_top_px: expected <= " + std::to_string(kMaxPadPx) + ", got " +
                                      std::to_string(options.pad_left_px) + " / " + std::to_string(options.pad_top_px));
  if (n_in > options.max_points)
    return refuse(std::move(out), std::to_string(n_in) + " points, more than max_input_points (" +
                                      std::to_string(options.max_points) + ")");
  // Rays of the finite points.
  std::vector<double> ra, rb;
  std::vector<std::uint32_t> idx;
  ra.reserve(n_in), rb.reserve(n_in), idx.reserve(n_in);
  std::size_t behind = 0, wide = 0;
  for (std::size_t i = 0; i < n_in; ++i) {
    const float* p = cloud.xyz + 3 * i;
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]))) continue;
    if (!(p[2] > 0.0f)) {
      ++behind;
      continue;
    }
    const double a = p[0] / static_cast<double>(p[2]), b = p[1] / static_cast<double>(p[2]);
    if (std::abs(a) > kMaxRayTan || std::abs(b) > kMaxRayTan) {
      ++wide;
      continue;
    }
    ra.push_back(a), rb.push_back(b), idx.push_back(static_cast<std::uint32_t>(i));
  }
  const std::size_t n = idx.size();
  out.stats.points = n;
  if (behind > 0)
    return refuse(std::move(out), std::to_string(behind) + " point(s) at or behind the camera plane (z <= 0): not a cloud in the camera frame");
  if (wide > 0)
    return refuse(std::move(out), std::to_string(wide) + " point(s) more than 80 deg off the optical axis: not a pinhole camera's view");
  if (n < kMinPoints)
    return refuse(std::move(out), std::to_string(n) + " finite point(s): too few to estimate a pixel pitch (need " +
                                      std::to_string(kMinPoints) + ")");

  // 1. Pitch. Ray cells of the mean spacing the bounding box allows (not finer
  // than the real pitch, since the points cannot fill more than their box).
  const auto [amin_it, amax_it] = std::minmax_element(ra.begin(), ra.end());
  const auto [bmin_it, bmax_it] = std::minmax_element(rb.begin(), rb.end());
  const double amin = *amin_it, bmin = *bmin_it;
  const double span_a = *amax_it - amin, span_b = *bmax_it - bmin;
  if (!(span_a > 0) || !(span_b > 0))
    return refuse(std::move(out), "all rays on one line (ray extent " + std::to_string(span_a) + " x " +
                                      std::to_string(span_b) + "): no image to grid");
  const double cell = std::sqrt(span_a * span_b / static_cast<double>(n));
  const auto cw = static_cast<std::size_t>(span_a / cell) + 1, ch = static_cast<std::size_t>(span_b / cell) + 1;
  std::vector<std::uint32_t> start(cw * ch + 1, 0), order(n);
  std::vector<std::uint32_t> cell_of(n);
  const double inv_cell = 1.0 / cell;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t cx = std::min(cw - 1, static_cast<std::size_t>((ra[i] - amin) * inv_cell));
    const std::size_t cy = std::min(ch - 1, static_cast<std::size_t>((rb[i] - bmin) * inv_cell));
    cell_of[i] = static_cast<std::uint32_t>(cy * cw + cx);
    ++start[cell_of[i] + 1];
  }
  for (std::size_t c = 0; c < cw * ch; ++c) start[c + 1] += start[c];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) order[fill[cell_of[i]]++] = static_cast<std::uint32_t>(i);
  }
  // The 5 x 5 cells around a sample reach 2 cells: the axis pitch is found even
  // when one axis' pitch is up to 4x the other's (the cell is their mean).
  std::vector<double> spacing_a, spacing_b;
  const std::size_t stride = std::max<std::size_t>(1, n / kPitchSamples);
  for (std::size_t i = 0; i < n; i += stride) {
    const long cx = static_cast<long>(cell_of[i] % cw), cy = static_cast<long>(cell_of[i] / cw);
    double best_a = INFINITY, best_b = INFINITY;
    for (long dy = -2; dy <= 2; ++dy)
      for (long dx = -2; dx <= 2; ++dx) {
        const long x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= static_cast<long>(cw) || y >= static_cast<long>(ch)) continue;
        const std::size_t c = static_cast<std::size_t>(y) * cw + static_cast<std::size_t>(x);
        for (std::uint32_t k = start[c]; k < start[c + 1]; ++k) {
          const std::uint32_t j = order[k];
          const double da = std::abs(ra[j] - ra[i]), db = std::abs(rb[j] - rb[i]);
          if (db < kConeTan * da) best_a = std::min(best_a, da);
          if (da < kConeTan * db) best_b = std::min(best_b, db);
        }
      }
    if (std::isfinite(best_a)) spacing_a.push_back(best_a);
    if (std::isfinite(best_b)) spacing_b.push_back(best_b);
  }
  const std::size_t samples = (n + stride - 1) / stride;
  if (spacing_a.size() < samples / 4 || spacing_b.size() < samples / 4)
    return refuse(std::move(out), "no neighbouring rays along the image axes (" + std::to_string(spacing_a.size()) + " and " +
                                      std::to_string(spacing_b.size()) + " of " + std::to_string(samples) +
                                      " sampled points have one): not a depth image");
  double pitch_a = median(spacing_a), pitch_b = median(spacing_b);
  std::size_t regular = 0;
  for (double s : spacing_a) regular += std::abs(s / pitch_a - 1.0) <= kRegularBand ? 1 : 0;
  for (double s : spacing_b) regular += std::abs(s / pitch_b - 1.0) <= kRegularBand ? 1 : 0;
  out.stats.regularity = static_cast<double>(regular) / static_cast<double>(spacing_a.size() + spacing_b.size());
  if (out.stats.regularity < kMinRegularity)
    return refuse(std::move(out), "no regular pixel spacing: " + percent(out.stats.regularity) +
                                      " of the neighbour spacings within 25 % of the median (a depth image: > 80 %)");

  // 2. Phase (circular mean over the sample), then the least-squares lattice.
  auto phase = [&](const std::vector<double>& ray, double pitch, double& coherence) {
    double c = 0, s = 0;
    std::size_t m = 0;
    for (std::size_t i = 0; i < n; i += stride, ++m) {
      const double t = 2.0 * M_PI * ray[i] / pitch;
      c += std::cos(t), s += std::sin(t);
    }
    coherence = std::hypot(c, s) / static_cast<double>(m);
    return std::atan2(s, c) / (2.0 * M_PI) * pitch;  // the offset of pixel 0's ray
  };
  double offset_a = phase(ra, pitch_a, out.stats.lattice_u), offset_b = phase(rb, pitch_b, out.stats.lattice_v);
  fit_axis(ra, pitch_a, offset_a);
  fit_axis(rb, pitch_b, offset_b);

  // 3. Placement.
  std::vector<long> ku(n), kv(n);
  long umin = 0, umax = 0, vmin = 0, vmax = 0;
  const double inv_a = 1.0 / pitch_a, inv_b = 1.0 / pitch_b;
  for (std::size_t i = 0; i < n; ++i) {
    ku[i] = round_to_long((ra[i] - offset_a) * inv_a);
    kv[i] = round_to_long((rb[i] - offset_b) * inv_b);
    if (i == 0 || ku[i] < umin) umin = ku[i];
    if (i == 0 || ku[i] > umax) umax = ku[i];
    if (i == 0 || kv[i] < vmin) vmin = kv[i];
    if (i == 0 || kv[i] > vmax) vmax = kv[i];
  }
  // The grid's border: the organized path flags a cluster on it as cut by the
  // image border (QUALITY_CUT_BY_BORDER). An outermost line at least half full
  // is where the sensor's field of view cut the scene (the table runs into it);
  // a sparser one is only where the points end (out of range, cropped, NaNs
  // removed: a bottle top that is the cloud's highest point is not cut), so
  // that side gets one empty line and a cluster there is not flagged.
  {
    std::size_t left = 0, right = 0, top = 0, bottom = 0;
    for (std::size_t i = 0; i < n; ++i) {
      left += ku[i] == umin, right += ku[i] == umax, top += kv[i] == vmin, bottom += kv[i] == vmax;
    }
    const auto full_column = static_cast<double>(vmax - vmin + 1), full_row = static_cast<double>(umax - umin + 1);
    umin -= 2 * left < full_column ? 1 : 0;
    umax += 2 * right < full_column ? 1 : 0;
    vmin -= 2 * top < full_row ? 1 : 0;
    vmax += 2 * bottom < full_row ? 1 : 0;
  }
  // The grid as a camera whose image starts that many pixels earlier (RegridOptions).
  umin -= static_cast<long>(options.pad_left_px);
  vmin -= static_cast<long>(options.pad_top_px);
  const auto W = static_cast<std::size_t>(umax - umin + 1), H = static_cast<std::size_t>(vmax - vmin + 1);
  out.stats.width = static_cast<std::uint32_t>(W);
  out.stats.height = static_cast<std::uint32_t>(H);
  out.stats.intrinsics = {1.0 / pitch_a, 1.0 / pitch_b, -offset_a / pitch_a - static_cast<double>(umin),
                          -offset_b / pitch_b - static_cast<double>(vmin)};
  if (W * H > options.max_pixels || H < 2)
    return refuse(std::move(out), "the grid would be " + std::to_string(W) + " x " + std::to_string(H) +
                                      " pixels (at most " + std::to_string(options.max_pixels) + ", at least 2 rows)");
  if (static_cast<double>(n) < kMinFill * static_cast<double>(W * H))
    return refuse(std::move(out), "the grid (" + std::to_string(W) + " x " + std::to_string(H) + ") would hold " +
                                      percent(static_cast<double>(n) / static_cast<double>(W * H)) +
                                      " points per pixel (at least 6.25 %): the points do not form an image");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  out.cloud.width = static_cast<std::uint32_t>(W);
  out.cloud.height = static_cast<std::uint32_t>(H);
  out.cloud.intrinsics = out.stats.intrinsics;
  out.cloud.xyz.assign(3 * W * H, nan);
  out.source.assign(W * H, RegriddedCloud::kHole);
  std::vector<float> range(W * H, INFINITY);
  const double hidden_step = kHiddenSlope * std::sqrt(pitch_a * pitch_b);
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t px = static_cast<std::size_t>(kv[i] - vmin) * W + static_cast<std::size_t>(ku[i] - umin);
    const float* p = cloud.xyz + 3 * static_cast<std::size_t>(idx[i]);
    const float r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (out.source[px] != RegriddedCloud::kHole) {
      ++out.stats.collisions;
      const float near = std::min(r, range[px]), far = std::max(r, range[px]);
      if (far - near > hidden_step * near) ++out.stats.hidden;
      if (r >= range[px]) continue;
    } else {
      ++out.stats.placed;
    }
    range[px] = r;
    out.source[px] = idx[i];
    std::copy(p, p + 3, out.cloud.xyz.begin() + 3 * px);
  }
  const double hidden_share = static_cast<double>(out.stats.hidden) / static_cast<double>(n);
  if (hidden_share > kMaxHiddenShare)
    return refuse(std::move(out), percent(hidden_share) +
                                      " of the points lie behind a nearer surface on their own ray (one viewpoint: < 1 %): "
                                      "not a single view from the origin (merged views, or not the camera frame)");
  if (cloud.rgb) {
    out.cloud.rgb.assign(3 * W * H, 0);
    for (std::size_t px = 0; px < W * H; ++px)
      if (out.source[px] != RegriddedCloud::kHole)
        std::copy(cloud.rgb + 3 * static_cast<std::size_t>(out.source[px]),
                  cloud.rgb + 3 * static_cast<std::size_t>(out.source[px]) + 3, out.cloud.rgb.begin() + 3 * px);
  }
  out.ok = true;
  out.stats.gridded = true;
  return out;
}

}  // namespace base_regrid

namespace {

bool same_bits(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

// Every field of the two passes' results, exactly.
void expect_same_grid(const vp::RegriddedCloud& a, const vp::RegriddedCloud& b, const std::string& what) {
  EXPECT_EQ(a.ok, b.ok) << what;
  EXPECT_EQ(a.refused, b.refused) << what;
  EXPECT_EQ(a.stats.gridded, b.stats.gridded) << what;
  EXPECT_EQ(a.stats.refused, b.stats.refused) << what;
  EXPECT_EQ(a.stats.width, b.stats.width) << what;
  EXPECT_EQ(a.stats.height, b.stats.height) << what;
  EXPECT_EQ(a.stats.points, b.stats.points) << what;
  EXPECT_EQ(a.stats.placed, b.stats.placed) << what;
  EXPECT_EQ(a.stats.collisions, b.stats.collisions) << what;
  EXPECT_EQ(a.stats.hidden, b.stats.hidden) << what;
  EXPECT_EQ(a.stats.lattice_u, b.stats.lattice_u) << what;
  EXPECT_EQ(a.stats.lattice_v, b.stats.lattice_v) << what;
  EXPECT_EQ(a.stats.regularity, b.stats.regularity) << what;
  EXPECT_EQ(a.stats.intrinsics.fx, b.stats.intrinsics.fx) << what;
  EXPECT_EQ(a.stats.intrinsics.fy, b.stats.intrinsics.fy) << what;
  EXPECT_EQ(a.stats.intrinsics.cx, b.stats.intrinsics.cx) << what;
  EXPECT_EQ(a.stats.intrinsics.cy, b.stats.intrinsics.cy) << what;
  EXPECT_EQ(a.cloud.width, b.cloud.width) << what;
  EXPECT_EQ(a.cloud.height, b.cloud.height) << what;
  EXPECT_EQ(a.cloud.intrinsics.fx, b.cloud.intrinsics.fx) << what;
  EXPECT_EQ(a.cloud.intrinsics.cx, b.cloud.intrinsics.cx) << what;
  EXPECT_TRUE(same_bits(a.cloud.xyz, b.cloud.xyz)) << what;
  EXPECT_TRUE(a.cloud.rgb == b.cloud.rgb) << what;
  EXPECT_TRUE(a.source == b.source) << what;
}

// The rays of an organized cloud bent by radial lens distortion
// (r' = r (1 + k1 r^2), the pitch changing by ~3 k1 r^2 over the image).
vp::Cloud distorted(const vp::Cloud& organized, double k1) {
  vp::Cloud out = organized;
  for (std::size_t i = 0; i + 2 < out.xyz.size(); i += 3) {
    const double a = out.xyz[i] / out.xyz[i + 2], b = out.xyz[i + 1] / out.xyz[i + 2];
    const double f = 1.0 + k1 * (a * a + b * b);
    out.xyz[i] = static_cast<float>(out.xyz[i] * f), out.xyz[i + 1] = static_cast<float>(out.xyz[i + 1] * f);
  }
  return out;
}

}  // namespace

TEST(Regrid, SameGridAsTheSession13PassOnEveryKindOfCloud) {
  // The pass rounds every ray once where the fit provably keeps its pixel
  // numbers, searches the 5 x 5 cells only when the inner 3 x 3 do not settle
  // the spacing, counts the border lines from their ray cells and keeps no
  // range per pixel: none of that may change a bit of the grid, the pinhole
  // or the statistics. Clouds with holes (NaN-stripped, points dropped at
  // random), lens distortion (the fit's rounding passes taken), cropped
  // borders, colour and duplicate points, another camera, and the refusals.
  std::vector<std::pair<std::string, vp::Cloud>> clouds;
  std::vector<std::uint32_t> order;
  const vp::Cloud three = vg_test::render(vg_test::three_object_scene(0.0015));
  clouds.emplace_back("three objects, shuffled", shuffled_points(three, order));
  {
    vg_test::Scene sc = vg_test::three_object_scene(0.0015);
    sc.table_half_m = {3.0, 3.0};
    clouds.emplace_back("full frame, shuffled", shuffled_points(vg_test::render(sc), order));
  }
  for (double k1 : {0.02, 0.08, -0.05, 0.2})
    clouds.emplace_back("distorted k1 " + std::to_string(k1), shuffled_points(distorted(three, k1), order));
  {
    std::vector<float> xyz;
    for (std::size_t i = 0; i < three.width * three.height; ++i) {
      const Eigen::Vector3f p = three.view().point(i);
      if (p.allFinite()) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    }
    clouds.emplace_back("row-major NaN-stripped", point_list(xyz));
  }
  {
    std::mt19937 rng(3);
    std::bernoulli_distribution keep(0.6);
    std::vector<float> xyz;
    for (std::size_t i = 0; i < three.width * three.height; ++i) {
      const Eigen::Vector3f p = three.view().point(i);
      if (p.allFinite() && keep(rng)) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
    }
    clouds.emplace_back("40 % dropped at random", point_list(xyz));
  }
  {
    vg_test::Scene sc = vg_test::three_object_scene(0.0);
    sc.width = 1280, sc.height = 720, sc.fx = 910, sc.fy = 912, sc.cx = 641.3, sc.cy = 358.2;
    const vp::Cloud organized = vg_test::render(sc);
    for (float crop : {0.3f, 0.12f}) {
      std::vector<float> xyz;
      for (std::size_t i = 0; i < organized.width * organized.height; ++i) {
        const Eigen::Vector3f p = organized.view().point(i);
        if (p.allFinite() && std::abs(p.x()) < crop && p.y() > -0.2f) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
      }
      clouds.emplace_back("1280 x 720 cropped " + std::to_string(crop), point_list(xyz));
    }
    clouds.emplace_back("1280 x 720 distorted", shuffled_points(distorted(organized, 0.1), order));
  }
  {
    vg_test::Scene sc = vg_test::three_object_scene(0.0);
    sc.shapes[0].rgb = Eigen::Vector3i(200, 30, 30);
    vp::Cloud cloud = shuffled_points(vg_test::render(sc), order);
    const std::size_t n = cloud.width;
    for (std::size_t j = 0; j < n; j += 50) {
      for (int a = 0; a < 3; ++a) cloud.xyz.push_back((j % 100 ? 1.01f : 0.99f) * cloud.xyz[3 * j + a]);
      cloud.rgb.insert(cloud.rgb.end(), {0, 0, 255});
    }
    cloud.width = static_cast<std::uint32_t>(cloud.xyz.size() / 3);
    clouds.emplace_back("colour and duplicates", cloud);
  }
  {
    vg_test::Scene a = vg_test::three_object_scene(0.0015);
    vg_test::Scene b = a;
    b.cam_azimuth_deg = 60;
    b.seed = 2;
    std::vector<float> xyz = finite_points_in(vg_test::render(a), Eigen::Isometry3d::Identity());
    const std::vector<float> other = finite_points_in(vg_test::render(b), a.T_world_ccs().inverse() * b.T_world_ccs());
    xyz.insert(xyz.end(), other.begin(), other.end());
    clouds.emplace_back("merged views (refused)", point_list(xyz));
  }
  {
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-0.4f, 0.4f), z(0.8f, 1.0f);
    std::vector<float> xyz;
    for (int i = 0; i < 50000; ++i) xyz.insert(xyz.end(), {u(rng), u(rng), z(rng)});
    clouds.emplace_back("random rays (refused)", point_list(xyz));
  }
  const std::string dir = std::string(VACGRASP_SOURCE_DIR) + "/../shared/data/real/mosd";
  for (const char* name : {"test56", "test58"})
    if (std::filesystem::exists(dir + "/" + name + ".pcd")) clouds.emplace_back(name, vp::read_cloud_file(dir + "/" + name + ".pcd", {}, 0.001));
  std::size_t gridded = 0;
  for (const auto& [what, cloud] : clouds) {
    for (const auto& [dx, dy] : {std::pair<std::uint32_t, std::uint32_t>{0, 0}, {1, 2}}) {
      vp::RegridOptions options;
      options.pad_left_px = dx, options.pad_top_px = dy;
      const vp::RegriddedCloud now = vp::regrid_unorganized(cloud.view(), options);
      const vp::RegriddedCloud was = base_regrid::regrid_unorganized(cloud.view(), options);
      expect_same_grid(now, was, what + " pad " + std::to_string(dx) + "," + std::to_string(dy));
      gridded += now.ok ? 1 : 0;
    }
  }
  EXPECT_GE(gridded, 2 * (clouds.size() - 2));  // all but the two refused ones
}
