// The closed pick cycle as `vacgrasp run` processes (issue 10): a triggered
// synthetic camera on the 3-object demo scene, perception, the LP grasp
// solver, the commanded gripper simulator judging every grasp on the true
// objects, and the cell controller triggering itself until the table is empty.
// Once in one process on the in-process transport, once split over two
// processes on real Fast DDS (loopback, domain 24).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "test_support.hpp"

namespace {

using namespace vacgrasp::testing;

const std::string kSrc = VACGRASP_SOURCE_DIR;

// `solver_extra`: more parameters of the grasp solver (", plan_first_n: 1").
std::string graph(const std::string& dds, const std::string& solver_extra = "") {
  return dds +
         "plugin_path: [" VACGRASP_PLUGIN_DIR "]\n"
         "topics:\n"
         "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, durability: volatile, depth: 2}}\n"
         "  - {name: /camera/trigger, type: CellTrigger, qos: {reliability: reliable, depth: 10}}\n"
         "  - {name: /vacgrasp/objects, type: ObjectEstimate, qos: {reliability: reliable, durability: transient_local, depth: 1}}\n"
         "  - {name: /vacgrasp/grasps, type: GraspCommand, qos: {reliability: reliable, durability: transient_local, depth: 1}}\n"
         "  - {name: /gripper/command, type: GripperCommand, qos: {reliability: reliable, depth: 10}}\n"
         "  - {name: /gripper/placed, type: GripperCommand, qos: {reliability: reliable, depth: 10}}\n"
         "  - {name: /gripper/status, type: VacuumStatus, qos: {reliability: reliable, durability: transient_local, depth: 1}}\n"
         "  - {name: /cell/trigger, type: CellTrigger, qos: {reliability: reliable, depth: 10}}\n"
         "  - {name: /cell/status, type: CellStatus, qos: {reliability: reliable, durability: transient_local, depth: 1}}\n"
         "components:\n"
         "  - id: camera\n"
         "    plugin: synthetic_sensor\n"
         "    params: {scene_file: " + kSrc + "/config/scenes/demo_three_objects.yaml, cell_file: " + kSrc +
         "/config/cells/default.yaml}\n"
         "    inputs: {trigger: /camera/trigger, placed: /gripper/placed}\n"
         "    outputs: {cloud: /camera/cloud}\n"
         "  - id: perception\n"
         "    plugin: perception\n"
         "    params:\n"
         "      object_estimator:\n"
         "        cell_file: " + kSrc + "/config/cells/default.yaml\n"
         "        materials: {carton: {density_kg_m3: 150, hollow: true, wall_thickness_m: 0.004}, beech: {density_kg_m3: 690},"
         " water: {density_kg_m3: 1000}}\n"
         "        material: carton\n"
         "        catalogue:\n"
         "          - {name: box, dimensions_m: [0.25, 0.18, 0.10], material: carton}\n"
         "          - {name: pin, dimensions_m: [0.40, 0.05, 0.05], material: beech}\n"
         "          - {name: bottle, dimensions_m: [0.08, 0.08, 0.25], material: water}\n"
         "    inputs: {cloud: /camera/cloud}\n"
         "    outputs: {objects: /vacgrasp/objects}\n"
         "  - id: grasp_solver\n"
         "    plugin: grasp_solver_lp\n"
         "    params: {gripper_file: " + kSrc + "/config/grippers/paper_two_cup.yaml, safety_factor: 1.2,"
         " load_cases: [{tilt_x_deg: 0}, {tilt_x_deg: 0, accel_scs_mps2: [0, 0, 2.0]}]" + solver_extra + "}\n"
         "    inputs: {objects: /vacgrasp/objects}\n"
         "    outputs: {grasps: /vacgrasp/grasps}\n"
         "  - id: gripper\n"
         "    plugin: vacuum_gripper_sim\n"
         "    params: {gripper_file: " + kSrc + "/config/grippers/paper_two_cup.yaml, scene_file: " + kSrc +
         "/config/scenes/demo_three_objects.yaml, cell_file: " + kSrc + "/config/cells/default.yaml, rate_hz: 50}\n"
         "    inputs: {command: /gripper/command}\n"
         "    outputs: {status: /gripper/status, placed: /gripper/placed}\n"
         // Timeouts far above a frame's time: this test is about picking every object, and a
         // sanitized build on a loaded machine renders a frame in seconds (CAMERA_SILENT at 3 s).
         "  - id: cell\n"
         "    plugin: cell_controller\n"
         "    allow_cycle: true\n"
         "    params: {gripper_file: " + kSrc + "/config/grippers/paper_two_cup.yaml, trigger_period_s: 1.0, max_jobs: 6,"
         " frame_timeout_s: 30, plan_timeout_s: 30, job_timeout_s: 60}\n"
         "    inputs: {trigger: /cell/trigger, cloud: /camera/cloud, objects: /vacgrasp/objects, grasps: /vacgrasp/grasps,"
         " gripper_status: /gripper/status}\n"
         "    outputs: {status: /cell/status, gripper_command: /gripper/command, camera_trigger: /camera/trigger}\n";
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

void expect_table_picked_empty(const std::string& controller_log, const std::string& camera_log) {
  for (const char* name : {"board_box", "rolling_pin", "plastic_bottle"})
    EXPECT_EQ(count(camera_log, "object '" + std::string(name) + "' was picked"), 1) << name << "\n" << camera_log;
  EXPECT_EQ(count(controller_log, "sealed, held, placed"), 3) << controller_log;
  EXPECT_NE(controller_log.find("3 placed"), std::string::npos) << controller_log;
  EXPECT_NE(controller_log.find("NO_OBJECT"), std::string::npos) << controller_log;  // then the table is empty
}

}  // namespace

TEST(CellClosedLoop, PicksEveryObjectOfAThreeObjectSceneOnTheInProcessTransport) {
  const std::string file = std::string(VACGRASP_TEST_TMP) + "/cell_closed_loop_inproc.yaml";
  write_text(file, graph("dds: {middleware: inproc}\n"));
  const auto run = run_process(vacgrasp_exe() + " run " + file + " --duration 100");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  expect_table_picked_empty(run.output, run.output);
}

// The cell acts on the early command (rank 0 first) while the solver may give
// up the rest of a frame for a newer one (supersede, its default with plan_first_n).
TEST(CellClosedLoop, PicksEveryObjectOnTheEarlyCommandsOfASolverWithPlanFirstN) {
  const std::string file = std::string(VACGRASP_TEST_TMP) + "/cell_closed_loop_first_n.yaml";
  write_text(file, graph("dds: {middleware: inproc}\n", ", plan_first_n: 1"));
  const auto run = run_process(vacgrasp_exe() + " run " + file + " --duration 100");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("the first 1 grasp(s) published first, a newer estimate supersedes"), std::string::npos)
      << run.output;
  expect_table_picked_empty(run.output, run.output);
}

TEST(CellClosedLoop, PicksEveryObjectWithTheCellAndTheVisionInTwoProcessesOverFastDds) {
  const std::string file = std::string(VACGRASP_TEST_TMP) + "/cell_closed_loop_dds.yaml";
  write_text(file, graph("dds: {domain_id: 24, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"));
  const std::string vision_log = std::string(VACGRASP_TEST_TMP) + "/cell_closed_loop_vision.log";
  BackgroundProcess vision(vacgrasp_exe() + " run " + file + " --only camera,perception,grasp_solver --duration 110",
                           vision_log);
  const auto cell = run_process(vacgrasp_exe() + " run " + file + " --only gripper,cell --duration 100");
  vision.signal(SIGINT);
  vision.wait(20);
  ASSERT_EQ(cell.exit_code, 0) << cell.output;
  expect_table_picked_empty(cell.output, vision.output());
}
