// The organized clustering (libs/perception/src/organized_clusters.cc): a
// narrow convex object stays one cluster; a concave crease between two wide
// surfaces still separates them.
#include <algorithm>
#include <cmath>
#include <map>
#include <vector>

#include <gtest/gtest.h>

#include "organized_clusters.hpp"
#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
namespace vd = vacgrasp::perception::detail;

namespace {

// The grid of test_scene.hpp (camera straight down, table 1 m below, 5 mm per
// pixel), every pixel a table point unless a test raises it; cluster_organized()
// on the points at least min_object_height_m above the table.
struct Scene : vg_test::GridScene {
  std::vector<double> height_m = std::vector<double>(W * H, 0.0);
  void raise(int u, int v, double h) { height_m[static_cast<std::size_t>(v) * W + u] = h; }
  // Sizes of the segments (points not dropped as veil), largest first.
  std::vector<int> segments() {
    const vp::SegmenterConfig config;
    std::vector<std::uint32_t> obj;
    std::vector<std::int32_t> candidate(W * H, -1);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        const std::size_t k = static_cast<std::size_t>(v) * W + u;
        const double h = height_m[k];
        set(u, v, {0.005f * (u - 30), 0.005f * (v - 30), static_cast<float>(1.0 - h)}, -1);
        if (h >= config.min_object_height_m) {
          candidate[k] = static_cast<std::int32_t>(obj.size());
          obj.push_back(static_cast<std::uint32_t>(k));
        }
      }
    vd::DisjointSets sets(obj.size());
    std::vector<unsigned char> veil(obj.size(), 0);
    vd::cluster_organized(W, H, pts, obj, candidate, config, sets, veil);
    std::map<std::int32_t, int> size;
    for (std::size_t i = 0; i < obj.size(); ++i)
      if (!veil[i]) ++size[sets.find(static_cast<std::int32_t>(i))];
    std::vector<int> sizes;
    for (const auto& [root, n] : size) sizes.push_back(n);
    std::sort(sizes.rbegin(), sizes.rend());
    return sizes;
  }
};

// One shape on the table at distance_m, Kinect-class depth noise (sigma 2.85 mm
// at 1 m, growing as z^2), rendered with `seed` and segmented with the defaults.
vp::Segmentation segment_one_shape(const vg_test::Shape& shape, double distance_m, unsigned seed,
                                   vg_test::Scene* scene_out = nullptr) {
  vg_test::Scene sc;
  sc.cam_distance_m = distance_m;
  sc.noise_sigma_at_1m = 0.00285;
  sc.seed = seed;
  sc.shapes = {shape};
  if (scene_out) *scene_out = sc;
  const vp::Cloud cloud = vg_test::render(sc);
  return vp::segment(cloud.view(), {});
}

}  // namespace

// A 2 cm round stick, 30 cm long, lying on the table 0.8-0.9 m from a camera
// at 50 deg elevation with Kinect-class depth noise (sigma 2.85 mm z^2): at the
// working spacing of the 5 mm leaf its points above the table band are a crest
// 3-4 pixels wide, so for an edge across it the crease test's normals beyond
// either end fall off the object. The edge pixels' own normals (one-sided
// differences), compared instead, used to differ by more than
// split_normal_angle_deg with a concave sign and cut the stick across into
// pieces (7 of these 12 frames; at 0.9 m pieces under cluster_min_points: the
// Table I stick missed).
TEST(OrganizedClusters, ANarrowConvexStickWithKinectNoiseIsOneCluster) {
  for (double distance_m : {0.8, 0.9})
    for (unsigned seed = 1; seed <= 6; ++seed) {
      vg_test::Shape stick;
      stick.kind = vg_test::Shape::kLyingCylinder;
      stick.size = {0.30, 0.02, 0.02};
      vg_test::Scene sc;
      const vp::Segmentation seg = segment_one_shape(stick, distance_m, seed, &sc);
      ASSERT_TRUE(seg.table_found);
      ASSERT_EQ(seg.clusters.size(), 1u) << "distance " << distance_m << " m, seed " << seed;
      // The whole length: its points' extent along the stick (world x) in the CCS.
      const Eigen::Vector3d axis = sc.dir_to_ccs(Eigen::Vector3d::UnitX());
      double lo = 1e9, hi = -1e9;
      for (const Eigen::Vector3f& p : seg.clusters[0].points) {
        lo = std::min(lo, axis.dot(p.cast<double>()));
        hi = std::max(hi, axis.dot(p.cast<double>()));
      }
      EXPECT_GT(hi - lo, 0.27) << "distance " << distance_m << " m, seed " << seed;
    }
}

// Two tilted faces meeting in a concave valley (70 deg between their normals,
// more than split_normal_angle_deg): each face has surface beyond the seam, so
// the crease still separates them.
TEST(OrganizedClusters, AConcaveCreaseBetweenTwoWideFacesStillSeparatesThem) {
  Scene s;
  const double slope = std::tan(35.0 * M_PI / 180.0);
  for (int v = 10; v < 50; ++v)
    for (int u = 10; u < 50; ++u) s.raise(u, v, 0.03 + slope * 0.005 * std::abs(u - 29.5));
  const std::vector<int> sizes = s.segments();
  ASSERT_GE(sizes.size(), 2u);
  EXPECT_GE(sizes[1], 0.3 * sizes[0]) << "two faces of comparable size, not one";
}

// A 2 x 2 cm square batten, 30 cm long, yaw 30 deg, 0.8-0.9 m away with
// Kinect-class noise: its side faces are 2-3 working pixels high, so their
// normals' windows reach the table along the face and carry the concave
// object/table corner. Compared across an edge running down the face, those
// normals looked like a seam and cut the batten across (old code: pieces in
// several of these frames). The crease test no longer takes a normal whose
// window reaches the table along the edge's own direction.
TEST(OrganizedClusters, ANarrowSquareBattenWithKinectNoiseIsOneCluster) {
  int split = 0;
  for (double distance_m : {0.8, 0.9})
    for (unsigned seed = 1; seed <= 6; ++seed) {
      vg_test::Shape batten;
      batten.kind = vg_test::Shape::kBox;
      batten.size = {0.30, 0.02, 0.02};
      batten.yaw_rad = 30.0 * M_PI / 180.0;
      const vp::Segmentation seg = segment_one_shape(batten, distance_m, seed);
      ASSERT_TRUE(seg.table_found);
      EXPECT_EQ(seg.clusters.size(), 1u) << "distance " << distance_m << " m, seed " << seed;
      if (seg.clusters.size() != 1u) ++split;
    }
  EXPECT_EQ(split, 0);
}
