// Geometry at edges (issue 13): thin objects' widths on every camera model, and
// the lying cylinder's section fit against a time-of-flight camera's multipath
// (libs/perception/src/cluster_geometry.cc, its use in estimate.cc).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "cluster_geometry.hpp"
#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "synthetic_cloud.hpp"

namespace vp = vacgrasp::perception;
namespace vs = vacgrasp::synthetic;

namespace {

vs::NoiseModel model(const std::string& name) {
  if (name == "tof") return vs::NoiseModel::time_of_flight();
  if (name == "active_stereo") return vs::NoiseModel::active_stereo();
  if (name == "none") return vs::NoiseModel::none();
  return vs::NoiseModel::kinect();
}

struct Measured {
  bool found = false;
  double width_err_m = 0;  // MVOBB minor extent - true width
  double volume_err = 0;   // (estimated - true) / true volume (the envelope's)
  double mass_err = 0;     // (estimated - true) / true mass
  double fill_rate = 0;    // the estimate's filling rate
  Eigen::Vector3d scs_err = Eigen::Vector3d::Zero();  // SCS origin error along the true SCS axes
  double normal_err_deg = 0;  // angle between the estimated and the true SCS z (the top's normal)
};

// The scene's object seen from `distance_m` (elevation 50 deg, as Table I), one seed.
Measured measure(const std::string& scene_file, const std::string& noise, double distance_m, int seed,
                 const vp::PerceptionConfig& config = vp::PerceptionConfig{}) {
  vs::Scene scene = vs::load_scene(std::string(VACGRASP_SOURCE_DIR) + "/config/scenes/" + scene_file);
  scene.noise = model(noise);
  const vs::SceneTruth truth0 = vs::compute_truth(scene);
  const Eigen::Vector3d target = truth0.T_world_camera * truth0.objects[0].scs_origin_ccs;
  scene.camera = vs::CameraPose::orbit(target, distance_m, 50.0, 0.0);
  const vs::Frame frame = vs::render(scene, static_cast<std::uint64_t>(seed));
  const vp::SceneEstimate est = vp::perceive(vg_test::view_of(frame), config);
  const vs::ObjectTruth& t = frame.truth.objects[0];
  Measured m;
  double best = 0.10;
  for (const auto& o : est.objects) {
    const double d = (o.g_obj_ccs - t.centroid_ccs).norm();
    if (d >= best) continue;
    best = d;
    m.found = true;
    m.width_err_m = o.dimensions_m.y() - t.dimensions_m.y();
    m.volume_err = (o.volume_m3 - t.envelope_volume_m3) / t.envelope_volume_m3;
    m.mass_err = (o.mass_kg - t.mass_kg) / t.mass_kg;
    m.fill_rate = o.fill_rate;
    m.scs_err = t.T_ccs_scs.linear().transpose() * (o.scs_in_ccs.position - t.scs_origin_ccs);
    const double cos_n = std::clamp(o.scs_in_ccs.rotation.col(2).dot(t.T_ccs_scs.linear().col(2)), -1.0, 1.0);
    m.normal_err_deg = std::acos(cos_n) * 180.0 / M_PI;
  }
  return m;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? std::nan("") : v[v.size() / 2];
}

}  // namespace

// A 2 cm round stick keeps 8 mm above the 12 mm object height cut, 3-4 working
// samples across: its width comes from the section circle resting on the table
// (diameter = crest height), not from the extent of what is left. Median over
// 0.6, 1.0 and 1.4 m (one seed: the full statistics are the accuracy bench's).
void expect_stick_width_within_2mm(const std::string& noise) {
  std::vector<double> abs_err;
  for (double d : {0.6, 1.0, 1.4}) {
    const Measured m = measure("thin_stick_2cm_0deg.yaml", noise, d, 1);
    ASSERT_TRUE(m.found) << noise << " d=" << d;
    abs_err.push_back(std::abs(m.width_err_m));
  }
  EXPECT_LE(median(abs_err), 0.002) << noise << ": median |width error| " << 1000 * median(abs_err) << " mm";
}

TEST(ThinObjects, TwoCentimetreStickWidthIsWithinTwoMillimetresOnTheKinectModel) {
  expect_stick_width_within_2mm("kinect");
}
TEST(ThinObjects, TwoCentimetreStickWidthIsWithinTwoMillimetresOnTheActiveStereoModel) {
  expect_stick_width_within_2mm("active_stereo");
}
TEST(ThinObjects, TwoCentimetreStickWidthIsWithinTwoMillimetresOnTheToFModel) { expect_stick_width_within_2mm("tof"); }

// The ToF camera's ranges on a lying cylinder's lower flank come back long (the
// table reflects light into the concave corner): the section fit on the
// upper arc keeps the crest line, across the axis, within 2 mm.
TEST(ThinObjects, ToFMultipathDoesNotMoveALyingCylindersTopLineAcrossItsAxis) {
  // Before the upper-arc fit: 3-5 mm on both (docs/benchmarks.md, "Camera models").
  for (const std::string scene : {"rolling_pin_0deg.yaml", "wood_stick_0deg.yaml"}) {
    std::vector<double> abs_y;
    for (double d : {0.6, 0.8, 1.0}) {
      const Measured m = measure(scene, "tof", d, 1);
      ASSERT_TRUE(m.found) << scene << " d=" << d;
      abs_y.push_back(std::abs(m.scs_err.y()));
    }
    EXPECT_LE(median(abs_y), 0.002) << scene << ": median |Y error| " << 1000 * median(abs_y) << " mm";
  }
}

// The section fit itself: points of a circle resting on the table, its lower
// flank pushed 6 mm along the view (as multipath does); the fit on the cap
// finds the true centre, the fit on every point does not.
TEST(ThinObjects, SectionFitIgnoresABiasedLowerFlank) {
  const double r = 0.025, c = 0.010;
  std::vector<Eigen::Vector2d> pts;
  for (int i = 0; i <= 120; ++i) {
    const double a = -0.7 * M_PI + 1.4 * M_PI * i / 120.0;  // from the crest (a = 0) down both flanks
    Eigen::Vector2d p(c + r * std::sin(a), r + r * std::cos(a));
    if (p.y() < r) p.x() -= 0.006 * (1.0 - p.y() / r);  // the near flank, low: ranges too long
    if (p.y() >= 0.012) pts.push_back(p);               // the object height cut
  }
  const vacgrasp::perception::detail::TableCircle fit =
      vacgrasp::perception::detail::fit_circle_on_table(pts, c + 0.003, 0.8 * r, 0.004);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.c, c, 0.0005);
  EXPECT_NEAR(fit.r, r, 0.0005);
}

// A circle that holds only a short arc (2 cm stick, 3 samples across): the cap
// is not used (too few samples across), the whole arc and the table give c, r.
TEST(ThinObjects, SectionFitOfAShortArcRestsOnTheTable) {
  const double r = 0.010, c = -0.004;
  std::vector<Eigen::Vector2d> pts;
  for (double u = -0.0075; u <= 0.0096; u += 0.0045)  // 4 samples across, many along (repeated)
    for (int k = 0; k < 30; ++k) pts.emplace_back(c + u, r + std::sqrt(r * r - u * u));
  const vacgrasp::perception::detail::TableCircle fit =
      vacgrasp::perception::detail::fit_circle_on_table(pts, c, r * 1.05, 0.0045);
  ASSERT_TRUE(fit.ok);
  EXPECT_NEAR(fit.c, c, 0.0003);
  EXPECT_NEAR(2 * fit.r, 0.020, 0.0005);
}

// A lying cylinder's length from its top silhouette: a position along the
// axis counts when any row of the section is on there. Rows 0..6, crest 3,
// section +-1 (rows 2..4), 10 columns of 1 cm over [0, 0.10] m: row 3 (the
// crest) is patchy, rows 2 and 4 fill its gaps except columns 6 and 7;
// row 0 (outside the section) fills everything and does not count. One row
// (the old cylinder_length_row: the crest, at least half as full as the
// fullest) gave 0.6.
TEST(ThinObjects, ALyingCylindersLengthCountsAPositionThatAnyRowOfItsSectionSaw) {
  namespace d = vacgrasp::perception::detail;
  const int nx = 10, ny = 7;
  std::vector<unsigned char> on(static_cast<std::size_t>(nx) * ny, 0);
  auto row = [&](int b, const char* cells) {
    for (int a = 0; a < nx; ++a) on[static_cast<std::size_t>(b) * nx + a] = cells[a] == '#';
  };
  row(0, "##########");
  row(2, "#.#.#.....");
  row(3, "##..##..##");
  row(4, ".#.#....#.");
  EXPECT_NEAR(d::cylinder_length_fraction(on, nx, ny, 0.0, 0.01, 3, 1, 0.0, 0.10), 0.8, 1e-9);
  // [x0, x1] bounds the count: half of column 0 and all of 1..4 -> 4.5 of 4.5 cm.
  EXPECT_NEAR(d::cylinder_length_fraction(on, nx, ny, 0.0, 0.01, 3, 1, 0.005, 0.05), 1.0, 1e-9);
  // Degenerate input: nothing covered, no crash.
  EXPECT_EQ(d::cylinder_length_fraction(on, nx, ny, 0.0, 0.01, 3, 1, 0.05, 0.05), 0.0);
  EXPECT_EQ(d::cylinder_length_fraction({}, nx, ny, 0.0, 0.01, 3, 1, 0.0, 0.10), 0.0);
}

// A 2 cm stick at 1 m on the ToF camera: cells of 6 mm, four rows across, the
// crest row patchy (20-25 % of the length missing): the fill rate from one row
// was 0.61-0.75 for 0.785, the volume -5 % to -23 %.
TEST(ThinObjects, TwoCentimetreStickVolumeOnTheToFModelAtOneMetreKeepsItsLength) {
  std::vector<double> abs_err;
  for (int seed : {1, 2, 3}) {
    const Measured m = measure("thin_stick_2cm_0deg.yaml", "tof", 1.0, seed);
    ASSERT_TRUE(m.found) << "seed=" << seed;
    abs_err.push_back(std::abs(m.volume_err));
  }
  EXPECT_LE(median(abs_err), 0.05) << "median |volume error| " << 100 * median(abs_err) << " %";
}

// A lying cylinder's fill rate is its disc's share of the section's square,
// pi/4, when its whole length is seen: in closed form, not from the K_T draws,
// whose fixed seed gave 0.800 on every frame (+1.9 % on every lying cylinder).
TEST(ThinObjects, LyingCylindersFillRateIsItsDiscsShareOfItsBox) {
  const Measured m = measure("thin_stick_2cm_0deg.yaml", "kinect", 0.8, 1);
  ASSERT_TRUE(m.found);
  EXPECT_NEAR(m.fill_rate, M_PI / 4, 0.004);
}

// The K_T points of the fill test are a shifted Halton sequence, not K_T
// draws of one seed: the draws were the same every frame, and their (x, y)
// pairs put 79.25 % of 4000 in a disc inscribed in the square, their (y, z)
// pairs 80.03 %, for pi/4 = 78.54 %: a fixed +0.9 % on every standing
// cylinder's footprint and +1.9 % on every lying cylinder. The sequence, under
// any shift: within 0.5 % of pi/4 in every pair of axes (the draws: 0.9, 1.9 %).
TEST(ThinObjects, FillPointsPutPiOverFourInADisc) {
  namespace d = vacgrasp::perception::detail;
  for (const auto& shift : std::vector<std::vector<double>>{{0, 0, 0}, {0.31, 0.77, 0.05}, {0.9, 0.5, 0.42}}) {
    int xy = 0, yz = 0, xz = 0;
    const int K = 4000;
    for (int k = 1; k <= K; ++k) {
      const double x = d::halton_unit(k, 2, shift[0]) - 0.5, y = d::halton_unit(k, 3, shift[1]) - 0.5,
                   z = d::halton_unit(k, 5, shift[2]) - 0.5;
      xy += x * x + y * y <= 0.25;
      yz += y * y + z * z <= 0.25;
      xz += x * x + z * z <= 0.25;
    }
    for (int n : {xy, yz, xz}) EXPECT_NEAR(static_cast<double>(n) / K / (M_PI / 4), 1.0, 0.005) << shift[0];
  }
  // Every point in [0, 1).
  for (unsigned k = 1; k < 100; ++k) {
    const double u = d::halton_unit(k, 5, 0.99);
    EXPECT_GE(u, 0.0);
    EXPECT_LT(u, 1.0);
  }
}

// A square section's far edge from the points on its top face: a trail of
// mixed pixels past the far edge (on the lines of sight down to the table,
// 2-8 mm below the face) is nearer the face's line than the wall's, and as
// face points it put the far edge at the trail's end (+5 mm here).
TEST(ThinObjects, SquareSectionsFarEdgeIgnoresMixedPixelsBelowItsFace) {
  namespace d = vacgrasp::perception::detail;
  std::vector<Eigen::Vector2d> pts;
  // A 20 x 20 mm section, its wall at u = 0 (h 0..20 mm), its face at h = 20 mm
  // over u 0..20 mm, with +-0.2 mm of alternating noise.
  for (int i = 0; i <= 40; ++i) pts.emplace_back(0.0005 * i, 0.020 + (i % 2 ? 0.0002 : -0.0002));
  for (int i = 0; i <= 40; ++i) pts.emplace_back(i % 2 ? 0.0005 : -0.0005, 0.0005 * i);
  // The trail: 1..5 mm past the edge, 2..8 mm down (a 50 deg line of sight).
  for (int i = 1; i <= 5; ++i) pts.emplace_back(0.020 + 0.001 * i, 0.020 - 0.0016 * i);
  const d::SquareSection sq = d::fit_square_section(pts, 0.020, 0.008);
  ASSERT_TRUE(sq.ok);
  EXPECT_NEAR(sq.wall, 0.0, 0.001);
  EXPECT_NEAR(sq.far, 0.020, 0.0011);  // the first trail point, 1.6 mm down, is within the band
}

// A 2 cm stick on the ToF camera: the camera keeps the near half of its top
// (the far half is mixed pixels), the crest row of the raster is empty or
// patchy, and the fill rate was 0-25 % of the true 0.785 (volume -75 to -100 %).
TEST(ThinObjects, TwoCentimetreStickVolumeOnTheToFModelIsNotLostWithItsCrestRow) {
  std::vector<double> abs_err;
  for (const auto& [d, seed] : std::vector<std::pair<double, int>>{{0.6, 2}, {0.6, 3}, {0.9, 2}}) {
    const Measured m = measure("thin_stick_2cm_0deg.yaml", "tof", d, seed);
    ASSERT_TRUE(m.found) << "d=" << d << " seed=" << seed;
    abs_err.push_back(std::abs(m.volume_err));
  }
  EXPECT_LE(median(abs_err), 0.10) << "median |volume error| " << 100 * median(abs_err) << " %";
}

// The ends of a lying cylinder along its axis from the density of its points:
// a sparse tail of mixed pixels past one end (2 points a bin against 20) does
// not lengthen it; the extent of all points did (by the tail's 3 cm).
TEST(ThinObjects, MixedPixelsPastALyingCylindersEndDoNotLengthenIt) {
  std::vector<double> x;
  for (int i = 0; i < 300; ++i)
    for (int k = 0; k < 4; ++k) x.push_back(0.001 * i + 0.00025 * k);  // the body: 0 .. 0.300 m, 4 points a mm
  for (int i = 0; i < 10; ++i) x.push_back(0.300 + 0.003 * i);          // the tail: to 0.327 m
  const double x0 = *std::min_element(x.begin(), x.end()), x1 = *std::max_element(x.begin(), x.end());
  const vacgrasp::perception::detail::AxisExtent e = vacgrasp::perception::detail::dense_axis_extent(x, x0, x1, 0.006);
  EXPECT_NEAR(e.lo, 0.0, 0.0015);
  EXPECT_NEAR(e.hi, 0.300, 0.0015);
}

// A 2 x 2 cm batten passes the circle's gate; as a disc its volume was pi/4 of
// the square's (-7 % to -24 % on the three cameras, after the width error).
// Its top face and wall fit better than the circle: the section is a square.
TEST(ThinObjects, SquareBattenIsMeasuredAsASquareSectionNotADisc) {
  std::vector<double> err;
  for (double d : {0.6, 0.8}) {
    const Measured m = measure("thin_batten_2cm_30deg.yaml", "kinect", d, 1);
    ASSERT_TRUE(m.found) << "d=" << d;
    err.push_back(std::abs(m.volume_err));
  }
  EXPECT_LE(median(err), 0.05) << "median |volume error| " << 100 * median(err) << " %";
}

// A hollow lying cylinder is a pipe, open at its ends: the shell has no walls
// across its length (counting them gave the PVC pipe +13 % of mass).
TEST(ThinObjects, HollowLyingCylinderIsAnOpenPipe) {
  vp::PerceptionConfig config;
  vp::Material pvc;
  pvc.name = "pvc";
  pvc.density_kg_m3 = 1400;
  pvc.hollow = true;
  pvc.wall_thickness_m = 0.0043;  // the scene's pipe wall
  config.estimator.materials = {{pvc.name, pvc}};
  config.estimator.default_material = pvc.name;
  const Measured m = measure("pvc_pipe_0deg.yaml", "kinect", 0.8, 1, config);
  ASSERT_TRUE(m.found);
  EXPECT_LE(std::abs(m.mass_err), 0.05) << "mass error " << 100 * m.mass_err << " %";
}

// A flat top whose depth noise is one offset per correlation window (an active
// stereo camera's matching window): 16 windows of 2 x 2 cm over an 8 x 8 cm
// top, 25 points each. Its least-squares plane tilts by the windows' offsets,
// 1-2 deg (200 points but 16 samples); the blocks' jackknife sees that spread
// and does not resolve the tilt. The same top tilted by 4 deg is resolved.
TEST(ThinObjects, TopTiltWithinItsWindowCorrelatedNoiseIsNotResolved) {
  namespace d = vacgrasp::perception::detail;
  const double offsets_m[16] = {+0.0012, -0.0010, +0.0003, -0.0014, +0.0009, +0.0015, -0.0006, -0.0011,
                                -0.0013, +0.0004, +0.0011, -0.0002, +0.0016, -0.0008, -0.0015, +0.0007};
  auto top = [&](double tilt_deg) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 20; ++j) {
        const double x = -0.04 + 0.004 * i + 0.002, y = -0.04 + 0.004 * j + 0.002;
        const double noise = offsets_m[(i / 5) * 4 + j / 5] + ((i + j) % 2 ? 0.0002 : -0.0002);
        pts.emplace_back(x, y, 0.10 + std::tan(tilt_deg * M_PI / 180.0) * x + noise);
      }
    return pts;
  };
  const d::TopTilt flat = d::top_tilt(top(0.0));
  ASSERT_TRUE(flat.ok);
  EXPECT_GT(flat.tilt_rad * 180.0 / M_PI, 0.5);  // what the top's plane alone says
  EXPECT_FALSE(flat.resolved) << "tilt " << flat.tilt_rad * 180 / M_PI << " deg, se " << flat.se_rad * 180 / M_PI;
  const d::TopTilt tilted = d::top_tilt(top(4.0));
  ASSERT_TRUE(tilted.ok);
  EXPECT_TRUE(tilted.resolved) << "tilt " << tilted.tilt_rad * 180 / M_PI << " deg, se " << tilted.se_rad * 180 / M_PI;
  EXPECT_NEAR(tilted.tilt_rad * 180.0 / M_PI, 4.0, 1.5);
}

// The plastic bottle's 8 cm top on the active stereo model at 1 m: the
// disparity noise is correlated over the matching window, and the top's own
// plane was 1.1-2.5 deg off the true (upright) normal on these frames. Its
// tilt is within the noise: the table's normal.
TEST(ThinObjects, UprightBottlesTopNormalOnTheActiveStereoModelIsTheTables) {
  std::vector<double> err;
  for (int seed = 1; seed <= 5; ++seed) {
    const Measured m = measure("plastic_bottle_0deg.yaml", "active_stereo", 1.0, seed);
    ASSERT_TRUE(m.found) << "seed " << seed;
    err.push_back(m.normal_err_deg);
  }
  EXPECT_LE(median(err), 1.0) << "median normal error " << median(err) << " deg";
}
