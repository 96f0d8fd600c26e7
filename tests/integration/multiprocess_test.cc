// Real processes: halves of one graph in two `vacgrasp run --only` processes,
// and the CLI tools against a running graph. Loopback only, private domains.
#include <gtest/gtest.h>

#include <csignal>

#include "test_support.hpp"

using namespace vacgrasp::testing;

namespace {

TEST(MultiProcess, TwoProcessesRunHalvesOfOneGraphOverDds) {
  TempDir dir("two_process");
  const std::string graph = dir.write("g.yaml", pipeline_graph(121, dir.file("seq"), 5));
  // The consumer half first, so the producer finds its reader when it starts.
  BackgroundProcess consumer(vacgrasp_exe() + " run " + graph + " --only relay,sink --max-samples 5 --duration 30",
                             dir.file("consumer.log"));
  BackgroundProcess producer(vacgrasp_exe() + " run " + graph + " --only src --duration 30", dir.file("producer.log"));
  const int consumer_exit = consumer.wait(40);
  producer.signal(SIGTERM);
  const int producer_exit = producer.wait(10);
  EXPECT_EQ(consumer_exit, 0) << consumer.output();
  EXPECT_EQ(producer_exit, 0) << producer.output();
  EXPECT_EQ(read_lines(dir.file("seq")), (std::vector<std::string>{"0", "1", "2", "3", "4"})) << consumer.output();
  EXPECT_NE(consumer.output().find("received 5 samples"), std::string::npos) << consumer.output();
  EXPECT_NE(producer.output().find("stopping: interrupted"), std::string::npos) << producer.output();
}

TEST(MultiProcess, FullSizeCloudsCrossProcessesIntact) {
  TempDir dir("two_process_large");
  // 640x480 depth frames (3.7 MB per cloud) at 10 Hz from one process to another.
  const std::string data = std::string(VACGRASP_SOURCE_DIR) + "/config/data/demo";
  const std::string graph = dir.write(
      "g.yaml", dds_header(125) +
                    "topics:\n  - {name: /cloud, type: PointCloud, qos: {reliability: reliable, depth: 4}}\n"
                    "components:\n"
                    "  - id: cam\n    plugin: file_sensor\n"
                    "    params: {path: " + data + "/frame_*.png, intrinsics_file: " + data +
                    "/intrinsics.yaml, rate_hz: 10, loop: true}\n"
                    "    outputs: {cloud: /cloud}\n"
                    "  - {id: out, plugin: console_printer, inputs: {in: /cloud}}\n");
  BackgroundProcess consumer(vacgrasp_exe() + " run " + graph + " --only out --max-samples 10 --duration 40",
                             dir.file("consumer.log"));
  BackgroundProcess producer(vacgrasp_exe() + " run " + graph + " --only cam --duration 40", dir.file("producer.log"));
  EXPECT_EQ(consumer.wait(50), 0) << consumer.output();
  producer.signal(SIGTERM);
  producer.wait(10);
  const std::string out = consumer.output();
  EXPECT_NE(out.find("received 10 samples"), std::string::npos) << out;
  // Every cloud arrives whole: 640 x 480 points and the full CDR size.
  std::size_t whole = 0;
  for (std::size_t at = out.find("cloud 640 x 480, 3686492 bytes"); at != std::string::npos;
       at = out.find("cloud 640 x 480, 3686492 bytes", at + 1)) {
    whole++;
  }
  EXPECT_GE(whole, 10u) << out;
}

TEST(Cli, RunRefusesABrokenGraphWithExitCode3AndLocatedErrors) {
  TempDir dir("cli_broken");
  const std::string graph = dir.write("bad.yaml", dds_header(122) +
                                                      "components:\n"
                                                      "  - {id: src, plugin: test_source, params: {rate_hz: 0}, outputs: {out: /a}}\n");
  const auto r = run_process(vacgrasp_exe() + " run " + graph);
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("nothing was started"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bad.yaml:4:"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("rate_hz: expected > 0, got 0"), std::string::npos) << r.output;
}

TEST(Cli, GraphPrintsTheWiringAndDot) {
  TempDir dir("cli_graph");
  const std::string graph = dir.write("g.yaml", pipeline_graph(123, dir.file("seq"), 1));
  const auto text = run_process(vacgrasp_exe() + " graph " + graph);
  EXPECT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("relay [test_relay]"), std::string::npos) << text.output;
  EXPECT_NE(text.output.find("<- in: /raw  vg::PointCloud"), std::string::npos) << text.output;
  const auto dot = run_process(vacgrasp_exe() + " graph " + graph + " --dot");
  EXPECT_NE(dot.output.find("\"src\" -> \"topic:/raw\" [label=\"out\"]"), std::string::npos) << dot.output;
}

TEST(Cli, TopicListEchoAndHzSeeARunningGraph) {
  TempDir dir("cli_topic");
  const std::string graph = dir.write("g.yaml", pipeline_graph(124, dir.file("seq"), 100000, 20));
  BackgroundProcess running(vacgrasp_exe() + " run " + graph + " --only src --duration 60", dir.file("run.log"));
  const std::string domain = " --domain 124 --loopback";
  const auto list = run_process(vacgrasp_exe() + " topic list --wait 3" + domain);
  EXPECT_NE(list.output.find("/raw  [vg::PointCloud]  1 writer(s)"), std::string::npos) << list.output;
  const auto echo = run_process(vacgrasp_exe() + " topic echo /raw --count 2 --format json --wait 5" + domain);
  EXPECT_EQ(echo.exit_code, 0) << echo.output;
  EXPECT_NE(echo.output.find("\"xyz\":[0.10000000149011612,0.20000000298023224,0.5]"), std::string::npos)
      << echo.output;
  const auto yaml = run_process(vacgrasp_exe() + " topic echo /raw --count 1 --format yaml --wait 5" + domain);
  EXPECT_NE(yaml.output.find("width: 1"), std::string::npos) << yaml.output;
  const auto hz = run_process(vacgrasp_exe() + " topic hz /raw --duration 3 --wait 5" + domain);
  EXPECT_NE(hz.output.find("average rate: "), std::string::npos) << hz.output;
  // The source ticks at 20 Hz: the measured rate must be near it.
  const auto at = hz.output.rfind("average rate: ");
  ASSERT_NE(at, std::string::npos);
  const double rate = std::stod(hz.output.substr(at + 14));
  EXPECT_GT(rate, 12.0) << hz.output;
  EXPECT_LT(rate, 28.0) << hz.output;
  const auto missing = run_process(vacgrasp_exe() + " topic echo /nothing --wait 1" + domain);
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.output.find("no writer of topic '/nothing'"), std::string::npos) << missing.output;
  running.signal(SIGINT);
  EXPECT_EQ(running.wait(10), 0) << running.output();
}

}  // namespace
