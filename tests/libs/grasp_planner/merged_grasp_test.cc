// The grasp components' glue (components/grasp_solver_lp) says so when it plans
// an object that perception suspects to be several (QUALITY_MERGED_SUSPECTED).
#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Geometry>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>

namespace vacgrasp::grasp_planner {
namespace {

const std::string kSource = VACGRASP_SOURCE_DIR;

vg::EstimatedObject box_top(std::uint32_t id, std::uint32_t quality_flags) {
  vg::EstimatedObject o;
  o.id(id);
  o.mass_kg(0.3);
  o.quality_flags(quality_flags);
  vg::Vector3 com;
  com.x(0.0); com.y(0.0); com.z(-0.04);
  o.com_scs_m(com);
  for (auto [x, y] : {std::pair{-0.1, -0.06}, {0.1, -0.06}, {0.1, 0.06}, {-0.1, 0.06}}) {
    vg::Point2 p;
    p.x(x); p.y(y);
    o.top_surface_polygon_scs().push_back(p);
  }
  vg::Pose pose;
  vg::Vector3 t;
  t.x(0.4); t.y(0.0); t.z(0.08);
  pose.position(t);
  vg::Quaternion q;
  q.x(0); q.y(0); q.z(0); q.w(1);
  pose.orientation(q);
  o.scs_in_rcs(pose);
  return o;
}

TEST(MergedSuspectedGrasp, PlannedObjectSaysPerceptionSuspectsSeveralObjects) {
  const PlannerConfig c = read_config(Params::from_yaml_text(
      "gripper_file: " + kSource + "/config/grippers/paper_two_cup.yaml\n", "graph.yaml", "component 'grasp'"));
  vg::ObjectEstimate in;
  in.objects().push_back(box_top(1, 0));
  in.objects().push_back(box_top(2, vg::QUALITY_MERGED_SUSPECTED));
  const auto solver = grasp::make_solver("lp");
  std::vector<std::string> notes;
  const vg::GraspCommand cmd = plan_grasps(in, c, *solver, &notes);
  ASSERT_EQ(cmd.grasps().size(), 2u);
  for (const vg::Grasp& g : cmd.grasps()) {
    // The solver's answer is unchanged: both tops are the same and feasible.
    EXPECT_TRUE(g.feasible()) << g.reason();
    const bool says = g.reason().find("QUALITY_MERGED_SUSPECTED") != std::string::npos;
    EXPECT_EQ(says, g.object_id() == 2u) << g.object_id() << ": " << g.reason();
  }
  const bool noted = std::any_of(notes.begin(), notes.end(), [](const std::string& n) {
    return n.rfind("object 2:", 0) == 0 && n.find("several touching objects") != std::string::npos;
  });
  EXPECT_TRUE(noted);
}

}  // namespace
}  // namespace vacgrasp::grasp_planner
