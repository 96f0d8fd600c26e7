// The table plane (segment.cc plane_candidates and the table choice): which
// RANSAC candidate wins and where it ends must not depend on the random sample
// its hypotheses come from (a new ransac_seed, or a sub-grid phase, which
// changes the sample the way a new seed does).
#include <cmath>

#include <gtest/gtest.h>

#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
using vg_test::Scene;
using vg_test::Shape;

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.dot(b)))) * 180.0 / M_PI;
}

// A 60 x 50 cm table, 0.9 m away (Kinect-class noise, 2.4 mm at 0.9 m), one
// end covered over `cover_m` of its length by four flat boxes (books, lids)
// `height_m` tall, 4 mm apart. A plane tilted by 1-2 deg holds the whole
// table inside the 10 mm band AND the box tops, so by inlier count it beats
// the table; the points scatter around the table plane (inside the band)
// but spread over the whole band around the tilted one.
Scene flat_boxes_at_one_end(double height_m, double cover_m) {
  Scene sc;
  sc.table_half_m = {0.3, 0.25};
  sc.noise_sigma_at_1m = 0.003;
  const int n = 4;
  for (int i = 0; i < n; ++i) {
    Shape s;
    s.size = {cover_m / n - 0.004, 0.45, height_m};
    s.center_xy = {0.3 - cover_m + (i + 0.5) * cover_m / n, 0.0};
    sc.shapes.push_back(s);
  }
  return sc;
}

}  // namespace

// Fails on the count-scored sample choice (7c76227): there the tilted plane
// won for every seed or for some (0.4-2.1 deg off, the table 1-5 mm off, the
// boxes lost in the table band).
TEST(TablePlane, FlatBoxesAtOneEndDoNotTiltTheTableForAnySeed) {
  for (const auto& [height_m, cover_m] : {std::pair{0.015, 0.10}, std::pair{0.017, 0.15}, std::pair{0.019, 0.15}}) {
    const Scene sc = flat_boxes_at_one_end(height_m, cover_m);
    const vp::Cloud cloud = vg_test::render(sc);
    const vp::Plane truth = sc.table_ccs();
    for (std::uint32_t seed = 1; seed <= 6; ++seed) {
      vp::SegmenterConfig cfg;
      cfg.ransac_seed = seed;
      const vp::Segmentation seg = vp::segment(cloud.view(), cfg);
      ASSERT_TRUE(seg.table_found) << seg.status;
      const std::string what = "boxes " + std::to_string(height_m) + " m tall over " + std::to_string(cover_m) +
                               " m, seed " + std::to_string(seed);
      EXPECT_LT(angle_deg(seg.table.normal, truth.normal), 0.3) << what;
      EXPECT_NEAR(seg.table.d, truth.d, 0.001) << what;
      EXPECT_EQ(seg.clusters.size(), 1u) << what << ": the boxes (one cluster, 4 mm apart) above the table band";
    }
  }
}

// Same points, another seed: the table is refitted to the same inliers, so it
// is the same plane to well under a tenth of a degree and a tenth of a mm.
TEST(TablePlane, TableDoesNotDependOnTheSeed) {
  const Scene sc = flat_boxes_at_one_end(0.017, 0.15);
  const vp::Cloud cloud = vg_test::render(sc);
  vp::Plane first;
  for (std::uint32_t seed = 1; seed <= 6; ++seed) {
    vp::SegmenterConfig cfg;
    cfg.ransac_seed = seed;
    const vp::Segmentation seg = vp::segment(cloud.view(), cfg);
    ASSERT_TRUE(seg.table_found) << seg.status;
    if (seed == 1) first = seg.table;
    EXPECT_LT(angle_deg(seg.table.normal, first.normal), 0.02) << "seed " << seed;
    EXPECT_NEAR(seg.table.d, first.d, 1e-4) << "seed " << seed;
  }
}
