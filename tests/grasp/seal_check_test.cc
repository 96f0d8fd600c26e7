#include <gtest/gtest.h>

#include <cmath>

#include <vacgrasp/grasp/seal_check.hpp>

namespace vacgrasp::grasp {
namespace {

// A grid of points over [-hx, hx] x [-hy, hy] at z = height(x, y), 1 mm pitch.
template <class Height>
std::vector<float> grid(double hx, double hy, Height height) {
  std::vector<float> xyz;
  for (double x = -hx; x <= hx + 1e-9; x += 0.001)
    for (double y = -hy; y <= hy + 1e-9; y += 0.001) {
      xyz.push_back(static_cast<float>(x));
      xyz.push_back(static_cast<float>(y));
      xyz.push_back(static_cast<float>(height(x, y)));
    }
  return xyz;
}

TEST(SealCheck, FlatClosedRingSeals) {
  const auto pts = grid(0.05, 0.05, [](double, double) { return 0.0; });
  const SealCheckResult r = check_seal(pts, {0.0, 0.0}, 0.01);
  EXPECT_TRUE(r.ok) << r.reason;
  EXPECT_GT(r.points_under_lip, 50);
  EXPECT_LT(r.max_deviation_m, 1e-6);
}

TEST(SealCheck, CupOverTheEdgeHasAGap) {
  const auto pts = grid(0.05, 0.05, [](double, double) { return 0.0; });
  const SealCheckResult r = check_seal(pts, {0.045, 0.0}, 0.01);
  EXPECT_FALSE(r.ok);
  EXPECT_GT(r.largest_gap_deg, 90.0);
  EXPECT_NE(r.reason.find("the lip ring has a gap"), std::string::npos) << r.reason;
}

TEST(SealCheck, HoleUnderTheLipIsAGap) {
  auto pts = grid(0.05, 0.05, [](double, double) { return 0.0; });
  std::vector<float> holed;
  for (std::size_t i = 0; i < pts.size(); i += 3)
    if (std::hypot(pts[i] - 0.01, pts[i + 1]) > 0.006) holed.insert(holed.end(), {pts[i], pts[i + 1], pts[i + 2]});
  const SealCheckResult r = check_seal(holed, {0.0, 0.0}, 0.01);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("gap"), std::string::npos) << r.reason;
}

TEST(SealCheck, StepUnderTheLipIsNotFlat) {
  const auto pts = grid(0.05, 0.05, [](double x, double) { return x > 0.0 ? 0.004 : 0.0; });
  const SealCheckResult r = check_seal(pts, {0.0, 0.0}, 0.01);
  EXPECT_FALSE(r.ok);
  EXPECT_GT(r.max_deviation_m, 0.0015);
  EXPECT_NE(r.reason.find("not flat"), std::string::npos) << r.reason;
}

TEST(SealCheck, TightCurvatureIsNotFlatButAGentleOneSeals) {
  // A cylinder of radius R along x: z = sqrt(R^2 - y^2) - R.
  auto cylinder = [](double radius) {
    return grid(0.05, 0.03, [radius](double, double y) { return std::sqrt(radius * radius - y * y) - radius; });
  };
  EXPECT_FALSE(check_seal(cylinder(0.02), {0.0, 0.0}, 0.012).ok);
  EXPECT_TRUE(check_seal(cylinder(1.0), {0.0, 0.0}, 0.012).ok);
}

TEST(SealCheck, TiltedPatchIsRejectedWithItsAngle) {
  const auto pts = grid(0.05, 0.05, [](double x, double) { return std::tan(20 * M_PI / 180) * x; });
  const SealCheckResult r = check_seal(pts, {0.0, 0.0}, 0.01);
  EXPECT_FALSE(r.ok);
  EXPECT_NEAR(r.tilt_deg, 20.0, 0.1);
  EXPECT_NE(r.reason.find("tilted 20 deg"), std::string::npos) << r.reason;
}

TEST(SealCheck, NoPointsMeansNoSurface) {
  const SealCheckResult r = check_seal({}, {0.0, 0.0}, 0.01);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.reason.find("no measured surface under the lip"), std::string::npos);
}

TEST(SealCheck, PoseReasonNamesTheCup) {
  const auto pts = grid(0.05, 0.05, [](double, double) { return 0.0; });
  Gripper g;
  g.cup_radius_m = 0.01;
  g.cup_distance_m = 0.06;
  EXPECT_EQ(seal_reason(pts, {0.0, 0.0, 0.0}, g), "");
  const std::string why = seal_reason(pts, {0.02, 0.0, 0.0}, g);  // cup 2 at x = 0.05: on the edge
  EXPECT_NE(why.find("cup 2 at (0.05, 0) m"), std::string::npos) << why;
  EXPECT_EQ(why.find("cup 1"), std::string::npos) << why;
}

}  // namespace
}  // namespace vacgrasp::grasp
