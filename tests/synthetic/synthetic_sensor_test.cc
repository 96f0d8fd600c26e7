// synthetic_sensor inside the real runtime, as a separate `vacgrasp run` process.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <sstream>

#include "../runtime/test_support.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

using namespace vacgrasp::testing;

namespace {

std::string graph_text(int domain, const std::string& sensor_params) {
  return dds_header(domain) +
         "components:\n"
         "  - id: cam\n"
         "    plugin: synthetic_sensor\n"
         "    params: " + sensor_params + "\n"
         "    outputs: {cloud: /cloud, truth: /truth}\n"
         "  - {id: show_cloud, plugin: console_printer, inputs: {in: /cloud}}\n"
         "  - {id: show_truth, plugin: console_printer, inputs: {in: /truth}}\n";
}

TEST(SyntheticSensor, PublishesOrganizedCloudsAndTheirGroundTruth) {
  TempDir dir("synthetic_sensor_demo");
  const std::string scene = std::string(VACGRASP_SOURCE_DIR) + "/config/scenes/demo_three_objects.yaml";
  const std::string graph =
      dir.write("g.yaml", graph_text(151, "{scene_file: " + scene + ", rate_hz: 10, seed: 4, max_frames: 2}"));
  const auto r = run_process(vacgrasp_exe() + " run " + graph + " --max-samples 4 --duration 30");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("/cloud seq 0: cloud 640 x 480"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/cloud seq 1: cloud 640 x 480"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("/truth seq 0: 3 object(s)"), std::string::npos) << r.output;
  // The board box of the demo scene: 25 x 18 x 10 cm, 150 kg/m^3 shell of 4 mm -> 101 g.
  EXPECT_NE(r.output.find("object 0: 25.0 x 18.0 x 10.0 cm, 101 g (cardboard)"), std::string::npos) << r.output;
  // The bottle: 8 x 8 x 25 cm of water, 1257 g.
  EXPECT_NE(r.output.find("object 2: 8.0 x 8.0 x 25.0 cm, 1257 g (water_filled)"), std::string::npos) << r.output;
}

TEST(SyntheticSensor, TruthTopicCarriesTheExactScsPoseTablePlaneAndMass) {
  TempDir dir("synthetic_sensor_truth");
  const std::string scene = std::string(VACGRASP_SOURCE_DIR) + "/config/scenes/board_box_45deg.yaml";
  const std::string graph = dir.write(
      "g.yaml", dds_header(154) +
                    "components:\n"
                    "  - id: cam\n"
                    "    plugin: synthetic_sensor\n"
                    "    params: {scene_file: " + scene + ", rate_hz: 10, max_frames: 1}\n"
                    "    outputs: {cloud: /cloud, truth: /truth}\n"
                    "  - {id: show, plugin: console_printer, params: {format: json, max_elements: 8}, inputs: {in: /truth}}\n");
  const auto r = run_process(vacgrasp_exe() + " run " + graph + " --max-samples 1 --duration 30");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  nlohmann::json msg;
  std::istringstream lines(r.output);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] == '{') msg = nlohmann::json::parse(line);
  ASSERT_FALSE(msg.is_null()) << r.output;
  const auto truth = vacgrasp::synthetic::compute_truth(vacgrasp::synthetic::load_scene(scene));
  EXPECT_EQ(msg["header"]["frame_id"], "ccs");
  EXPECT_TRUE(msg["table_found"].get<bool>());
  EXPECT_NEAR(msg["table_ccs"]["d"].get<double>(), truth.table_ccs.d, 1e-9);
  EXPECT_NEAR(msg["table_ccs"]["normal"]["y"].get<double>(), truth.table_ccs.normal.y(), 1e-9);
  ASSERT_EQ(msg["objects"].size(), 1u);
  const auto& o = msg["objects"][0];
  const auto& t = truth.objects[0];
  const auto& pos = o["scs_in_ccs"]["position"];
  EXPECT_NEAR(pos["x"].get<double>(), t.scs_origin_ccs.x(), 1e-9);
  EXPECT_NEAR(pos["y"].get<double>(), t.scs_origin_ccs.y(), 1e-9);
  EXPECT_NEAR(pos["z"].get<double>(), t.scs_origin_ccs.z(), 1e-9);
  // The SCS z axis of the published quaternion is the true top normal.
  const auto& q = o["scs_in_ccs"]["orientation"];
  const Eigen::Quaterniond rq(q["w"].get<double>(), q["x"].get<double>(), q["y"].get<double>(), q["z"].get<double>());
  EXPECT_NEAR((rq.toRotationMatrix().col(2) - t.scs_z_ccs).norm(), 0.0, 1e-9);
  EXPECT_NEAR(o["mass_kg"].get<double>(), t.mass_kg, 1e-12);
  EXPECT_EQ(o["mass_source"], "MASS_HOLLOW_WALL");
  EXPECT_NEAR(o["com_scs_m"]["z"].get<double>(), -0.05, 1e-9);
  EXPECT_EQ(o["top_surface_polygon_scs"].size(), 4u);
}

TEST(SyntheticSensor, InlineSceneErrorNamesTheComponentAndField) {
  TempDir dir("synthetic_sensor_bad");
  const std::string graph = dir.write(
      "g.yaml", graph_text(152, "{scene_yaml: \"camera: {orbit: {distance_m: -1, elevation_deg: 45}}\"}"));
  const auto r = run_process(vacgrasp_exe() + " run " + graph + " --duration 5");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("component 'cam'"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("camera.orbit.distance_m: expected > 0"), std::string::npos) << r.output;
}

TEST(SyntheticSensor, MissingSceneFileIsAConfigurationError) {
  TempDir dir("synthetic_sensor_missing");
  const std::string graph = dir.write("g.yaml", graph_text(153, "{scene_file: /nonexistent/s.yaml}"));
  const auto r = run_process(vacgrasp_exe() + " run " + graph + " --duration 5");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("/nonexistent/s.yaml: cannot open scene file"), std::string::npos) << r.output;
}

}  // namespace
