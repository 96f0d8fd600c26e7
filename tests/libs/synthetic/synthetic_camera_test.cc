// The synthetic camera against analytic truth.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <cstring>
#include <set>

#include "vacgrasp/synthetic/synthetic_camera.hpp"

namespace vs = vacgrasp::synthetic;

namespace {

constexpr double kPi = 3.14159265358979323846;

vs::Scene top_down_scene(double height_m) {
  vs::Scene s;
  s.name = "test";
  s.camera = vs::CameraPose::look_at({0, 0, height_m}, {0, 0, 0});
  s.noise = vs::NoiseModel::none();
  s.table.size_x_m = 4.0;
  s.table.size_y_m = 4.0;
  return s;
}

vs::SceneObject box(double l, double w, double h) {
  vs::SceneObject o;
  o.name = "box";
  o.type = vs::ObjectType::kBox;
  o.box_size_m = {l, w, h};
  o.material = {"wood", 700.0, 0.0};
  return o;
}

std::size_t pixel(const vs::Frame& f, int u, int v) { return static_cast<std::size_t>(v) * f.width() + u; }

// Projects a CCS point to the nearest pixel.
std::pair<int, int> project(const vs::Intrinsics& in, const Eigen::Vector3d& p) {
  return {static_cast<int>(std::lround(in.fx * p.x() / p.z() + in.cx)),
          static_cast<int>(std::lround(in.fy * p.y() / p.z() + in.cy))};
}

double stddev(const std::vector<double>& v) {
  const double mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double ss = 0.0;
  for (double x : v) ss += (x - mean) * (x - mean);
  return std::sqrt(ss / (v.size() - 1));
}

}  // namespace

TEST(SyntheticCamera, BoxTopFaceDepthEqualsAnalyticDistanceWithoutNoise) {
  vs::Scene s = top_down_scene(1.0);
  s.objects.push_back(box(0.20, 0.10, 0.12));
  const vs::Frame f = vs::render(s);
  // Camera 1.0 m above the table, box top 0.12 m high: every top-face pixel is at z = 0.88.
  int top_pixels = 0;
  for (int v = 0; v < f.height(); ++v)
    for (int u = 0; u < f.width(); ++u) {
      const std::size_t i = pixel(f, u, v);
      if (f.labels[i] != 0) continue;
      // Inside the top face's image (the sides are not seen straight down except near the rim).
      if (std::abs(f.xyz[3 * i]) < 0.095 && std::abs(f.xyz[3 * i + 1]) < 0.045) {
        EXPECT_NEAR(f.depth_m[i], 0.88, 1e-6);
        ++top_pixels;
      }
    }
  // Expected area of the top face in the image: (0.19 * 525 / 0.88) * (0.09 * 525 / 0.88).
  EXPECT_NEAR(top_pixels, (0.19 * 525 / 0.88) * (0.09 * 525 / 0.88), 300);
  // Table pixels are at exactly 1.0 m.
  EXPECT_EQ(f.labels[pixel(f, 5, 5)], vs::kLabelTable);
  EXPECT_NEAR(f.depth_m[pixel(f, 5, 5)], 1.0, 1e-6);
}

TEST(SyntheticCamera, PointsAreBackProjectedThroughThePinholeModel) {
  vs::Scene s = top_down_scene(0.9);
  const vs::Frame f = vs::render(s);
  const int u = 100, v = 400;
  const std::size_t i = pixel(f, u, v);
  EXPECT_NEAR(f.xyz[3 * i], (u - 319.5) / 525.0 * 0.9, 1e-6);
  EXPECT_NEAR(f.xyz[3 * i + 1], (v - 239.5) / 525.0 * 0.9, 1e-6);
  EXPECT_NEAR(f.xyz[3 * i + 2], 0.9, 1e-6);
}

TEST(SyntheticCamera, LyingCylinderSilhouetteWidthMatchesTangentRays) {
  const double height = 0.8, r = 0.03;
  vs::Scene s = top_down_scene(height);
  vs::SceneObject c;
  c.name = "pin";
  c.type = vs::ObjectType::kLyingCylinder;
  c.radius_m = r;
  c.length_m = 0.3;
  s.objects.push_back(c);
  const vs::Frame f = vs::render(s);
  // The axis lies along world X = image u; across it (image v) the silhouette is bounded by the
  // tangent rays from the camera: half angle asin(r / D), D = distance to the axis.
  const double D = height - r;
  const double expected_px = 2.0 * 525.0 * std::tan(std::asin(r / D));
  int width_px = 0;
  for (int v = 0; v < f.height(); ++v) width_px += f.labels[pixel(f, 320, v)] == 0 ? 1 : 0;
  EXPECT_NEAR(width_px, expected_px, 1.5);
  // The top line is at depth D - r from the camera.
  EXPECT_NEAR(f.depth_m[pixel(f, 320, 240)], height - 2 * r, 2e-4);
  // Length along u: the ends at x = +-0.15 seen from the top line's depth or the cap.
  int length_px = 0;
  for (int u = 0; u < f.width(); ++u) length_px += f.labels[pixel(f, u, 240)] == 0 ? 1 : 0;
  EXPECT_NEAR(length_px, 0.3 * 525.0 / (height - 2 * r), 2.0);
}

TEST(SyntheticCamera, StandingCylinderTopIsADiscAtItsHeight) {
  vs::Scene s = top_down_scene(1.0);
  vs::SceneObject c;
  c.name = "bottle";
  c.type = vs::ObjectType::kStandingCylinder;
  c.radius_m = 0.04;
  c.height_m = 0.25;
  s.objects.push_back(c);
  const vs::Frame f = vs::render(s);
  int disc = 0;
  for (std::size_t i = 0; i < f.labels.size(); ++i)
    if (f.labels[i] == 0 && std::abs(f.depth_m[i] - 0.75) < 1e-6) ++disc;
  const double r_px = 0.04 * 525.0 / 0.75;
  EXPECT_NEAR(disc, kPi * r_px * r_px, 0.03 * kPi * r_px * r_px);
}

TEST(SyntheticCamera, HollowPipeShowsItsInsideThroughTheOpenEnd) {
  // Camera on the pipe's axis line, looking into the bore along it.
  const double R = 0.045, wall = 0.004, L = 0.4;
  vs::Scene s = top_down_scene(1.0);
  s.camera = vs::CameraPose::look_at({-0.8, 0.0, R + 0.01}, {0.0, 0.0, R - 0.02});
  vs::SceneObject pipe;
  pipe.name = "pipe";
  pipe.type = vs::ObjectType::kHollowPipe;
  pipe.radius_m = R;
  pipe.length_m = L;
  pipe.pipe_wall_m = wall;
  s.objects.push_back(pipe);
  vs::Scene solid = s;
  solid.objects[0].type = vs::ObjectType::kLyingCylinder;

  const vs::Frame fp = vs::render(s);
  const vs::Frame fs = vs::render(solid);
  const std::size_t centre = pixel(fp, 320, 240);
  // Solid: the centre ray hits the near end cap (x = -0.2), about 0.6 m away.
  ASSERT_EQ(fs.labels[centre], 0);
  EXPECT_NEAR(fs.depth_m[centre], 0.6, 0.005);
  // Pipe: the same ray goes into the bore and hits the inner wall (or passes out the far end).
  EXPECT_GT(fp.depth_m[centre], 0.65);
  // Some pixels of the pipe are the annular rim at the near end (depth ~0.6).
  int rim = 0, inside = 0;
  for (std::size_t i = 0; i < fp.labels.size(); ++i) {
    if (fp.labels[i] != 0) continue;
    if (std::abs(fp.depth_m[i] - 0.6) < 0.003) ++rim;
    if (fp.depth_m[i] > 0.62) ++inside;
  }
  EXPECT_GT(rim, 50);
  EXPECT_GT(inside, 500);
  // Truth: the top line, the material volume of the wall, the envelope.
  const auto& t = fp.truth.objects[0];
  EXPECT_NEAR(t.material_volume_m3, kPi * (R * R - (R - wall) * (R - wall)) * L, 1e-12);
  EXPECT_NEAR(t.envelope_volume_m3, kPi * R * R * L, 1e-12);
  EXPECT_TRUE(t.hollow);
}

TEST(SyntheticCamera, AxialNoiseGrowsWithDepthSquaredAsTheNguyenModel) {
  std::vector<double> measured, model;
  for (double h : {0.6, 1.0, 1.5, 2.5}) {
    vs::Scene s = top_down_scene(h);
    s.noise = vs::NoiseModel::none();
    s.noise.axial_noise = true;
    s.noise.axial_angle_coeff = 0.0;  // fronto-parallel table: only the z term
    const vs::Frame f = vs::render(s, 7);
    std::vector<double> residual;
    for (std::size_t i = 0; i < f.depth_m.size(); ++i)
      if (std::isfinite(f.depth_m[i])) residual.push_back(f.depth_m[i] - h);
    ASSERT_GT(residual.size(), 200000u);
    measured.push_back(stddev(residual));
    model.push_back(0.0012 + 0.0019 * (h - 0.4) * (h - 0.4));
    EXPECT_NEAR(measured.back(), model.back(), 0.02 * model.back()) << "at " << h << " m";
    // Unbiased.
    EXPECT_NEAR(std::accumulate(residual.begin(), residual.end(), 0.0) / residual.size(), 0.0,
                5.0 * model.back() / std::sqrt(static_cast<double>(residual.size())));
  }
  for (std::size_t i = 1; i < measured.size(); ++i) EXPECT_GT(measured[i], measured[i - 1]);
}

TEST(SyntheticCamera, AxialNoiseRisesAtSteepIncidence) {
  vs::NoiseModel n = vs::NoiseModel::kinect();
  EXPECT_NEAR(n.axial_sigma_m(1.0, 0.0), 0.0012 + 0.0019 * 0.36, 1e-12);
  EXPECT_LT(n.axial_sigma_m(1.0, 30 * kPi / 180) - n.axial_sigma_m(1.0, 0.0), 0.0001);
  EXPECT_GT(n.axial_sigma_m(1.0, 80 * kPi / 180), 3.0 * n.axial_sigma_m(1.0, 0.0));
}

TEST(SyntheticCamera, DisparityQuantisationStepIsDepthSquaredOverFocalBaselineSubpixel) {
  vs::Scene s = top_down_scene(1.0);
  s.camera = vs::CameraPose::orbit({0, 0, 0}, 1.2, 40.0, 0.0);
  s.noise = vs::NoiseModel::none();
  s.noise.quantize_disparity = true;
  const vs::Frame f = vs::render(s);
  std::set<float> levels;
  for (float z : f.depth_m)
    if (std::isfinite(z) && z > 1.1f && z < 1.3f) levels.insert(z);
  ASSERT_GT(levels.size(), 10u);
  std::vector<float> v(levels.begin(), levels.end());
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double z = 0.5 * (v[i] + v[i - 1]);
    const double expected = z * z / (525.0 * 0.075 * 8.0);
    EXPECT_NEAR(v[i] - v[i - 1], expected, 0.03 * expected) << "at " << z;
  }
  EXPECT_NEAR(s.noise.depth_step_m(1.0, 525.0), 1.0 / (525.0 * 0.075 * 8.0), 1e-12);
}

TEST(SyntheticCamera, SameSeedGivesIdenticalFramesDifferentSeedDiffers) {
  vs::Scene s = top_down_scene(1.0);
  s.noise = vs::NoiseModel::kinect();
  s.noise.lateral_sigma_px = 0.8;
  s.noise.random_dropout_probability = 0.01;
  s.objects.push_back(box(0.2, 0.1, 0.1));
  const vs::Frame a = vs::render(s, 11);
  const vs::Frame b = vs::render(s, 11);
  const vs::Frame c = vs::render(s, 12);
  const vs::Frame d = vs::render(s, 11, 1);
  ASSERT_EQ(a.xyz.size(), b.xyz.size());
  EXPECT_EQ(0, std::memcmp(a.xyz.data(), b.xyz.data(), a.xyz.size() * sizeof(float)));
  auto differing = [](const vs::Frame& x, const vs::Frame& y) {
    std::size_t n = 0;
    for (std::size_t i = 0; i < x.depth_m.size(); ++i) {
      const bool fx = std::isfinite(x.depth_m[i]), fy = std::isfinite(y.depth_m[i]);
      if (fx != fy || (fx && x.depth_m[i] != y.depth_m[i])) ++n;
    }
    return n;
  };
  EXPECT_GT(differing(a, c), a.depth_m.size() / 4);
  EXPECT_GT(differing(a, d), a.depth_m.size() / 4);  // another frame index: fresh noise
}

TEST(SyntheticCamera, PixelsWithoutAHitAreNaN) {
  vs::Scene s = top_down_scene(1.0);
  s.table.present = false;
  s.objects.push_back(box(0.2, 0.1, 0.1));
  const vs::Frame f = vs::render(s);
  std::size_t nothing = 0, hit = 0;
  for (std::size_t i = 0; i < f.labels.size(); ++i) {
    if (f.labels[i] == vs::kLabelNothing) {
      ++nothing;
      EXPECT_TRUE(std::isnan(f.xyz[3 * i]) && std::isnan(f.xyz[3 * i + 1]) && std::isnan(f.xyz[3 * i + 2]));
      EXPECT_TRUE(std::isnan(f.depth_m[i]));
    } else {
      ++hit;
      EXPECT_TRUE(std::isfinite(f.depth_m[i]));
    }
  }
  EXPECT_GT(nothing, 250000u);
  EXPECT_GT(hit, 3000u);
  const auto mm = vs::depth_mm(f);
  EXPECT_EQ(mm[0], 0);
  EXPECT_EQ(mm[pixel(f, 320, 240)], 900);
}

TEST(SyntheticCamera, GrazingDropoutsHappenAtGrazingAnglesNotAtNormalIncidence) {
  // Straight down: incidence below ~32 degrees everywhere -> no dropouts.
  vs::Scene s = top_down_scene(1.0);
  s.noise = vs::NoiseModel::none();
  s.noise.grazing_dropout = true;
  const vs::Frame down = vs::render(s, 3);
  EXPECT_EQ(down.valid_points(), down.depth_m.size());
  // Nearly horizontal view of the table: the far part is seen at 80-89 degrees.
  s.camera = vs::CameraPose::look_at({0, -1.5, 0.12}, {0, 0, 0});
  s.table.size_y_m = 8.0;
  const vs::Frame low = vs::render(s, 3);
  const Eigen::Vector3d n = low.truth.table_ccs.normal;
  int steep = 0, steep_dropped = 0, mild = 0, mild_dropped = 0;
  for (int v = 0; v < low.height(); ++v)
    for (int u = 0; u < low.width(); ++u) {
      const std::size_t i = pixel(low, u, v);
      if (low.labels[i] != vs::kLabelTable) continue;
      const Eigen::Vector3d ray = Eigen::Vector3d((u - 319.5) / 525, (v - 239.5) / 525, 1).normalized();
      const double incidence_deg = std::acos(std::abs(ray.dot(n))) * 180 / kPi;
      const bool dropped = !std::isfinite(low.depth_m[i]);
      if (incidence_deg > 88.0) {
        ++steep;
        steep_dropped += dropped;
      } else if (incidence_deg < 69.0) {
        ++mild;
        mild_dropped += dropped;
      }
    }
  ASSERT_GT(steep, 1000);
  EXPECT_EQ(steep_dropped, steep);
  ASSERT_GT(mild, 1000);
  EXPECT_EQ(mild_dropped, 0);
  // In between, the probability follows the smoothstep: about half at 79 degrees.
  EXPECT_NEAR(s.noise.dropout_probability(79.0 * kPi / 180), 0.5, 1e-9);
}

TEST(SyntheticCamera, ProjectorShadowBlanksTheTableOnOneSideOfATallObject) {
  vs::Scene s = top_down_scene(0.8);
  s.noise = vs::NoiseModel::none();
  s.noise.projector_shadow = true;  // projector at +x in CCS
  s.objects.push_back(box(0.1, 0.1, 0.3));
  const vs::Frame f = vs::render(s);
  int left = 0, right = 0;
  for (int v = 200; v < 280; ++v)
    for (int u = 0; u < f.width(); ++u) {
      const std::size_t i = pixel(f, u, v);
      if (f.labels[i] == vs::kLabelTable && !std::isfinite(f.depth_m[i])) (u < 320 ? left : right)++;
    }
  // The projector sits 7.5 cm to the camera's right: the shadow falls on the object's left (-x).
  EXPECT_GT(left, 80 * 5);
  EXPECT_EQ(right, 0);
}

TEST(SyntheticCamera, TruthMatchesTheRenderedGeometry) {
  vs::Scene s = top_down_scene(1.0);
  s.camera = vs::CameraPose::orbit({0.05, 0.02, 0}, 0.9, 55.0, 20.0);
  vs::SceneObject b = box(0.25, 0.18, 0.10);
  b.x_m = 0.05;
  b.y_m = 0.02;
  b.yaw_rad = 45 * kPi / 180;
  b.material = {"cardboard", 160.0, 0.004};
  s.objects.push_back(b);
  const vs::Frame f = vs::render(s);
  const auto& t = f.truth.objects[0];
  // The SCS origin projects onto the box's top face, and the depth there is its z.
  const auto [u, v] = project(f.intrinsics, t.scs_origin_ccs);
  ASSERT_EQ(f.labels[pixel(f, u, v)], 0);
  const Eigen::Vector3d p(f.xyz[3 * pixel(f, u, v)], f.xyz[3 * pixel(f, u, v) + 1], f.xyz[3 * pixel(f, u, v) + 2]);
  EXPECT_NEAR(t.scs_z_ccs.dot(p - t.scs_origin_ccs), 0.0, 1e-5);  // on the top plane
  EXPECT_LT((p - t.scs_origin_ccs).norm(), 0.003);
  // The top is 0.10 m above the table plane; the centroid 0.05 m.
  EXPECT_NEAR(f.truth.table_ccs.normal.dot(t.scs_origin_ccs) + f.truth.table_ccs.d, 0.10, 1e-9);
  EXPECT_NEAR(f.truth.table_ccs.normal.dot(t.centroid_ccs) + f.truth.table_ccs.d, 0.05, 1e-9);
  EXPECT_NEAR(t.scs_z_ccs.dot(f.truth.table_ccs.normal), 1.0, 1e-12);
  EXPECT_NEAR(t.dimensions_m.x(), 0.25, 1e-12);
  EXPECT_NEAR(t.envelope_volume_m3, 0.25 * 0.18 * 0.10, 1e-12);
  EXPECT_NEAR(t.material_volume_m3, 0.25 * 0.18 * 0.10 - 0.242 * 0.172 * 0.092, 1e-12);
  EXPECT_NEAR(t.mass_kg, 160.0 * t.material_volume_m3, 1e-12);
  // The table plane holds every table point.
  for (std::size_t i = 0; i < f.labels.size(); i += 97) {
    if (f.labels[i] != vs::kLabelTable) continue;
    const Eigen::Vector3d q(f.xyz[3 * i], f.xyz[3 * i + 1], f.xyz[3 * i + 2]);
    EXPECT_NEAR(f.truth.table_ccs.normal.dot(q) + f.truth.table_ccs.d, 0.0, 1e-5);
  }
  // The truth x axis is the box's long axis: its points spread along it.
  EXPECT_NEAR(std::abs(t.scs_x_ccs.dot(f.truth.table_ccs.normal)), 0.0, 1e-12);
  // Given mass overrides the material.
  s.objects[0].given_mass_kg = 0.3;
  EXPECT_DOUBLE_EQ(vs::compute_truth(s).objects[0].mass_kg, 0.3);
}

TEST(SyntheticCamera, OrbitAzimuthZeroPutsWorldXToTheImageRight) {
  const vs::CameraPose pose = vs::CameraPose::orbit({0, 0, 0}, 1.0, 45.0, 0.0);
  const Eigen::Matrix3d R = pose.T_world_camera.linear();
  EXPECT_NEAR(R.col(0).dot(Eigen::Vector3d::UnitX()), 1.0, 1e-12);  // image right = world +X
  EXPECT_LT(R.col(1).z(), 0.0);                                      // image down points down
  EXPECT_NEAR(pose.T_world_camera.translation().norm(), 1.0, 1e-12);
  EXPECT_LT(pose.T_world_camera.translation().y(), 0.0);
  EXPECT_THROW(vs::CameraPose::look_at({1, 1, 1}, {1, 1, 1}), std::invalid_argument);
}

TEST(SyntheticCamera, FloorBeyondTheTableIsSeenAtItsDepth) {
  vs::Scene s = top_down_scene(1.0);
  s.table.size_x_m = 0.6;
  s.table.size_y_m = 0.4;
  s.table.floor = true;
  s.table.height_m = 0.75;
  const vs::Frame f = vs::render(s);
  EXPECT_EQ(f.labels[pixel(f, 320, 240)], vs::kLabelTable);
  EXPECT_EQ(f.labels[pixel(f, 2, 2)], vs::kLabelFloor);
  EXPECT_NEAR(f.depth_m[pixel(f, 2, 2)], 1.75, 1e-6);
}

TEST(SyntheticCamera, InvalidProgrammaticSceneNamesTheField) {
  vs::Scene s = top_down_scene(1.0);
  s.objects.push_back(box(0.2, -0.1, 0.1));
  try {
    vs::render(s);
    FAIL() << "no error";
  } catch (const vs::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("size_m[1]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("-0.1"), std::string::npos) << e.what();
  }
}

TEST(SyntheticCamera, EmptySceneIsAllNaNAndObjectsBehindTheCameraAreNotSeen) {
  vs::Scene s = top_down_scene(1.0);
  s.noise = vs::NoiseModel::kinect();
  s.table.present = false;
  const vs::Frame empty = vs::render(s);
  EXPECT_EQ(empty.valid_points(), 0u);
  // A box above the camera (behind it: the camera looks down) and one straddling the camera plane.
  vs::SceneObject above = box(0.2, 0.2, 0.2);
  above.base_z_m = 1.5;
  vs::SceneObject straddling = box(0.2, 0.2, 0.4);
  straddling.x_m = 0.2;
  straddling.base_z_m = 0.8;
  s.objects = {above, straddling};
  const vs::Frame f = vs::render(s);
  EXPECT_EQ(f.truth.objects[0].visible_pixels, 0);
  EXPECT_GT(f.truth.objects[1].visible_pixels, 0);  // its lower part is in front of the camera
  for (std::size_t i = 0; i < f.labels.size(); ++i) {
    if (std::isfinite(f.depth_m[i])) {
      EXPECT_GT(f.depth_m[i], 0.0f);
    }
  }
}

TEST(SyntheticCamera, OversizedImageIsRejectedBeforeAllocating) {
  vs::Scene s = top_down_scene(1.0);
  s.intrinsics.width = 100000;
  EXPECT_THROW(vs::render(s), vs::SceneError);
}
