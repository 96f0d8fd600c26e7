// The glue of the grasp solver components, without DDS: parameters,
// ObjectEstimate -> GraspCommand, robot-frame poses and the pick order.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>

namespace vacgrasp::grasp_planner {
namespace {

const std::string kSource = VACGRASP_SOURCE_DIR;

Params params(const std::string& yaml) { return Params::from_yaml_text(yaml, "graph.yaml", "component 'grasp'"); }

vg::EstimatedObject object(std::uint32_t id, double mass, Eigen::Vector3d scs_origin_rcs, double scs_yaw_rad,
                           double half_x = 0.1, double half_y = 0.05) {
  vg::EstimatedObject o;
  o.id(id);
  o.mass_kg(mass);
  vg::Vector3 com;
  com.x(0.0); com.y(0.0); com.z(-0.03);
  o.com_scs_m(com);
  for (auto [x, y] : {std::pair{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}}) {
    vg::Point2 p;
    p.x(x); p.y(y);
    o.top_surface_polygon_scs().push_back(p);
  }
  vg::Pose pose;
  vg::Vector3 t;
  t.x(scs_origin_rcs.x()); t.y(scs_origin_rcs.y()); t.z(scs_origin_rcs.z());
  pose.position(t);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(scs_yaw_rad, Eigen::Vector3d::UnitZ()));
  vg::Quaternion m;
  m.x(q.x()); m.y(q.y()); m.z(q.z()); m.w(q.w());
  pose.orientation(m);
  o.scs_in_rcs(pose);
  return o;
}

Eigen::Quaterniond q_of(const vg::Pose& p) {
  return Eigen::Quaterniond(p.orientation().w(), p.orientation().x(), p.orientation().y(), p.orientation().z());
}
Eigen::Vector3d t_of(const vg::Pose& p) { return {p.position().x(), p.position().y(), p.position().z()}; }

TEST(Planner, ReadsTheGripperFileAndLoadCases) {
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n"
                                             "load_cases: [{tilt_x_deg: 0}, {accel_scs_mps2: [0, 0, 2]}]\n"
                                             "safety_factor: 1.5\npick_order: least_vacuum_first\n"));
  EXPECT_DOUBLE_EQ(c.gripper.gripper.cup_distance_m, 0.0392);
  EXPECT_EQ(c.load_cases.size(), 2u);
  EXPECT_DOUBLE_EQ(c.load_cases[1].accel_scs_mps2.z, 2.0);
  EXPECT_DOUBLE_EQ(c.stand_off_m, 0.05);  // the gripper file's
  EXPECT_EQ(c.pick_order, "least_vacuum_first");
}

TEST(Planner, BadParametersAreLocated) {
  EXPECT_THROW(read_config(params("pick_order: random\ngripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n")),
               ConfigError);
  try {
    read_config(params("safety_factor: 1\n"));
    FAIL() << "no gripper accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("give exactly one of gripper_file and gripper"), std::string::npos) << e.what();
  }
  try {
    read_config(params("gripper: {cup_radius_m: 0.008, cup_distance_m: 0.0392, friction: -1, vacuum_levels: "
                       "[{name: I, pressure_bar: 0.6, force_n: 4}]}\n"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("friction: expected >= 0, got -1"), std::string::npos) << e.what();
  }
}

TEST(Planner, TcpPointsIntoTheSurfaceAlongTheCupLineAndPreGraspStandsOff) {
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\nstand_off_m: 0.1\n"));
  vg::ObjectEstimate in;
  const double object_yaw = 0.5;
  in.objects().push_back(object(7, 0.5, {0.4, -0.1, 0.12}, object_yaw));
  const auto solver = grasp::make_solver("lp");
  const vg::GraspCommand cmd = plan_grasps(in, c, *solver);
  ASSERT_EQ(cmd.grasps().size(), 1u);
  const vg::Grasp& g = cmd.grasps()[0];
  EXPECT_EQ(cmd.header().frame_id(), "rcs");
  EXPECT_TRUE(g.feasible()) << g.reason();
  EXPECT_EQ(g.object_id(), 7u);
  EXPECT_EQ(g.vacuum_level().name(), "I");
  const Eigen::Quaterniond q = q_of(g.tcp_in_rcs());
  EXPECT_NEAR((q * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, 0, -1)).norm(), 0.0, 1e-9);  // into the surface
  const Eigen::Vector3d cup_line = t_of(g.tcp_in_rcs()) - Eigen::Vector3d(g.cup_centers_rcs()[0].x(), g.cup_centers_rcs()[0].y(),
                                                                        g.cup_centers_rcs()[0].z());
  EXPECT_NEAR(cup_line.norm(), 0.0196, 1e-9);
  EXPECT_NEAR(std::abs((q * Eigen::Vector3d::UnitX()).dot(cup_line.normalized())), 1.0, 1e-9);  // x along the cup line
  EXPECT_NEAR((t_of(g.tcp_in_rcs()) - Eigen::Vector3d(0.4, -0.1, 0.12)).norm(), 0.0, 1e-6);  // centred grip
  EXPECT_NEAR((t_of(g.pre_grasp_in_rcs()) - t_of(g.tcp_in_rcs()) - Eigen::Vector3d(0, 0, 0.1)).norm(), 0.0, 1e-9);
  EXPECT_NEAR(q_of(g.pre_grasp_in_rcs()).angularDistance(q), 0.0, 1e-9);
  EXPECT_EQ(g.solver(), "lp");
}

TEST(Planner, RanksHighestFirstAndPutsInfeasibleLast) {
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n"));
  vg::ObjectEstimate in;
  in.objects().push_back(object(0, 0.3, {0.3, 0.0, 0.05}, 0.0));
  in.objects().push_back(object(1, 20.0, {0.5, 0.0, 0.30}, 0.0));        // too heavy
  in.objects().push_back(object(2, 0.4, {0.4, 0.2, 0.15}, 0.0));
  in.objects().push_back(object(3, 0.4, {0.2, 0.2, 0.20}, 0.0, 0.01, 0.01));  // surface too small
  const vg::GraspCommand cmd = plan_grasps(in, c, *grasp::make_solver("ipopt"));
  ASSERT_EQ(cmd.grasps().size(), 4u);
  EXPECT_EQ(cmd.pick_order(), "highest_first");
  std::vector<std::uint32_t> order;
  for (const vg::Grasp& g : cmd.grasps()) order.push_back(g.object_id());
  EXPECT_EQ(order, (std::vector<std::uint32_t>{2, 0, 1, 3}));
  for (std::uint32_t r = 0; r < 4; ++r) EXPECT_EQ(cmd.grasps()[r].rank(), r);
  EXPECT_NE(cmd.grasps()[2].reason().find("N missing"), std::string::npos) << cmd.grasps()[2].reason();
  EXPECT_EQ(cmd.grasps()[2].reject_flags(), vg::REJECT_FORCE);
  EXPECT_NE(cmd.grasps()[3].reason().find("no pose keeps both cups on the surface"), std::string::npos);
  EXPECT_TRUE(cmd.grasps()[3].reject_flags() & vg::REJECT_OFF_SURFACE);
}

TEST(Planner, ObjectsPerceptionIsUnsureOfArePickedAfterTheSureOnes) {
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n"));
  vg::ObjectEstimate in;
  in.objects().push_back(object(0, 0.3, {0.3, 0.0, 0.05}, 0.0));
  in.objects().push_back(object(1, 0.3, {0.4, 0.0, 0.30}, 0.0));  // highest, but maybe two objects
  in.objects().back().quality_flags(vg::QUALITY_MERGED_SUSPECTED);
  in.objects().push_back(object(2, 0.3, {0.5, 0.0, 0.20}, 0.0));  // cut by the image border
  in.objects().back().quality_flags(vg::QUALITY_CUT_BY_BORDER);
  in.objects().push_back(object(3, 0.3, {0.2, 0.2, 0.10}, 0.0));
  in.objects().back().quality_flags(vg::QUALITY_TILTED_TOP);  // not a doubt about what the cluster is
  for (const std::string order : {"highest_first", "least_vacuum_first", "input_order"}) {
    const PlannerConfig co = read_config(params("gripper_file: " + kSource +
                                                "/config/grippers/paper_two_cup.yaml\npick_order: " + order + "\n"));
    const vg::GraspCommand cmd = plan_grasps(in, co, *grasp::make_solver("lp"));
    ASSERT_EQ(cmd.grasps().size(), 4u);
    for (const vg::Grasp& g : cmd.grasps()) ASSERT_TRUE(g.feasible()) << g.reason();
    std::vector<std::uint32_t> first_two{cmd.grasps()[0].object_id(), cmd.grasps()[1].object_id()};
    std::sort(first_two.begin(), first_two.end());
    EXPECT_EQ(first_two, (std::vector<std::uint32_t>{0, 3})) << order;
  }
  const vg::GraspCommand cmd = plan_grasps(in, c, *grasp::make_solver("lp"));
  std::vector<std::uint32_t> order;
  for (const vg::Grasp& g : cmd.grasps()) order.push_back(g.object_id());
  EXPECT_EQ(order, (std::vector<std::uint32_t>{3, 0, 1, 2}));  // highest first within each group
}

TEST(Planner, ClockwisePolygonFromPerceptionIsAccepted) {
  vg::EstimatedObject o = object(0, 0.3, {0.3, 0.0, 0.05}, 0.0);
  std::reverse(o.top_surface_polygon_scs().begin(), o.top_surface_polygon_scs().end());
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n"));
  const grasp::GraspProblem p = problem_for(o, c);
  EXPECT_NO_THROW(grasp::validate(p));
  EXPECT_EQ(p.surface_polygon_m.size(), 4u);
}

TEST(Planner, LeastVacuumFirstOrdersByForce) {
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\npick_order: least_vacuum_first\n"));
  vg::ObjectEstimate in;
  in.objects().push_back(object(0, 0.6, {0.3, 0.0, 0.30}, 0.0));
  in.objects().push_back(object(1, 0.2, {0.5, 0.0, 0.05}, 0.0));
  const vg::GraspCommand cmd = plan_grasps(in, c, *grasp::make_solver("lp"));
  EXPECT_EQ(cmd.grasps()[0].object_id(), 1u);
  EXPECT_LT(cmd.grasps()[0].vacuum_force_min_n(), cmd.grasps()[1].vacuum_force_min_n());
}

TEST(Planner, SealCheckRejectsACupOverAHoleAndSaysWhy) {
  const PlannerConfig c = read_config(params("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n"));
  vg::ObjectEstimate in;
  vg::EstimatedObject o = object(0, 0.3, {0.3, 0.0, 0.05}, 0.0);
  // Measured points on the whole top except a 2 cm hole around the centre.
  for (double x = -0.1; x <= 0.1; x += 0.002)
    for (double y = -0.05; y <= 0.05; y += 0.002)
      if (std::hypot(x, y) > 0.03) o.top_surface_points_scs().insert(o.top_surface_points_scs().end(), {float(x), float(y), 0.0f});
  in.objects().push_back(o);
  std::vector<std::string> notes;
  const vg::GraspCommand cmd = plan_grasps(in, c, *grasp::make_solver("lp"), &notes);
  const vg::Grasp& g = cmd.grasps()[0];
  ASSERT_TRUE(g.feasible()) << g.reason() << " flags " << g.reject_flags();
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("object 0: "), std::string::npos);
  EXPECT_NE(notes[0].find("no measured surface under the lip"), std::string::npos) << notes[0];
  EXPECT_TRUE(g.reject_flags() & vg::REJECT_NO_SEAL);  // the centred pose was rejected
  const double dist1 = std::hypot(g.cup_centers_rcs()[0].x() - 0.3, g.cup_centers_rcs()[0].y());
  const double dist2 = std::hypot(g.cup_centers_rcs()[1].x() - 0.3, g.cup_centers_rcs()[1].y());
  EXPECT_GT(std::min(dist1, dist2), 0.03);  // both cup centres off the hole (a lip may graze it up to the 45 deg gap limit)
}

}  // namespace
}  // namespace vacgrasp::grasp_planner
