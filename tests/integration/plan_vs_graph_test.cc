// `vacgrasp plan FRAME --graph vision.yaml` and that graph itself, run on the
// same depth frame, give the same grasps: the CLI and the components share one
// perception (to_message) and one grasp planner (libs/grasp_planner).
// Real processes, real DDS on loopback (domain 60).
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace {

using namespace vacgrasp::testing;
using nlohmann::json;

bool near_rel(double a, double b, double rel = 1e-9) {
  return std::fabs(a - b) <= rel * std::max({std::fabs(a), std::fabs(b), 1e-12});
}

// The last line of `output` that is a JSON object holding `key`.
json last_json_with(const std::string& output, const std::string& key) {
  json found;
  std::istringstream lines(output);
  for (std::string line; std::getline(lines, line);) {
    if (line.empty() || line[0] != '{') continue;
    const json j = json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (j.is_object() && j.contains(key)) found = j;
  }
  return found;
}

TEST(PlanVsGraph, PlanOnAFrameGivesTheGraspsTheDemoGraphGivesOnIt) {
  const std::string src = VACGRASP_SOURCE_DIR;
  const std::string graph = src + "/config/graphs/vision.yaml";
  const std::string frame = src + "/config/data/demo/frame_001.png";

  // The demo graph on that one frame, without the gripper: the console prints
  // the ObjectEstimate and the GraspCommand as JSON (schema-driven printer).
  // stdout apart from stderr: a runtime log line (stderr) written while the
  // console prints must not split a JSON line.
  const auto run = run_process_split(vacgrasp_exe() + " run " + graph + " --domain 60 --only camera,perception,grasp_solver,console" +
                               " --set camera.path=" + frame + " --set camera.loop=false --set console.format=json" +
                               " --set console.max_elements=0 --max-samples 2 --duration 60");
  const std::string run_output = run.out + "\n[stderr]\n" + run.err;
  ASSERT_EQ(run.exit_code, 0) << run_output;
  const json command = last_json_with(run.out, "grasps");
  ASSERT_TRUE(command.is_object()) << run_output;
  ASSERT_FALSE(command["grasps"].empty()) << run_output;

  // The CLI on the same frame with the graph's parameters.
  // The intrinsics come from the graph's camera (file_sensor) too.
  const auto plan_run = run_process_split(vacgrasp_exe() + " plan " + frame + " --graph " + graph);
  const std::string plan_output = plan_run.out + "\n[stderr]\n" + plan_run.err;
  ASSERT_EQ(plan_run.exit_code, 0) << plan_output;
  const json planned = last_json_with(plan_run.out, "objects");
  ASSERT_TRUE(planned.is_object()) << plan_output;
  std::map<std::uint64_t, json> by_id;
  for (const auto& o : planned["objects"]) by_id[o["id"].get<std::uint64_t>()] = o;
  ASSERT_EQ(by_id.size(), command["grasps"].size()) << plan_output;

  int feasible = 0;
  std::vector<std::uint64_t> graph_order;
  for (const auto& g : command["grasps"]) {
    const std::uint64_t id = g["object_id"].get<std::uint64_t>();
    graph_order.push_back(id);
    ASSERT_TRUE(by_id.count(id)) << "object " << id << " is not in plan's output: " << plan_output;
    const json& p = by_id[id]["grasp"];
    SCOPED_TRACE("object " + std::to_string(id));
    EXPECT_EQ(p["feasible"].get<bool>(), g["feasible"].get<bool>());
    EXPECT_EQ(p["rank"].get<std::uint64_t>(), g["rank"].get<std::uint64_t>());
    if (!g["feasible"].get<bool>()) continue;
    ++feasible;
    ASSERT_EQ(p["cup_centers_rcs_m"].size(), 2u);
    for (int k = 0; k < 2; ++k) {
      EXPECT_TRUE(near_rel(p["cup_centers_rcs_m"][k][0].get<double>(), g["cup_centers_rcs"][k]["x"].get<double>()));
      EXPECT_TRUE(near_rel(p["cup_centers_rcs_m"][k][1].get<double>(), g["cup_centers_rcs"][k]["y"].get<double>()));
      EXPECT_TRUE(near_rel(p["cup_centers_rcs_m"][k][2].get<double>(), g["cup_centers_rcs"][k]["z"].get<double>()));
    }
    EXPECT_EQ(p["vacuum_level"]["name"], g["vacuum_level"]["name"]);
    EXPECT_TRUE(near_rel(p["vacuum_level"]["pressure_bar"].get<double>(), g["vacuum_level"]["pressure_bar"].get<double>()));
    EXPECT_TRUE(near_rel(p["vacuum_force_min_n"].get<double>(), g["vacuum_force_min_n"].get<double>()))
        << p["vacuum_force_min_n"] << " vs " << g["vacuum_force_min_n"];
  }
  EXPECT_GE(feasible, 1) << "the demo frames hold graspable boxes: " << run_output;
  EXPECT_EQ(planned["pick_order"].get<std::vector<std::uint64_t>>(), graph_order);
}

}  // namespace
