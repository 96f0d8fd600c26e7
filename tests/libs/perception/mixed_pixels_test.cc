// The mixed ("flying") pixel filter (libs/perception/src/mixed_pixels.cc) on frames
// of the synthetic ToF camera, which puts mixed pixels at depth edges, and of the
// structured-light camera, which does not.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>

#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "synthetic_cloud.hpp"

namespace vp = vacgrasp::perception;
namespace vs = vacgrasp::synthetic;

namespace {

vs::Scene box_scene(const vs::NoiseModel& noise, double distance_m = 0.8) {
  vs::Scene s;
  s.name = "mixed_pixels_test";
  s.noise = noise;
  vs::SceneObject o;
  o.name = "box";
  o.type = vs::ObjectType::kBox;
  o.box_size_m = {0.20, 0.12, 0.10};
  o.material = {"wood", 700.0, 0.0};
  s.objects.push_back(o);
  s.camera = vs::CameraPose::orbit({0, 0, 0.05}, distance_m, 50.0, 0.0);
  return s;
}

// Pixels more than 1 cm in depth from the surface at their centre: mixed. (A pixel at
// the table's outer edge, with nothing behind, has the table's depth: not counted.)
std::set<std::uint32_t> mid_air_pixels(const vs::Frame& f, const vs::Frame& exact) {
  std::set<std::uint32_t> out;
  for (std::size_t i = 0; i < f.depth_m.size(); ++i)
    if (std::isfinite(f.depth_m[i]) && std::isfinite(exact.depth_m[i]) && std::abs(f.depth_m[i] - exact.depth_m[i]) > 0.01)
      out.insert(static_cast<std::uint32_t>(i));
  return out;
}

}  // namespace

TEST(MixedPixels, ToFFlyingPixelsAreRejectedAndSurfacesKept) {
  vs::NoiseModel tof = vs::NoiseModel::time_of_flight();
  tof.tof.multipath = false;
  tof.tof.sigma_ref_m = 0.0;  // the mixing alone: every mid-air pixel is a mixed one
  for (double d : {0.6, 1.0}) {
    const vs::Scene s = box_scene(tof, d);
    vs::Scene e = s;
    e.noise = vs::NoiseModel::none();
    const vs::Frame f = vs::render(s, 2), exact = vs::render(e, 2);
    const std::set<std::uint32_t> mixed = mid_air_pixels(f, exact);
    const vp::Cloud cloud = vg_test::cloud_of(f);
    const std::vector<std::uint32_t> rejected = vp::find_mixed_pixels(cloud.view(), {});
    std::size_t hit = 0;
    for (std::uint32_t i : rejected) hit += mixed.count(i);
    ASSERT_GT(mixed.size(), 50u) << d << " m";
    EXPECT_GE(hit, 0.95 * mixed.size()) << d << " m: " << hit << " of " << mixed.size() << " mixed pixels rejected";
    // The rest: pixels at grazing incidence (the box's side walls seen edge-on).
    EXPECT_LT(rejected.size() - hit, 0.2 * rejected.size()) << d << " m";
  }
}

TEST(MixedPixels, StructuredLightFrameLosesFewPixels) {
  // No mixed pixels in this model: what is rejected is noise on steep table parts.
  for (double d : {0.6, 1.0}) {
    const vs::Frame f = vs::render(box_scene(vs::NoiseModel::kinect(), d), 2);
    const vp::Cloud cloud = vg_test::cloud_of(f);
    EXPECT_LT(vp::find_mixed_pixels(cloud.view(), {}).size(), 0.03 * f.valid_points()) << d << " m";
  }
}

TEST(MixedPixels, PerceiveRejectsThemOnlyWhenEnabledAndNotOnTheClassicChain) {
  const vs::Frame f = vs::render(box_scene(vs::NoiseModel::time_of_flight()), 1);
  const vp::Cloud cloud = vg_test::cloud_of(f);
  vp::PerceptionConfig config;
  EXPECT_FALSE(config.mixed_pixels.enabled);  // off by default
  EXPECT_EQ(vp::perceive(cloud.view(), config).mixed_pixels_rejected, 0u);
  config.mixed_pixels.enabled = true;
  const vp::SceneEstimate on = vp::perceive(cloud.view(), config);
  EXPECT_GT(on.mixed_pixels_rejected, 100u);
  ASSERT_EQ(on.objects.size(), 1u);
  config.mixed_pixels.enabled = false;
  EXPECT_EQ(vp::perceive(cloud.view(), config).mixed_pixels_rejected, 0u);
  config.mixed_pixels.enabled = true;
  config.segmenter.method = "pcl_classic";
  EXPECT_EQ(vp::perceive(cloud.view(), config).mixed_pixels_rejected, 0u);
}

TEST(MixedPixels, SurfaceSeenAtGrazingIncidenceKeepsItsInterior) {
  // A plane seen at 80 deg incidence: every pixel's neighbours lie nearly on its line
  // of sight (a run of "aligned" pixels), but it is one surface, not a step.
  vs::Scene s;
  s.noise = vs::NoiseModel::none();
  s.table.size_x_m = 8.0;
  s.table.size_y_m = 8.0;
  s.camera = vs::CameraPose::orbit({0, 0, 0}, 1.0, 10.0, 0.0);
  const vs::Frame f = vs::render(s, 1);
  const vp::Cloud cloud = vg_test::cloud_of(f);
  vp::MixedPixelFilterConfig c;
  c.max_ray_angle_deg = 15.0;
  // About half the image sees the table beyond 75 deg; only the rows where the incidence
  // crosses 75 deg (the ends of the aligned runs) may go.
  EXPECT_LT(vp::find_mixed_pixels(cloud.view(), c).size(), 0.02 * f.valid_points());
}

TEST(MixedPixels, UnorganizedCloudIsLeftAloneAndBadAngleIsNamed) {
  vp::Cloud c;
  c.xyz = {0, 0, 1, 0, 0, 1.1f, 0, 0, 1.2f};
  c.width = 3;
  c.height = 1;
  EXPECT_TRUE(vp::find_mixed_pixels(c.view(), {}).empty());
  vp::MixedPixelFilterConfig bad;
  bad.max_ray_angle_deg = 60.0;
  try {
    vp::find_mixed_pixels(c.view(), bad);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mixed_pixels.max_ray_angle_deg: expected in (0, 45], got 60"), std::string::npos)
        << e.what();
  }
}
