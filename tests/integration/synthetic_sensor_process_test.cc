// synthetic_sensor inside the real runtime, as a separate `vacgrasp run` process
// over Fast DDS. Its behaviour in detail, on the test harness: tests/components/synthetic_sensor.
#include <gtest/gtest.h>

#include <sstream>

#include "../runtime/test_support.hpp"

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

}  // namespace
