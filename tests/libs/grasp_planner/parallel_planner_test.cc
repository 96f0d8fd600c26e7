// The parallel planner gives the sequential planner's command: the same grasps,
// ranks, poses, forces, reasons and notes, bit for bit (compared as CDR bytes),
// on the grasp tests' problems (the rolling pin and the random problems of the
// agreement test, as estimated objects) and on multi-object estimates with seal
// points and quality flags. Only Grasp.solve_ms differs: it is wall time, so it
// is zeroed before the comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>

#include "fixtures.hpp"  // tests/libs/grasp: rolling_pin, random_problem

namespace vacgrasp::grasp_planner {
namespace {

const std::string kSource = VACGRASP_SOURCE_DIR;

vg::EstimatedObject object_of(const grasp::GraspProblem& p, std::uint32_t id, double x, double y, double z,
                              double yaw_rad) {
  vg::EstimatedObject o;
  o.id(id);
  o.mass_kg(p.mass_kg);
  vg::Vector3 com;
  com.x(p.com_scs_m.x);
  com.y(p.com_scs_m.y);
  com.z(p.com_scs_m.z);
  o.com_scs_m(com);
  for (const grasp::Vec2& v : p.surface_polygon_m) {
    vg::Point2 q;
    q.x(v.x);
    q.y(v.y);
    o.top_surface_polygon_scs().push_back(q);
  }
  vg::Pose pose;
  pose.position().x(x);
  pose.position().y(y);
  pose.position().z(z);
  const Eigen::Quaterniond q(Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()));
  pose.orientation().x(q.x());
  pose.orientation().y(q.y());
  pose.orientation().z(q.z());
  pose.orientation().w(q.w());
  o.scs_in_rcs(pose);
  return o;
}

// A measured top surface for the seal check: a 4 mm grid over the polygon's
// bounding box, inside it, with a hole of 2 cm around `hole` when given.
void add_surface_points(vg::EstimatedObject& o, std::mt19937& rng, bool with_hole) {
  double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
  for (const vg::Point2& v : o.top_surface_polygon_scs()) {
    min_x = std::min(min_x, v.x());
    max_x = std::max(max_x, v.x());
    min_y = std::min(min_y, v.y());
    max_y = std::max(max_y, v.y());
  }
  std::normal_distribution<float> noise(0.0f, 0.0005f);
  for (double x = min_x; x <= max_x; x += 0.004) {
    for (double y = min_y; y <= max_y; y += 0.004) {
      if (with_hole && std::hypot(x, y) < 0.02) continue;
      o.top_surface_points_scs().push_back(static_cast<float>(x));
      o.top_surface_points_scs().push_back(static_cast<float>(y));
      o.top_surface_points_scs().push_back(noise(rng));
    }
  }
}

// `count` objects: the rolling pin, then the agreement test's random problems
// (their geometry and mass; the gripper is the config's), at random places.
vg::ObjectEstimate estimate(std::uint32_t seed, std::size_t count, bool seal_points) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  vg::ObjectEstimate e;
  e.header().source_stamp().sec(1234);
  for (std::size_t i = 0; i < count; ++i) {
    const grasp::GraspProblem p = i == 0 ? grasp::testing::rolling_pin() : grasp::testing::random_problem(rng);
    vg::EstimatedObject o = object_of(p, static_cast<std::uint32_t>(i + 1), u(rng) - 0.5, u(rng) - 0.5,
                                      0.02 + 0.2 * u(rng), 6.28 * u(rng));
    if (i % 7 == 3) o.quality_flags(vg::QUALITY_MERGED_SUSPECTED);
    if (i % 11 == 5) o.quality_flags(vg::QUALITY_NO_FLAT_TOP);
    if (seal_points) add_surface_points(o, rng, i % 3 == 1);
    e.objects().push_back(o);
  }
  return e;
}

std::vector<std::uint8_t> bytes_without_times(vg::GraspCommand cmd) {
  for (vg::Grasp& g : cmd.grasps()) g.solve_ms(0.0);
  std::vector<std::uint8_t> out;
  serialize_message(cmd, out);
  return out;
}

PlannerConfig config(const std::string& pick_order) {
  const Params p = Params::from_yaml_text("gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n"
                                          "load_cases: [{tilt_x_deg: 0}, {accel_scs_mps2: [1, 0, 2]}]\n"
                                          "pick_order: " + pick_order + "\n",
                                          "graph.yaml", "component 'grasp'");
  return read_config(p);
}

void expect_same_as_sequential(const std::string& solver_name, const vg::ObjectEstimate& e, const PlannerConfig& c) {
  const auto sequential_solver = grasp::make_solver(solver_name);
  std::vector<std::string> sequential_notes;
  const vg::GraspCommand sequential = plan_grasps(e, c, *sequential_solver, &sequential_notes);
  ASSERT_EQ(sequential.grasps().size(), e.objects().size());
  std::size_t feasible = 0;
  for (const vg::Grasp& g : sequential.grasps()) feasible += g.feasible() ? 1 : 0;
  EXPECT_GT(feasible, 0u);  // the comparison covers real grasps, not only rejections
  for (int workers : {1, 2, 3, 4}) {
    ParallelPlanner planner(solver_name, workers);
    // Twice: a pool reused for a second estimate still gives the same.
    for (int round = 0; round < 2; ++round) {
      std::vector<std::string> notes;
      const vg::GraspCommand parallel = planner.plan(e, c, &notes);
      EXPECT_EQ(bytes_without_times(parallel), bytes_without_times(sequential))
          << solver_name << ", " << workers << " workers, round " << round;
      EXPECT_EQ(notes, sequential_notes) << solver_name << ", " << workers << " workers";
    }
  }
}

TEST(ParallelPlanner, LpGivesTheSequentialGraspsOnTheGraspTestProblems) {
  expect_same_as_sequential("lp", estimate(2024, 24, false), config("highest_first"));
}

TEST(ParallelPlanner, IpoptGivesTheSequentialGraspsOnTheGraspTestProblems) {
  expect_same_as_sequential("ipopt", estimate(2025, 40, false), config("least_vacuum_first"));
}

TEST(ParallelPlanner, BothSolversGiveTheSequentialGraspsWithSealChecksAndQualityFlags) {
  const vg::ObjectEstimate e = estimate(77, 20, true);
  for (const std::string solver : {"lp", "ipopt"}) expect_same_as_sequential(solver, e, config("highest_first"));
  expect_same_as_sequential("ipopt", e, config("input_order"));
}

TEST(ParallelPlanner, EmptyAndSingleObjectEstimates) {
  ParallelPlanner planner("ipopt", 2);
  const PlannerConfig c = config("highest_first");
  EXPECT_TRUE(planner.plan(vg::ObjectEstimate{}, c).grasps().empty());
  const vg::ObjectEstimate one = estimate(5, 1, false);
  const auto solver = grasp::make_solver("ipopt");
  EXPECT_EQ(bytes_without_times(planner.plan(one, c)), bytes_without_times(plan_grasps(one, c, *solver)));
}

TEST(ParallelPlanner, RefusesZeroWorkersAndAnUnknownSolver) {
  EXPECT_THROW(ParallelPlanner("lp", 0), std::invalid_argument);
  EXPECT_THROW(ParallelPlanner("simplex", 2), std::invalid_argument);
}

}  // namespace
}  // namespace vacgrasp::grasp_planner
