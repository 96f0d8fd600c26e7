// The commanded gripper's judge on the TRUE object (libs/gripper_sim/true_physics,
// commanded_gripper): seal and hold/drop against hand-computed cases on both
// sides of each threshold (mass, COM offset, a cup off the edge, height,
// curvature), and the GRIP/LIFT/RELEASE automaton on top of it.
#include <gtest/gtest.h>

#include <vacgrasp/gripper_sim/commanded_gripper.hpp>
#include <vacgrasp/gripper_sim/true_physics.hpp>
#include <vacgrasp/synthetic/synthetic_camera.hpp>

#include <cmath>

namespace gs = vacgrasp::gripper_sim;
namespace vgr = vacgrasp::grasp;

namespace {

constexpr double kG = 9.81;
constexpr double kD = 0.0392;  // cup distance, config/grippers/paper_two_cup.yaml
constexpr double kR = 0.008;   // cup radius

gs::JudgeParameters point_model() {
  gs::JudgeParameters j;
  j.cup_radius_m = kR;
  j.cup_distance_m = kD;
  j.contact_model = vgr::ContactModel::point;  // the closed forms below are the point model's
  return j;
}

// A flat box top of length x width, its surface frame at `origin` (RCS), COM 5 cm below the midpoint.
gs::TrueObject box(double length, double width, double mass, Eigen::Vector3d origin = Eigen::Vector3d::Zero()) {
  gs::TrueObject o;
  o.name = "box";
  o.polygon_scs = {{-length / 2, -width / 2}, {length / 2, -width / 2}, {length / 2, width / 2}, {-length / 2, width / 2}};
  o.mass_kg = mass;
  o.com_scs_m = {0, 0, -0.05};
  o.T_rcs_scs.translation() = origin;
  return o;
}

std::array<Eigen::Vector3d, 2> cups_at(double x, double y = 0, double z = 0) {
  return {Eigen::Vector3d(x - kD / 2, y, z), Eigen::Vector3d(x + kD / 2, y, z)};
}

}  // namespace

TEST(TruePhysics, MassOnEitherSideOfTheLevelsForceHoldsOrDropsWithForceAsTheCause) {
  // Centred on the COM, point model: F_v,min = m g / 2 per cup. Level I pulls 4.0 N:
  // m = 0.81 kg needs 3.973 N (holds), m = 0.82 kg needs 4.022 N (drops).
  const gs::JudgeParameters j = point_model();
  const vgr::SurfacePose centre{0, 0, 0};
  const gs::HoldJudgement light = gs::judge_hold(box(0.2, 0.1, 0.81), centre, 4.0, 0.0, 0.0, j);
  EXPECT_TRUE(light.holds) << light.reason;
  EXPECT_NEAR(light.required_force_n, 0.81 * kG / 2, 1e-6);
  const gs::HoldJudgement heavy = gs::judge_hold(box(0.2, 0.1, 0.82), centre, 4.0, 0.0, 0.0, j);
  EXPECT_FALSE(heavy.holds);
  EXPECT_EQ(heavy.cause, "force");
  EXPECT_NEAR(heavy.required_force_n, 0.82 * kG / 2, 1e-6);
  EXPECT_NE(heavy.reason.find("4.02 N"), std::string::npos) << heavy.reason;
}

TEST(TruePhysics, TheLiftAccelerationAddsToGravity) {
  // 0.70 kg: static 3.434 N holds at 4 N; lifting at 2 m/s^2 needs 0.7 (9.81 + 2) / 2 = 4.134 N: drops.
  const gs::JudgeParameters j = point_model();
  EXPECT_TRUE(gs::judge_hold(box(0.2, 0.1, 0.70), {0, 0, 0}, 4.0, 0.0, 0.0, j).holds);
  const gs::HoldJudgement lift = gs::judge_hold(box(0.2, 0.1, 0.70), {0, 0, 0}, 4.0, 2.0, 0.0, j);
  EXPECT_FALSE(lift.holds);
  EXPECT_NEAR(lift.required_force_n, 0.70 * (kG + 2.0) / 2, 1e-6);
  EXPECT_NE(lift.reason.find("lift"), std::string::npos) << lift.reason;
}

TEST(TruePhysics, AComOffsetAlongTheCupLineRaisesTheForceAsTableThreeSays) {
  // Table III: the rolling pin (0.544 kg) with the gripper 4 cm off the COM needs
  // m g (x + d/2) / d = 8.13 N per cup: level II (8.0 N) drops, level III (11 N) holds.
  const gs::JudgeParameters j = point_model();
  const gs::TrueObject pin = box(0.4, 0.03, 0.544);
  const double need = 0.544 * kG * (0.04 + kD / 2) / kD;
  const gs::HoldJudgement ii = gs::judge_hold(pin, {0.04, 0, 0}, 8.0, 0.0, 0.0, j);
  EXPECT_FALSE(ii.holds);
  EXPECT_NEAR(ii.required_force_n, need, 1e-6);
  EXPECT_NEAR(need, 8.13, 0.02);  // the paper rounds
  EXPECT_TRUE(gs::judge_hold(pin, {0.04, 0, 0}, 11.0, 0.0, 0.0, j).holds);
  EXPECT_TRUE(gs::judge_hold(pin, {0.0, 0, 0}, 4.0, 0.0, 0.0, j).holds);  // optimal pose: 2.67 N
}

TEST(TruePhysics, AComBesideTheCupLineCannotBeHeldByPointContactsButByARealLip) {
  gs::TrueObject o = box(0.2, 0.1, 0.3);
  o.com_scs_m = {0.0, 0.01, -0.05};
  gs::JudgeParameters j = point_model();
  const gs::HoldJudgement point = gs::judge_hold(o, {0, 0, 0}, 11.0, 0.0, 0.0, j);
  EXPECT_FALSE(point.holds);
  EXPECT_EQ(point.cause, "moment");
  j.contact_model = vgr::ContactModel::ring;
  EXPECT_TRUE(gs::judge_hold(o, {0, 0, 0}, 11.0, 0.0, 0.0, j).holds);
}

TEST(TruePhysics, ACupSealsOnlyWithItsWholeDiskOnTheTrueTop) {
  // Top 0.10 x 0.05: cup 2 at x + d/2, its disk reaches x + d/2 + r.
  // x = 0.0224: 0.0224 + 0.0196 + 0.008 = 0.050: on the edge, seals.
  // x = 0.0234: 1.0 mm over the edge: no seal, and the reason says which cup and how far.
  const gs::JudgeParameters j = point_model();
  const std::vector<gs::TrueObject> world{box(0.10, 0.05, 0.2)};
  const gs::SealJudgement on = gs::judge_seal(world, cups_at(0.0224 - 1e-9), j);
  EXPECT_TRUE(on.sealed) << on.reason;
  EXPECT_EQ(on.object, 0);
  EXPECT_NEAR(on.pose.x_m, 0.0224, 1e-6);
  const gs::SealJudgement off = gs::judge_seal(world, cups_at(0.0234), j);
  EXPECT_FALSE(off.sealed);
  EXPECT_TRUE(off.cup_on_surface[0]);
  EXPECT_FALSE(off.cup_on_surface[1]);
  EXPECT_NE(off.reason.find("cup 2 off the edge by 1.0 mm"), std::string::npos) << off.reason;
}

TEST(TruePhysics, CupsThatStopAboveTheTrueSurfaceDoNotSeal) {
  const gs::JudgeParameters j = point_model();  // stroke 5 mm
  const std::vector<gs::TrueObject> world{box(0.2, 0.1, 0.2)};
  EXPECT_TRUE(gs::judge_seal(world, cups_at(0, 0, 0.004), j).sealed);
  const gs::SealJudgement above = gs::judge_seal(world, cups_at(0, 0, 0.008), j);
  EXPECT_FALSE(above.sealed);
  EXPECT_NE(above.reason.find("8.0 mm above"), std::string::npos) << above.reason;
  EXPECT_EQ(gs::judge_seal(world, cups_at(0.5), j).reason, "no object under the cups");
}

TEST(TruePhysics, TheObjectUnderTheCupsIsFoundThroughItsTruePose) {
  // Two boxes; the second one's surface frame 0.3 m along RCS x, 0.1 m up, turned 90 deg.
  gs::TrueObject b = box(0.2, 0.1, 0.2, Eigen::Vector3d(0.3, 0.0, 0.1));
  b.T_rcs_scs.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const std::vector<gs::TrueObject> world{box(0.2, 0.1, 0.2), b};
  // Cups along RCS y over the second box: along its SCS x.
  const std::array<Eigen::Vector3d, 2> cups{Eigen::Vector3d(0.3, -kD / 2, 0.1), Eigen::Vector3d(0.3, kD / 2, 0.1)};
  const gs::SealJudgement s = gs::judge_seal(world, cups, point_model());
  EXPECT_TRUE(s.sealed) << s.reason;
  EXPECT_EQ(s.object, 1);
  EXPECT_NEAR(std::abs(s.pose.yaw_rad), 0.0, 1e-9);
}

TEST(TruePhysics, ACurvedTopSealsWhileItsCurvatureUnderTheLipIsWithinTheCompliance) {
  // Cup radius 8 mm centred on a cylinder of radius R: the top curves by
  // R - sqrt(R^2 - r^2) under the lip: 1.3 mm for R = 25 mm (seals at 2 mm
  // compliance), 2.3 mm for R = 15 mm (does not).
  gs::TrueObject pin;
  pin.name = "pin";
  pin.top = gs::TrueObject::Top::kCylinder;
  pin.length_m = 0.4;
  pin.radius_m = 0.025;
  pin.mass_kg = 0.5;
  const gs::JudgeParameters j = point_model();
  EXPECT_TRUE(gs::judge_seal({pin}, cups_at(0), j).sealed);
  pin.radius_m = 0.015;
  const gs::SealJudgement thin = gs::judge_seal({pin}, cups_at(0), j);
  EXPECT_FALSE(thin.sealed);
  EXPECT_NE(thin.reason.find("curves by 2.3 mm"), std::string::npos) << thin.reason;
  // Beside the top line the cup tilts onto the surface: 4 mm off (9 deg) it
  // still seals, 8 mm off it would tilt 19 deg (limit 15 deg).
  pin.radius_m = 0.025;
  EXPECT_TRUE(gs::judge_seal({pin}, cups_at(0, 0.004), j).sealed);
  const gs::SealJudgement beside = gs::judge_seal({pin}, cups_at(0, 0.008), j);
  EXPECT_FALSE(beside.sealed);
  EXPECT_NE(beside.reason.find("tilt"), std::string::npos) << beside.reason;
  // Over the end of the top line.
  const gs::SealJudgement end = gs::judge_seal({pin}, cups_at(0.2 - kD / 2), j);
  EXPECT_FALSE(end.sealed);
  EXPECT_NE(end.reason.find("over the end by 8.0 mm"), std::string::npos) << end.reason;
}

TEST(TruePhysics, TheWorldOfASceneHasTheTrueMassesAndTops) {
  vacgrasp::synthetic::Scene scene = vacgrasp::synthetic::load_scene(std::string(VACGRASP_SOURCE_DIR) +
                                                                     "/config/scenes/demo_three_objects.yaml");
  const auto world = gs::world_from_scene(scene, Eigen::Isometry3d::Identity(), 0.5);
  ASSERT_EQ(world.size(), 3u);
  const auto truth = vacgrasp::synthetic::compute_truth(scene);
  EXPECT_EQ(world[0].top, gs::TrueObject::Top::kFlat);  // board box
  EXPECT_DOUBLE_EQ(world[0].mass_kg, truth.objects[0].mass_kg);
  EXPECT_LT(world[0].mass_kg, 1.0);  // a hollow cardboard box, not solid stock
  EXPECT_EQ(world[1].top, gs::TrueObject::Top::kCylinder);  // rolling pin
  EXPECT_NEAR(world[1].radius_m, 0.025, 1e-9);
  EXPECT_LT(world[1].com_scs_m.z, 0.0);
}

namespace {

gs::GripperParameters quick() {
  gs::GripperParameters p;
  p.evacuation_time_constant_s = 0.05;
  p.evacuation_timeout_s = 0.5;
  return p;
}

std::vector<vgr::VacuumLevel> levels() { return {{"I", 0.6, 4.0}, {"II", 0.8, 8.0}, {"III", 1.4, 11.0}}; }

gs::GripperAction grip(double x, const std::string& level, double bar) {
  gs::GripperAction a;
  a.kind = gs::GripperAction::kGrip;
  a.cups_rcs = cups_at(x);
  a.level_name = level;
  a.pressure_bar = bar;
  return a;
}

gs::GripperAction lift(double accel) {
  gs::GripperAction a;
  a.kind = gs::GripperAction::kLift;
  a.lift_acceleration_mps2 = accel;
  return a;
}

gs::GripperAction release() {
  gs::GripperAction a;
  a.kind = gs::GripperAction::kRelease;
  return a;
}

void run(gs::CommandedGripper& g, double seconds) {
  for (int i = 0; i < static_cast<int>(seconds / 0.01 + 0.5); ++i) g.step(0.01);
}

}  // namespace

TEST(CommandedGripper, GripLiftReleasePlacesThePartAndRemovesItFromTheTable) {
  gs::CommandedGripper g(quick(), point_model(), levels(), {box(0.2, 0.1, 0.5)});
  g.command(grip(0, "I", 0.6));
  EXPECT_EQ(g.state(), gs::GripperState::kEvacuating);
  run(g, 0.4);
  ASSERT_EQ(g.state(), gs::GripperState::kHolding);
  EXPECT_TRUE(g.status().part_present);
  g.command(lift(2.0));  // 0.5 (9.81 + 2) / 2 = 2.95 N < 4 N
  EXPECT_EQ(g.state(), gs::GripperState::kHolding);
  ASSERT_TRUE(g.last_outcome().hold.has_value());
  EXPECT_TRUE(g.last_outcome().hold->holds);
  g.command(release());
  EXPECT_EQ(g.state(), gs::GripperState::kReleased);
  EXPECT_FALSE(g.status().part_present);
  run(g, 0.5);
  EXPECT_EQ(g.state(), gs::GripperState::kIdle);
  EXPECT_EQ(g.take_placed(), std::vector<int>{0});
  EXPECT_TRUE(g.world()[0].removed);
  // Nothing is left under the cups.
  g.command(grip(0, "I", 0.6));
  run(g, 0.6);
  EXPECT_EQ(g.state(), gs::GripperState::kFault);
  EXPECT_NE(g.status().fault_text.find("no object under the cups"), std::string::npos) << g.status().fault_text;
}

TEST(CommandedGripper, ATooHeavyTrueObjectDropsAtTheLiftAndIsNotPlaced) {
  gs::CommandedGripper g(quick(), point_model(), levels(), {box(0.2, 0.1, 0.75)});  // 0.75 * 11.81 / 2 = 4.43 N
  g.command(grip(0, "I", 0.6));
  run(g, 0.4);
  ASSERT_EQ(g.state(), gs::GripperState::kHolding);
  g.command(lift(2.0));
  EXPECT_EQ(g.state(), gs::GripperState::kFault);
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kPartDropped);
  EXPECT_FALSE(g.status().part_present);
  EXPECT_NE(g.status().fault_text.find("force"), std::string::npos) << g.status().fault_text;
  g.command(release());
  run(g, 0.5);
  EXPECT_TRUE(g.take_placed().empty());
  EXPECT_FALSE(g.world()[0].removed);
  // The same part at level II holds: the level is the command's, never the truth's.
  g.command(grip(0, "II", 0.8));
  run(g, 0.4);
  g.command(lift(2.0));
  EXPECT_EQ(g.state(), gs::GripperState::kHolding);
}

TEST(CommandedGripper, ACupOffTheTrueEdgeNeverHoldsAndTheFaultSaysWhichCup) {
  gs::CommandedGripper g(quick(), point_model(), levels(), {box(0.10, 0.05, 0.2)});
  g.command(grip(0.03, "I", 0.6));
  run(g, 0.49);
  EXPECT_EQ(g.state(), gs::GripperState::kEvacuating);
  EXPECT_FALSE(g.status().seal_ok[1]);
  run(g, 0.02);
  ASSERT_EQ(g.state(), gs::GripperState::kFault);
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kEvacuationTimeout);
  EXPECT_NE(g.status().fault_text.find("cup 2 off the edge"), std::string::npos) << g.status().fault_text;
}

TEST(CommandedGripper, AnUnknownLevelOrALiftWithoutAPartFaults) {
  gs::CommandedGripper g(quick(), point_model(), levels(), {box(0.2, 0.1, 0.2)});
  g.command(lift(2.0));
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kNotHolding);
  g.command(grip(0, "IV", 2.0));
  EXPECT_EQ(g.status().fault_code, gs::FaultCode::kNoVacuumLevel);
}
