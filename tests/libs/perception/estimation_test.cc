// Object estimation against analytic shapes: pose, footprint axes (the PCA
// trap), top surface / SCS, MVOBB, fill rate, volume, mass sources, COM, RCS.
#include <cmath>

#include <gtest/gtest.h>

#include "test_scene.hpp"
#include "vacgrasp/perception/perception.hpp"

namespace vp = vacgrasp::perception;
using vg_test::Scene;
using vg_test::Shape;

namespace {

Shape make(Shape::Kind kind, Eigen::Vector3d size, double yaw = 0, Eigen::Vector2d xy = {0, 0}) {
  Shape s;
  s.kind = kind;
  s.size = size;
  s.yaw_rad = yaw;
  s.center_xy = xy;
  return s;
}

struct SceneRun {
  Scene scene;
  vp::SceneEstimate estimate;
};

SceneRun run(const Shape& s, double noise = 0.0015, vp::PerceptionConfig cfg = {}, double elevation_deg = 50) {
  SceneRun r;
  r.scene.shapes = {s};
  r.scene.noise_sigma_at_1m = noise;
  r.scene.cam_elevation_deg = elevation_deg;
  r.estimate = vp::perceive(vg_test::render(r.scene).view(), cfg);
  return r;
}

// Angle between the estimated OCS X and the shape's true long axis, degrees (sign-free).
double axis_error_deg(const SceneRun& r, const vp::ObjectEstimate& o) {
  const Shape& s = r.scene.shapes[0];
  const Eigen::Vector3d truth = r.scene.dir_to_ccs(Eigen::Vector3d(std::cos(s.yaw_rad), std::sin(s.yaw_rad), 0));
  return std::acos(std::min(1.0, std::abs(truth.dot(o.ocs_in_ccs.rotation.col(0))))) * 180 / M_PI;
}

double mm(const Eigen::Vector3d& v) { return 1000 * v.norm(); }

}  // namespace

TEST(Estimation, BoxPoseDimensionsAndTopMatchTheGeometry) {
  const Shape s = make(Shape::kBox, {0.10, 0.07, 0.12}, 0.4);
  const SceneRun r = run(s);
  ASSERT_EQ(r.estimate.objects.size(), 1u) << r.estimate.status;
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_LT(axis_error_deg(r, o), 2.0);
  EXPECT_NEAR(o.dimensions_m.x(), 0.10, 0.004);
  EXPECT_NEAR(o.dimensions_m.y(), 0.07, 0.004);
  EXPECT_NEAR(o.dimensions_m.z(), 0.12, 0.003);
  EXPECT_LT(mm(o.scs_in_ccs.position - r.scene.to_ccs(s.top_center_world())), 3.0);
  EXPECT_LT(mm(o.g_obj_ccs - r.scene.to_ccs(s.centroid_world())), 3.0);
  EXPECT_GT(o.scs_in_ccs.rotation.col(2).dot(r.scene.dir_to_ccs(Eigen::Vector3d::UnitZ())), std::cos(1.5 * M_PI / 180));
  EXPECT_EQ(o.quality_flags, 0u);
}

TEST(Estimation, SquareFootprintGivesSideAxesNotDiagonals) {
  const Shape s = make(Shape::kBox, {0.08, 0.08, 0.12}, 0.3);
  const SceneRun r = run(s);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const double err = axis_error_deg(r, r.estimate.objects[0]);
  EXPECT_LT(std::min(err, 90 - err), 3.0) << "a square's axes are its sides (mod 90 deg), not its diagonals";
  EXPECT_NEAR(r.estimate.objects[0].dimensions_m.x(), 0.08, 0.004);
}

TEST(Estimation, PcaFootprintOfATallBoxIsWorseThanTheMinAreaRectangle) {
  // The trap of the paper's PCA: visible side walls bias the top-view covariance.
  const Shape s = make(Shape::kBox, {0.10, 0.07, 0.12}, 0.6);
  vp::PerceptionConfig pca;
  pca.estimator.footprint_method = "pca";
  const SceneRun a = run(s), b = run(s, 0.0015, pca);
  ASSERT_EQ(a.estimate.objects.size(), 1u);
  ASSERT_EQ(b.estimate.objects.size(), 1u);
  const double rect_err = axis_error_deg(a, a.estimate.objects[0]);
  const double pca_err = axis_error_deg(b, b.estimate.objects[0]);
  EXPECT_LT(rect_err, 2.0);
  EXPECT_GT(pca_err, rect_err);
}

TEST(Estimation, LyingCylinderTopLineAndVolume) {
  const Shape s = make(Shape::kLyingCylinder, {0.30, 0.05, 0.05}, -0.3);
  const SceneRun r = run(s);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_LT(axis_error_deg(r, o), 2.0);
  EXPECT_LT(mm(o.scs_in_ccs.position - r.scene.to_ccs(s.top_center_world())), 3.0);
  EXPECT_NEAR(o.volume_m3 / s.volume(), 1.0, 0.08);
  EXPECT_NEAR(o.com_scs_m.z(), -0.025, 0.003);
}

TEST(Estimation, StandingCylinderVolumeAndTop) {
  const Shape s = make(Shape::kStandingCylinder, {0.07, 0.07, 0.20});
  const SceneRun r = run(s);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_NEAR(o.volume_m3 / s.volume(), 1.0, 0.08);
  EXPECT_LT(mm(o.scs_in_ccs.position - r.scene.to_ccs(s.top_center_world())), 4.0);
  EXPECT_NEAR(o.dimensions_m.z(), 0.20, 0.003);
}

TEST(Estimation, ComIsBelowTheSurfaceInScs) {
  const SceneRun r = run(make(Shape::kBox, {0.10, 0.07, 0.12}, 0.2), 0.0);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_NEAR(o.com_scs_m.z(), -0.06, 0.002);
  EXPECT_LT(std::hypot(o.com_scs_m.x(), o.com_scs_m.y()), 0.002);
}

TEST(Estimation, FramesAreRightHandedAndScsParallelToOcs) {
  const SceneRun r = run(make(Shape::kBox, {0.10, 0.07, 0.12}, 1.0));
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_NEAR(o.ocs_in_ccs.rotation.determinant(), 1.0, 1e-9);
  EXPECT_NEAR(o.scs_in_ccs.rotation.determinant(), 1.0, 1e-9);
  EXPECT_GT(o.scs_in_ccs.rotation.col(0).dot(o.ocs_in_ccs.rotation.col(0)), 0.999);
}

TEST(Estimation, TopPolygonIsConvexCounterClockwiseAndHoldsTheOrigin) {
  const SceneRun r = run(make(Shape::kBox, {0.10, 0.07, 0.12}, 0.4));
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const auto& poly = r.estimate.objects[0].top_surface_polygon_scs;
  ASSERT_GE(poly.size(), 3u);
  double area2 = 0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    const auto& c = poly[(i + 2) % poly.size()];
    EXPECT_GE((b - a).x() * (c - b).y() - (b - a).y() * (c - b).x(), -1e-12) << "not convex CCW at " << i;
    area2 += a.x() * b.y() - b.x() * a.y();
    EXPECT_LE(std::abs(a.x()), 0.055);
  }
  EXPECT_NEAR(0.5 * area2, 0.10 * 0.07, 0.0012);  // the top face, slightly eroded at its border
  EXPECT_FALSE(r.estimate.objects[0].top_surface_points_scs.empty());
}

TEST(Estimation, HollowMaterialUsesTheShellVolume) {
  vp::PerceptionConfig cfg;
  cfg.estimator.materials["board"] = {"board", 700.0, true, 0.003};
  cfg.estimator.default_material = "board";
  const Shape s = make(Shape::kBox, {0.10, 0.07, 0.12}, 0.2);
  const SceneRun r = run(s, 0.0, cfg);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_EQ(o.mass_source, vp::MassSource::kHollowWall);
  const double shell = 0.10 * 0.07 * 0.12 - 0.094 * 0.064 * 0.114;
  EXPECT_NEAR(o.mass_kg, 700.0 * shell, 0.15 * 700.0 * shell);
}

TEST(Estimation, APartOfTheCatalogueTakesItsMaterialAndOthersTheDefault) {
  vp::PerceptionConfig cfg;
  cfg.estimator.materials["board"] = {"board", 700.0, true, 0.003};
  cfg.estimator.materials["steel"] = {"steel", 7850.0, false, 0.0};
  cfg.estimator.default_material = "board";
  cfg.estimator.catalogue.push_back({"block", Eigen::Vector3d(0.10, 0.07, 0.12), 0.01, "steel"});
  const SceneRun block = run(make(Shape::kBox, {0.10, 0.07, 0.12}, 0.2), 0.0, cfg);
  ASSERT_EQ(block.estimate.objects.size(), 1u);
  EXPECT_EQ(block.estimate.objects[0].material, "steel");
  EXPECT_EQ(block.estimate.objects[0].mass_source, vp::MassSource::kSolidFillRate);
  EXPECT_NEAR(block.estimate.objects[0].mass_kg, 7850.0 * 0.10 * 0.07 * 0.12, 0.15 * 7850.0 * 0.10 * 0.07 * 0.12);
  // 3 cm longer than the entry (tolerance 1 cm): not that part.
  const SceneRun other = run(make(Shape::kBox, {0.13, 0.07, 0.12}, 0.2), 0.0, cfg);
  ASSERT_EQ(other.estimate.objects.size(), 1u);
  EXPECT_EQ(other.estimate.objects[0].material, "board");
}

TEST(Estimation, KnownMassIsUsedOutright) {
  vp::PerceptionConfig cfg;
  cfg.estimator.known_mass_kg = 0.544;
  const SceneRun r = run(make(Shape::kLyingCylinder, {0.30, 0.05, 0.05}), 0.0, cfg);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  EXPECT_EQ(r.estimate.objects[0].mass_source, vp::MassSource::kGiven);
  EXPECT_DOUBLE_EQ(r.estimate.objects[0].mass_kg, 0.544);
}

TEST(Estimation, SolidMassIsDensityTimesFilledVolume) {
  vp::PerceptionConfig cfg;
  cfg.estimator.materials["wood"] = {"wood", 650.0, false, 0.0};
  cfg.estimator.default_material = "wood";
  const SceneRun r = run(make(Shape::kBox, {0.10, 0.07, 0.12}), 0.0015, cfg);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  EXPECT_EQ(o.mass_source, vp::MassSource::kSolidFillRate);
  EXPECT_DOUBLE_EQ(o.mass_kg, 650.0 * o.volume_m3);
  EXPECT_NEAR(o.volume_m3, o.dimensions_m.prod() * o.fill_rate, 1e-12);
  EXPECT_NEAR(o.mass_kg, 650.0 * 0.10 * 0.07 * 0.12, 0.06 * 650.0 * 0.10 * 0.07 * 0.12);
}

TEST(Estimation, FillRateIsDeterministicForASeed) {
  const Shape s = make(Shape::kStandingCylinder, {0.07, 0.07, 0.20});
  const SceneRun a = run(s), b = run(s);
  ASSERT_EQ(a.estimate.objects.size(), 1u);
  EXPECT_EQ(a.estimate.objects[0].fill_rate, b.estimate.objects[0].fill_rate);
}

TEST(Estimation, RobotFramePosesFollowTheExtrinsic) {
  vp::PerceptionConfig cfg;
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, 1, 0.3).normalized()).toRotationMatrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.5, -0.2, 1.1);
  cfg.estimator.T_rcs_ccs = T;
  const SceneRun r = run(make(Shape::kBox, {0.10, 0.07, 0.12}, 0.4), 0.0, cfg);
  ASSERT_EQ(r.estimate.objects.size(), 1u);
  const vp::ObjectEstimate& o = r.estimate.objects[0];
  const Eigen::Vector3d expect = T.topLeftCorner<3, 3>() * o.scs_in_ccs.position + T.topRightCorner<3, 1>();
  EXPECT_LT((o.scs_in_rcs.position - expect).norm(), 1e-9);
  EXPECT_LT((o.ocs_in_rcs.rotation - T.topLeftCorner<3, 3>() * o.ocs_in_ccs.rotation).norm(), 1e-9);
}

TEST(Estimation, TinyClusterIsFlaggedNotCrashed) {
  vp::Cluster c;
  c.points = {{0, 0, 1}, {0.001f, 0, 1}};
  const vp::ObjectEstimate o = vp::estimate_object(c, {{0, 0, -1}, 1.05}, {});
  EXPECT_TRUE(o.quality_flags & vp::kFewPoints);
  EXPECT_EQ(o.mass_kg, 0.0);
}
