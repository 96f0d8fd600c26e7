// `vacgrasp record` and `vacgrasp play` from the command line, around real
// graphs in other processes (loopback, private domains).
#include <gtest/gtest.h>

#include <csignal>

#include "test_support.hpp"

using namespace vacgrasp::testing;

namespace {

std::string source_graph(int domain, int count) {
  return dds_header(domain) +
         // transient_local: a recorder that discovers the writer late still gets every sample.
         "topics:\n  - {name: /nums, type: PointCloud, qos: {reliability: reliable, durability: transient_local, depth: 50}}\n"
         "components:\n"
         "  - {id: src, plugin: test_source, params: {count: " + std::to_string(count) +
         ", rate_hz: 20}, outputs: {out: /nums}}\n";
}

TEST(RecordPlayCli, RecordsALiveTopicAndPlaysItBackToAnotherGraph) {
  TempDir dir("record_play_cli");
  const std::string bag = dir.file("nums.mcap");
  const std::string src_graph = dir.write("src.yaml", source_graph(151, 20));
  // --graph: the recorder takes the domain and the topics' QoS from the graph it records.
  BackgroundProcess recorder(vacgrasp_exe() + " record /nums -o " + bag + " --duration 8 --loopback --graph " + src_graph,
                             dir.file("record.log"));
  BackgroundProcess source(vacgrasp_exe() + " run " + src_graph + " --duration 6", dir.file("source.log"));
  EXPECT_EQ(source.wait(20), 0) << source.output();
  EXPECT_EQ(recorder.wait(20), 0) << recorder.output();
  const auto info = run_process(vacgrasp_exe() + " bag info " + bag);
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_NE(info.output.find("/nums"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("vg::PointCloud"), std::string::npos) << info.output;
  EXPECT_NE(info.output.find("graph.yaml"), std::string::npos) << "the recorded graph is attached: " << info.output;

  // Play it into a consumer graph on another domain; the sink logs each seq.
  const std::string sink_graph = dir.write(
      "sink.yaml", dds_header(152) +
                       "topics:\n  - {name: /nums, type: PointCloud, qos: {reliability: reliable, durability: transient_local, depth: 50}}\n"
                       "components:\n  - {id: sink, plugin: test_sink, params: {output_file: " + dir.file("seq") +
                       "}, inputs: {in: /nums}}\n");
  BackgroundProcess consumer(vacgrasp_exe() + " run " + sink_graph + " --max-samples 20 --duration 30",
                             dir.file("consumer.log"));
  // The consumer process may start slowly on a loaded machine: the player waits for its reader.
  const auto play = run_process(vacgrasp_exe() + " play " + bag + " --rate 4 --wait-for-readers 20 --loopback --graph " + sink_graph);
  EXPECT_EQ(play.exit_code, 0) << play.output;
  EXPECT_EQ(consumer.wait(30), 0) << consumer.output();
  const auto seqs = read_lines(dir.file("seq"));
  ASSERT_EQ(seqs.size(), 20u) << consumer.output() << play.output;
  for (int i = 0; i < 20; ++i) EXPECT_EQ(seqs[i], std::to_string(i));
}

TEST(RecordPlayCli, BadArgumentsAreExplainedAndNothingRuns) {
  const auto r = run_process(vacgrasp_exe() + " record -o x.mcap --domain 153 --loopback");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("give topic names or --all"), std::string::npos) << r.output;
  const auto bad = run_process(vacgrasp_exe() + " play a.mcap --rate fast");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.output.find("--rate: expected a number > 0, got 'fast'"), std::string::npos) << bad.output;
  const auto p = run_process(vacgrasp_exe() + " play /no/such/file.mcap --domain 153 --loopback");
  EXPECT_NE(p.exit_code, 0) << p.output;
  EXPECT_NE(p.output.find("/no/such/file.mcap"), std::string::npos) << p.output;
}

}  // namespace
