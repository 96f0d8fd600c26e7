// vacuum_gripper_sim in commanded mode on the harness: its `command` input
// bound, the true objects from a scene file or the `truth` topic.
#include <gtest/gtest.h>

#include <vacgrasp/synthetic/synthetic_camera.hpp>
#include <vacgrasp/testing/harness.hpp>

using vacgrasp::testing::ComponentHarness;
using vacgrasp::testing::HarnessOptions;

namespace {

const std::string kSrc = VACGRASP_SOURCE_DIR;
const std::string kScene = kSrc + "/config/scenes/demo_three_objects.yaml";
const std::string kGripper = kSrc + "/config/grippers/paper_two_cup.yaml";

HarnessOptions commanded(bool truth = false) {
  HarnessOptions o;
  o.inputs["command"] = {"/command"};
  if (truth) o.inputs["truth"] = {"/truth"};
  return o;
}

// A command with the cups on object `index`'s true top (RCS = CCS here), shifted along its x.
vg::GripperCommand at_object(std::size_t index, vg::GripperAction action, double shift_m = 0.0) {
  const auto truth = vacgrasp::synthetic::compute_truth(vacgrasp::synthetic::load_scene(kScene));
  const auto& T = truth.objects[index].T_ccs_scs;
  vg::GripperCommand c;
  c.action(action);
  c.level_name("II");
  c.pressure_bar(0.8);
  c.lift_acceleration_mps2(2.0);
  for (int i = 0; i < 2; ++i) {
    const Eigen::Vector3d p = T * Eigen::Vector3d(shift_m + (i ? 0.0196 : -0.0196), 0, 0);
    c.cup_centers_rcs()[i].x(p.x());
    c.cup_centers_rcs()[i].y(p.y());
    c.cup_centers_rcs()[i].z(p.z());
  }
  return c;
}

}  // namespace

TEST(VacuumGripperSimCommanded, GripLiftReleaseOnTheTrueBoxHoldsAndPublishesThePlacedPart) {
  ComponentHarness h("vacuum_gripper_sim",
                     "{gripper_file: " + kGripper + ", scene_file: " + kScene + ", rate_hz: 50}", commanded());
  h.start();
  h.push("command", at_object(0, vg::GRIPPER_GRIP));
  EXPECT_EQ(h.outputs<vg::VacuumStatus>("status").back().state(), vg::GRIPPER_EVACUATING);
  h.advance(0.6);
  auto s = h.outputs<vg::VacuumStatus>("status").back();
  ASSERT_EQ(s.state(), vg::GRIPPER_HOLDING) << s.fault_text();
  EXPECT_TRUE(s.part_present());
  EXPECT_EQ(s.commanded_level(), "II");
  h.push("command", at_object(0, vg::GRIPPER_LIFT));
  EXPECT_TRUE(h.outputs<vg::VacuumStatus>("status").back().part_present());
  h.push("command", at_object(0, vg::GRIPPER_RELEASE));
  EXPECT_EQ(h.outputs<vg::VacuumStatus>("status").back().state(), vg::GRIPPER_RELEASED);
  EXPECT_EQ(h.outputs<vg::GripperCommand>("placed").size(), 1u);
  h.advance(0.5);
  EXPECT_EQ(h.outputs<vg::VacuumStatus>("status").back().state(), vg::GRIPPER_IDLE);
}

TEST(VacuumGripperSimCommanded, ACupOverTheTrueEdgeFaultsWithTheReason) {
  ComponentHarness h("vacuum_gripper_sim",
                     "{gripper_file: " + kGripper + ", scene_file: " + kScene + ", rate_hz: 50}", commanded());
  h.start();
  h.push("command", at_object(0, vg::GRIPPER_GRIP, 0.11));  // the box top is 25 cm long: cup 2 hangs over
  h.advance(1.2);
  const auto s = h.outputs<vg::VacuumStatus>("status").back();
  ASSERT_EQ(s.state(), vg::GRIPPER_FAULT);
  EXPECT_EQ(s.fault_code(), 4u);
  EXPECT_NE(s.fault_text().find("cup 2 off the edge"), std::string::npos) << s.fault_text();
  EXPECT_TRUE(h.outputs<vg::GripperCommand>("placed").empty());
}

TEST(VacuumGripperSimCommanded, TheTruthTopicGivesTheWorld) {
  ComponentHarness h("vacuum_gripper_sim", "{gripper_file: " + kGripper + ", rate_hz: 50}", commanded(true));
  h.start();
  vg::ObjectEstimate truth;
  vg::EstimatedObject box;
  box.scs_in_rcs().orientation().w(1.0);
  for (auto [x, y] : {std::pair{-0.1, -0.05}, {0.1, -0.05}, {0.1, 0.05}, {-0.1, 0.05}}) {
    vg::Point2 p;
    p.x(x);
    p.y(y);
    box.top_surface_polygon_scs().push_back(p);
  }
  box.mass_kg(3.0);  // 14.7 N per cup: level II cannot hold it
  box.com_scs_m().z(-0.05);
  truth.objects().push_back(box);
  h.push("truth", truth);
  vg::GripperCommand grip;
  grip.action(vg::GRIPPER_GRIP);
  grip.level_name("II");
  grip.pressure_bar(0.8);
  grip.cup_centers_rcs()[0].x(-0.0196);
  grip.cup_centers_rcs()[1].x(0.0196);
  h.push("command", grip);
  h.advance(0.6);
  ASSERT_EQ(h.outputs<vg::VacuumStatus>("status").back().state(), vg::GRIPPER_HOLDING);
  grip.action(vg::GRIPPER_LIFT);
  h.push("command", grip);
  const auto s = h.outputs<vg::VacuumStatus>("status").back();
  EXPECT_EQ(s.state(), vg::GRIPPER_FAULT);
  EXPECT_EQ(s.fault_code(), 5u);
  EXPECT_NE(s.fault_text().find("force"), std::string::npos) << s.fault_text();
}

TEST(VacuumGripperSimCommanded, WithoutAnyTruthItIsAConfigurationError) {
  EXPECT_THROW(ComponentHarness("vacuum_gripper_sim", "{gripper_file: " + kGripper + "}", commanded()),
               vacgrasp::ConfigError);
}
