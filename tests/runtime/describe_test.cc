// `vacgrasp plugins --describe`: a plugin's ports and parameters, recorded
// from what its constructor actually reads (real plugins, real executable).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <vacgrasp/runtime/describe.hpp>

#include "test_support.hpp"

using vacgrasp::ComponentDescription;
using vacgrasp::ParamDescription;
using vacgrasp::Params;
using vacgrasp::PluginCatalog;
using vacgrasp::describe_component;
using namespace vacgrasp::testing;

namespace {

const ParamDescription* find_param(const ComponentDescription& d, const std::string& name) {
  for (const auto& p : d.params) {
    if (p.name == name) return &p;
  }
  return nullptr;
}

TEST(Describe, GripperSimulatorListsItsPortsTimerAndParametersWithDefaultsAndBounds) {
  PluginCatalog catalog;
  const auto d = describe_component(*catalog.load("vacuum_gripper_sim"), Params("x"));
  EXPECT_TRUE(d.complete) << d.stopped_because;
  ASSERT_EQ(d.inputs.size(), 1u);
  EXPECT_EQ(d.inputs[0].name, "grasps");
  EXPECT_EQ(d.inputs[0].type_name, "vg::GraspCommand");
  ASSERT_EQ(d.outputs.size(), 1u);
  EXPECT_EQ(d.outputs[0].name, "status");
  EXPECT_EQ(d.outputs[0].type_name, "vg::VacuumStatus");
  ASSERT_EQ(d.timer_periods_s.size(), 1u);
  EXPECT_DOUBLE_EQ(d.timer_periods_s[0], 1.0 / 20);
  const auto* rate = find_param(d, "rate_hz");
  ASSERT_NE(rate, nullptr);
  EXPECT_EQ(rate->type, "double");
  EXPECT_EQ(rate->default_text, "20");
  EXPECT_EQ(rate->bounds, "> 0 and <= 1000");
  EXPECT_FALSE(rate->required);
  const auto* publish = find_param(d, "publish");
  ASSERT_NE(publish, nullptr);
  EXPECT_EQ(publish->default_text, "periodic");
  EXPECT_EQ(publish->one_of, (std::vector<std::string>{"periodic", "on_change"}));
  const auto* leak = find_param(d, "leak_rate_per_s");
  ASSERT_NE(leak, nullptr);
  EXPECT_EQ(leak->expected_size, 2u);
  EXPECT_NE(find_param(d, "hold_time_s"), nullptr);
}

TEST(Describe, GivenValuesChangeWhatIsReadAndUnreadOnesAreNamed) {
  PluginCatalog catalog;
  Params given("x");
  given.set_from_text("rate_hz", "50");
  given.set_from_text("no_such", "1");
  const auto d = describe_component(*catalog.load("vacuum_gripper_sim"), given);
  ASSERT_EQ(d.timer_periods_s.size(), 1u);
  EXPECT_DOUBLE_EQ(d.timer_periods_s[0], 1.0 / 50);
  EXPECT_EQ(find_param(d, "rate_hz")->default_text, "20");  // the default stays the default
  EXPECT_EQ(d.given_but_unread, std::vector<std::string>{"no_such"});
}

TEST(Describe, SolverWithoutItsGripperSaysWhereAndWhyItStopped) {
  PluginCatalog catalog;
  const auto d = describe_component(*catalog.load("grasp_solver_lp"), Params("x"));
  EXPECT_FALSE(d.complete);
  EXPECT_NE(d.stopped_because.find("give exactly one of gripper_file and gripper"), std::string::npos)
      << d.stopped_because;
  EXPECT_NE(find_param(d, "gripper_file"), nullptr);  // what it read up to then
  const std::string text = vacgrasp::format_description(d, "text");
  EXPECT_NE(text.find("the constructor stopped early"), std::string::npos) << text;
  EXPECT_NE(text.find("--set NAME=VALUE"), std::string::npos) << text;
}

TEST(Describe, SolverWithAGripperFileListsPortsAndEveryParameter) {
  const std::string gripper = std::string(VACGRASP_SOURCE_DIR) + "/config/grippers/paper_two_cup.yaml";
  const auto r = run_process(vacgrasp_exe() + " plugins --describe grasp_solver_lp --set gripper_file=" + gripper +
                             " --format json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_TRUE(j["complete"].get<bool>()) << r.output;
  EXPECT_EQ(j["inputs"][0]["name"], "objects");
  EXPECT_EQ(j["inputs"][0]["type"], "vg::ObjectEstimate");
  EXPECT_EQ(j["outputs"][0]["name"], "grasps");
  EXPECT_EQ(j["outputs"][0]["type"], "vg::GraspCommand");
  std::map<std::string, nlohmann::json> params;
  for (const auto& p : j["parameters"]) params[p["name"].get<std::string>()] = p;
  ASSERT_TRUE(params.count("yaw_samples")) << r.output;
  EXPECT_EQ(params["yaw_samples"]["type"], "int");
  EXPECT_EQ(params["yaw_samples"]["default"], "90");
  EXPECT_EQ(params["yaw_samples"]["bounds"], ">= 4 and <= 3600");
  EXPECT_EQ(params["safety_factor"]["bounds"], ">= 1");
  EXPECT_EQ(params["pick_order"]["one_of"].size(), 3u);
  EXPECT_TRUE(params["gripper_file"]["required"].get<bool>());
  EXPECT_EQ(params["load_cases"]["type"], "list of maps");
  EXPECT_TRUE(params.count("load_cases[].gravity_scs_mps2")) << r.output;
}

TEST(Describe, CliTextAndYamlAndUnknownPlugin) {
  const auto text = run_process(vacgrasp_exe() + " plugins --describe vacuum_gripper_sim");
  EXPECT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("rate_hz                     double   default 20, > 0 and <= 1000"), std::string::npos)
      << text.output;
  EXPECT_NE(text.output.find("grasps  vg::GraspCommand"), std::string::npos) << text.output;
  const auto yaml = run_process(vacgrasp_exe() + " plugins --describe vacuum_gripper_sim --format yaml");
  EXPECT_NE(yaml.output.find("  - name: 'rate_hz'\n    type: double\n    required: false\n    default: '20'\n"
                             "    bounds: '> 0 and <= 1000'\n"),
            std::string::npos)
      << yaml.output;
  const auto unknown = run_process(vacgrasp_exe() + " plugins --describe no_such_plugin");
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.output.find("unknown plugin 'no_such_plugin'"), std::string::npos) << unknown.output;
}

}  // namespace
