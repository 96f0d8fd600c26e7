// Per-port input queues (`inputs: {in: {topic: T, queue: {depth: N, policy: latest|all}}}`):
// parsed and checked by the graph loader, applied by the real runtime over
// Fast DDS on a private loopback domain per test.
#include <gtest/gtest.h>

#include <vacgrasp/runtime/runtime.hpp>

#include "graph_error.hpp"
#include "test_support.hpp"

using vacgrasp::ConfigError;
using vacgrasp::InputQueue;
using vacgrasp::Runtime;
using vacgrasp::RuntimeOptions;
using vacgrasp::load_graph_text;
using namespace vacgrasp::testing;

namespace {

TEST(InputQueue, LongFormBindingCarriesTopicAndQueue) {
  const auto g = load_graph_text(
      "components:\n"
      "  - id: s\n"
      "    plugin: test_sink\n"
      "    inputs:\n"
      "      in: {topic: /a, queue: {depth: 3, policy: latest}}\n"
      "      all: {topic: [/b, /c], queue: {policy: all}}\n"
      "      short: /d\n"
      "      only_depth: {topic: /e, queue: {depth: 2}}\n",
      "g.yaml");
  const auto& in = g.components.at(0).inputs;
  ASSERT_EQ(in.size(), 4u);
  EXPECT_EQ(in[0].topics, std::vector<std::string>{"/a"});
  EXPECT_EQ(in[0].queue.policy, InputQueue::Policy::latest);
  EXPECT_EQ(in[0].queue.depth, 3u);
  EXPECT_EQ(in[0].queue.text(), "latest depth 3");
  EXPECT_EQ(in[1].topics, (std::vector<std::string>{"/b", "/c"}));
  EXPECT_EQ(in[1].queue.policy, InputQueue::Policy::all);
  EXPECT_EQ(in[2].queue.policy, InputQueue::Policy::topic_qos);  // absent: today's behaviour
  EXPECT_EQ(in[2].queue.text(), "");
  EXPECT_EQ(in[3].queue.policy, InputQueue::Policy::latest);  // depth alone means latest
  EXPECT_EQ(in[3].queue.depth, 2u);
}

TEST(InputQueue, BadValuesAreLocatedAndNamed) {
  const std::string head = "components:\n  - id: s\n    plugin: test_sink\n    inputs:\n";
  EXPECT_NE(graph_error(head + "      in: {topic: /a, queue: {depth: 0}}\n")
                .find("g.yaml:5:38: component 's' inputs.in queue: depth: expected >= 1 and <= 100000, got 0"),
            std::string::npos)
      << graph_error(head + "      in: {topic: /a, queue: {depth: 0}}\n");
  EXPECT_NE(graph_error(head + "      in: {topic: /a, queue: {policy: newest}}\n")
                .find("policy: expected one of latest, all, got 'newest'"),
            std::string::npos);
  EXPECT_NE(graph_error(head + "      in: {topic: /a, queue: {policy: all, depth: 4}}\n")
                .find("depth: applies to policy latest only"),
            std::string::npos);
  EXPECT_NE(graph_error(head + "      in: {topic: /a, queue: {size: 4}}\n").find("unknown queue field"),
            std::string::npos);
  EXPECT_NE(graph_error(head + "      in: {queue: {depth: 1}}\n").find("g.yaml:5:11: component 's' inputs.in: missing 'topic'"),
            std::string::npos)
      << graph_error(head + "      in: {queue: {depth: 1}}\n");
  const std::string out = "components:\n  - id: s\n    plugin: test_source\n    outputs:\n"
                          "      out: {topic: /a, queue: {depth: 1}}\n";
  EXPECT_NE(graph_error(out).find("outputs.out: unknown field 'queue'"), std::string::npos) << graph_error(out);
}

// test_source (30 clouds at 100 Hz) -> /raw -> a sink that takes 30 ms over each.
std::string slow_sink_graph(int domain, const std::string& seq_file, const std::string& queue) {
  return dds_header(domain) +
         "health: {enabled: false}\n"
         "topics:\n"
         "  - {name: /raw, type: PointCloud, qos: {reliability: reliable, depth: 10}}\n"
         "components:\n"
         "  - {id: src, plugin: test_source, params: {count: 30, rate_hz: 100}, outputs: {out: /raw}}\n"
         "  - {id: sink, plugin: test_sink, params: {output_file: " + seq_file + ", delay_s: 0.03},"
         " inputs: {in: {topic: /raw, queue: " + queue + "}}}\n";
}

// Runs until the sink has taken or dropped all 30 samples; returns its stats.
vacgrasp::ComponentStats run_until_accounted(Runtime& rt) {
  rt.start();
  vacgrasp::ComponentStats sink;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (std::chrono::steady_clock::now() < until) {
    for (const auto& s : rt.stats()) {
      if (s.id == "sink") sink = s;
    }
    if (sink.delivered + sink.dropped >= 30) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Let the last callback finish writing before the file is read.
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  rt.stop();
  return sink;
}

TEST(InputQueue, LatestDepthOneDropsAndCountsWhatASlowSinkCannotTake) {
  TempDir dir("queue_latest");
  const std::string seq = dir.file("seq");
  Runtime rt(load_graph_text(slow_sink_graph(50, seq, "{depth: 1, policy: latest}"), "g.yaml"), RuntimeOptions{});
  const auto sink = run_until_accounted(rt);
  EXPECT_EQ(sink.delivered + sink.dropped, 30u);
  EXPECT_GT(sink.dropped, 0u);
  const auto lines = read_lines(seq);
  EXPECT_EQ(lines.size(), sink.delivered);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines.back(), "29");  // the newest sample is never the one dropped
}

TEST(InputQueue, AllNeverDropsAndDeliversEverySampleInOrder) {
  TempDir dir("queue_all");
  const std::string seq = dir.file("seq");
  Runtime rt(load_graph_text(slow_sink_graph(51, seq, "{policy: all}"), "g.yaml"), RuntimeOptions{});
  const auto sink = run_until_accounted(rt);
  EXPECT_EQ(sink.dropped, 0u);
  EXPECT_EQ(sink.delivered, 30u);
  const auto lines = read_lines(seq);
  ASSERT_EQ(lines.size(), 30u);
  for (std::size_t i = 0; i < lines.size(); ++i) EXPECT_EQ(lines[i], std::to_string(i));
}

TEST(InputQueue, GraphCommandShowsTheQueue) {
  TempDir dir("queue_cli");
  const std::string graph = dir.write("g.yaml", slow_sink_graph(52, dir.file("seq"), "{depth: 1, policy: latest}"));
  const auto r = run_process(vacgrasp_exe() + " graph " + graph);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("<- in: /raw  vg::PointCloud  queue latest depth 1"), std::string::npos) << r.output;
}

}  // namespace
