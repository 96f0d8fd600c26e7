// Cyclone DDS and Fast DDS processes running one graph, and the topic tools
// on Cyclone watching a Fast DDS graph. Real processes (`vacgrasp run`),
// loopback only, private domains 173-175.
#include <gtest/gtest.h>

#include <csignal>

#include "test_support.hpp"

using namespace vacgrasp::testing;

namespace {

// transient_local: a Cyclone reader joining a running Fast DDS writer can learn
// of it late (DDS-NOTES, docs/graph.md); the late joiner still gets the history.
std::string relay_graph(int domain, const std::string& seq_file, int count) {
  return pipeline_graph(domain, seq_file, count, 50, "transient_local");
}

TEST(MultiProcessCrossVendor, FastDdsAndCycloneDdsProcessesRunOneGraphBothWays) {
  // src and sink in a Fast DDS process, relay in a Cyclone DDS process: every
  // message crosses vendors twice (Fast -> Cyclone -> Fast).
  TempDir dir("cross_vendor_processes");
  const std::string graph = dir.write("g.yaml", relay_graph(173, dir.file("seq"), 5));
  BackgroundProcess relay(vacgrasp_exe() + " run " + graph + " --middleware cyclonedds --only relay --duration 30",
                          dir.file("relay.log"));
  BackgroundProcess ends(vacgrasp_exe() + " run " + graph + " --only src,sink --max-samples 5 --duration 30",
                         dir.file("ends.log"));
  const int ends_exit = ends.wait(40);
  relay.signal(SIGTERM);
  const int relay_exit = relay.wait(10);
  EXPECT_EQ(ends_exit, 0) << ends.output();
  EXPECT_EQ(relay_exit, 0) << relay.output();
  EXPECT_EQ(read_lines(dir.file("seq")), (std::vector<std::string>{"0", "1", "2", "3", "4"}))
      << ends.output() << relay.output();
  EXPECT_NE(relay.output().find("relay: 5 samples in"), std::string::npos) << relay.output();
}

TEST(MultiProcessCrossVendor, TopicToolsWithCycloneSeeAFastDdsGraph) {
  TempDir dir("cross_vendor_topic");
  const std::string graph = dir.write("g.yaml", relay_graph(174, dir.file("seq"), 100000));
  BackgroundProcess running(vacgrasp_exe() + " run " + graph + " --only src --duration 60", dir.file("run.log"));
  const std::string options = " --domain 174 --loopback --middleware cyclonedds";
  const auto list = run_process(vacgrasp_exe() + " topic list --wait 2" + options);
  EXPECT_NE(list.output.find("/raw  [vg::PointCloud]  1 writer(s)"), std::string::npos) << list.output;
  const auto echo = run_process(vacgrasp_exe() + " topic echo /raw --count 1 --format json --wait 5" + options);
  EXPECT_EQ(echo.exit_code, 0) << echo.output;
  EXPECT_NE(echo.output.find("\"xyz\":[0.10000000149011612,0.20000000298023224,0.5]"), std::string::npos)
      << echo.output;
  const auto bad = run_process(vacgrasp_exe() + " topic list --wait 0 --middleware opendds");
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("fastdds, cyclonedds"), std::string::npos) << bad.output;
  running.signal(SIGINT);
  EXPECT_EQ(running.wait(10), 0) << running.output();
}

TEST(MultiProcessCrossVendor, RecorderOnCycloneCapturesAFastDdsGraph) {
  TempDir dir("cross_vendor_record");
  const std::string bag = dir.file("nums.mcap");
  const std::string graph = dir.write("g.yaml", pipeline_graph(175, dir.file("seq"), 10, 50, "transient_local"));
  BackgroundProcess recorder(vacgrasp_exe() + " record /raw -o " + bag +
                                 " --duration 4 --loopback --middleware cyclonedds --graph " + graph,
                             dir.file("record.log"));
  BackgroundProcess source(vacgrasp_exe() + " run " + graph + " --only src --duration 3", dir.file("source.log"));
  EXPECT_EQ(source.wait(20), 0) << source.output();
  EXPECT_EQ(recorder.wait(20), 0) << recorder.output();
  const auto info = run_process(vacgrasp_exe() + " bag info " + bag);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("/raw"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("vg::PointCloud"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("messages:     10\n"), std::string::npos) << info.output << recorder.output();
  EXPECT_NE(recorder.output().find("received 10, written 10, lost 0"), std::string::npos) << recorder.output();
}

}  // namespace
