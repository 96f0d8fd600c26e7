// file_sensor inside the real runtime, as a separate `vacgrasp run` process over
// Fast DDS. Its behaviour in detail, on the test harness: tests/components/file_sensor.
#include <gtest/gtest.h>

#include <vacgrasp/cloud_io/cloud_io.hpp>

#include "../runtime/test_support.hpp"

using namespace vacgrasp::testing;

namespace {

TEST(FileSensor, PublishesEveryFileOfAFolderInOrder) {
  TempDir dir("file_sensor_folder");
  std::filesystem::create_directories(dir.path() / "clouds");
  for (int i = 0; i < 3; ++i) {
    vacgrasp::cloud_io::CloudFrame f;
    f.width = 2 + i;
    f.height = 1;
    for (std::uint32_t p = 0; p < f.width; ++p) f.xyz.insert(f.xyz.end(), {0.0f, 0.0f, 1.0f + i});
    vacgrasp::cloud_io::save_pcd((dir.path() / "clouds" / ("f" + std::to_string(i) + ".pcd")).string(), f);
  }
  const std::string graph = dir.write("g.yaml", dds_header(141) +
                                                    "components:\n"
                                                    "  - id: cam\n"
                                                    "    plugin: file_sensor\n"
                                                    "    params: {path: " + (dir.path() / "clouds").string() +
                                                    ", rate_hz: 20}\n"
                                                    "    outputs: {cloud: /cloud}\n"
                                                    "  - {id: out, plugin: console_printer, inputs: {in: /cloud}}\n");
  const auto r = run_process(vacgrasp_exe() + " run " + graph + " --max-samples 3 --duration 20");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto first = r.output.find("seq 0: cloud 2 x 1");
  const auto second = r.output.find("seq 1: cloud 3 x 1");
  const auto third = r.output.find("seq 2: cloud 4 x 1");
  ASSERT_NE(first, std::string::npos) << r.output;
  ASSERT_NE(second, std::string::npos) << r.output;
  ASSERT_NE(third, std::string::npos) << r.output;
  EXPECT_LT(first, second);
  EXPECT_LT(second, third);
}

}  // namespace
