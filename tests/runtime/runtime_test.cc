// The runtime in one process, over real Fast DDS participants on a private
// loopback domain per test.
#include <gtest/gtest.h>

#include <vacgrasp/runtime/runtime.hpp>

#include "test_support.hpp"

using vacgrasp::ConfigError;
using vacgrasp::Runtime;
using vacgrasp::RuntimeOptions;
using vacgrasp::load_graph_text;
using namespace vacgrasp::testing;

namespace {

std::string construct_error(const std::string& yaml) {
  try {
    Runtime rt(load_graph_text(yaml, "g.yaml"), RuntimeOptions{});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Runtime, UnknownPluginListsTheKnownOnes) {
  const auto e = construct_error(dds_header(101) + "components:\n  - {id: cam, plugin: no_such_sensor}\n");
  EXPECT_NE(e.find("g.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown plugin 'no_such_sensor'"), std::string::npos) << e;
  EXPECT_NE(e.find("test_source"), std::string::npos) << e;  // a known one is listed
}

TEST(Runtime, PluginBuiltForAnotherAbiIsRefused) {
  const auto e = construct_error(dds_header(101) + "components:\n  - {id: old, plugin: test_bad_abi}\n");
  EXPECT_NE(e.find("component ABI version 42"), std::string::npos) << e;
  EXPECT_NE(e.find("rebuild the plugin"), std::string::npos) << e;
}

TEST(Runtime, UnknownParameterIsLocatedAndStopsTheGraph) {
  const auto e = construct_error(dds_header(101) +
                                 "components:\n"
                                 "  - id: src\n"
                                 "    plugin: test_source\n"
                                 "    params: {count: 3, cuont: 4}\n"
                                 "    outputs: {out: /a}\n");
  EXPECT_NE(e.find("g.yaml:6:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown parameter 'cuont' for plugin test_source"), std::string::npos) << e;
}

TEST(Runtime, WrongParameterTypeAndRangeAreReported) {
  const auto e = construct_error(dds_header(101) +
                                 "components:\n"
                                 "  - id: src\n"
                                 "    plugin: test_source\n"
                                 "    params: {count: many}\n"
                                 "    outputs: {out: /a}\n"
                                 "  - id: src2\n"
                                 "    plugin: test_source\n"
                                 "    params: {rate_hz: -5}\n"
                                 "    outputs: {out: /b}\n");
  EXPECT_NE(e.find("component 'src': count: expected an integer, got 'many'"), std::string::npos) << e;
  EXPECT_NE(e.find("component 'src2': rate_hz: expected > 0, got -5"), std::string::npos) << e;
}

TEST(Runtime, MissingRequiredParameterIsReported) {
  const auto e = construct_error(dds_header(101) + "components:\n  - {id: sink, plugin: test_sink, inputs: {in: /a}}\n");
  EXPECT_NE(e.find("component 'sink': missing required parameter 'output_file'"), std::string::npos) << e;
}

TEST(Runtime, PortBoundToTopicOfAnotherTypeIsRefused) {
  const auto e = construct_error(dds_header(101) +
                                 "topics:\n  - {name: /grasps, type: GraspCommand}\n"
                                 "components:\n"
                                 "  - {id: src, plugin: test_source, outputs: {out: /grasps}}\n");
  EXPECT_NE(e.find("output port 'out' carries vg::PointCloud but topic '/grasps' is vg::GraspCommand"),
            std::string::npos)
      << e;
  EXPECT_NE(e.find("g.yaml:6:"), std::string::npos) << e;
}

TEST(Runtime, BindingToAPortTheComponentLacksListsItsPorts) {
  const auto e = construct_error(dds_header(101) +
                                 "components:\n"
                                 "  - {id: src, plugin: test_source, outputs: {cloud: /a}}\n");
  EXPECT_NE(e.find("component 'src' (plugin test_source) has no output port 'cloud' (its outputs: out)"),
            std::string::npos)
      << e;
}

TEST(Runtime, UnboundInputIsReported) {
  TempDir dir("unbound");
  const auto e = construct_error(dds_header(101) + "components:\n  - {id: sink, plugin: test_sink, params: {output_file: " +
                                 dir.file("x") + "}}\n");
  EXPECT_NE(e.find("input port 'in' is not bound"), std::string::npos) << e;
}

TEST(Runtime, ConstructorExceptionIsReportedWithComponentAndPlugin) {
  const auto e = construct_error(dds_header(101) +
                                 "components:\n"
                                 "  - {id: r, plugin: test_relay, params: {fail_in_constructor: true}, inputs: {in: /a}, outputs: {out: /b}}\n");
  EXPECT_NE(e.find("component 'r' (plugin test_relay) failed to construct: asked to fail in the constructor"),
            std::string::npos)
      << e;
}

TEST(Runtime, LifecycleRunsConstructStartStopDestroyInOrder) {
  TempDir dir("lifecycle");
  const std::string log = dir.file("events");
  {
    Runtime rt(load_graph_text(dds_header(102) +
                                   "components:\n"
                                   "  - {id: src, plugin: test_source, params: {count: 3}, outputs: {out: /a}}\n"
                                   "  - {id: r, plugin: test_relay, params: {lifecycle_log: " + log +
                                   "}, inputs: {in: /a}, outputs: {out: /b}}\n"
                                   "  - {id: sink, plugin: test_sink, params: {output_file: " + dir.file("seq") +
                                   "}, inputs: {in: /b}}\n",
                               "g.yaml"),
               RuntimeOptions{});
    rt.start();
    std::atomic<bool> interrupted{false};
    vacgrasp::RunLimits limits;
    limits.max_samples = 3;
    limits.duration_s = 20;
    const std::string why = rt.run(limits, interrupted);
    EXPECT_NE(why.find("received 3 samples"), std::string::npos) << why;
    rt.stop();
  }
  EXPECT_EQ(read_lines(log), (std::vector<std::string>{"construct", "start", "message", "stop", "destroy"}));
  EXPECT_EQ(read_lines(dir.file("seq")), (std::vector<std::string>{"0", "1", "2"}));
}

TEST(Runtime, ThrowingComponentIsContainedAndTheGraphKeepsRunning) {
  TempDir dir("throwing");
  std::ostringstream log;
  RuntimeOptions options;
  options.log = &log;
  Runtime rt(load_graph_text(dds_header(103) +
                                 "components:\n"
                                 "  - {id: src, plugin: test_source, params: {count: 6}, outputs: {out: /a}}\n"
                                 "  - {id: r, plugin: test_relay, params: {throw_every: 2}, inputs: {in: /a}, outputs: {out: /b}}\n"
                                 "  - {id: sink, plugin: test_sink, params: {output_file: " + dir.file("seq") +
                                 "}, inputs: {in: /b}}\n",
                             "g.yaml"),
             options);
  rt.start();
  std::atomic<bool> interrupted{false};
  vacgrasp::RunLimits limits;
  limits.max_samples = 3;  // seq 1, 3, 5 pass; 0, 2, 4 throw
  limits.duration_s = 20;
  rt.run(limits, interrupted);
  const auto stats = rt.stats();
  rt.stop();
  EXPECT_EQ(read_lines(dir.file("seq")), (std::vector<std::string>{"1", "3", "5"}));
  const auto relay = std::find_if(stats.begin(), stats.end(), [](const auto& s) { return s.id == "r"; });
  ASSERT_NE(relay, stats.end());
  EXPECT_EQ(relay->errors, 3u);
  EXPECT_NE(log.str().find("component 'r' threw on input 'in' (topic /a): relay refuses seq 0"), std::string::npos)
      << log.str();
}

TEST(Runtime, OnlyRunsTheNamedComponentsButChecksTheirPlugins) {
  const auto e = [] {
    RuntimeOptions o;
    o.only = {"nobody"};
    try {
      Runtime rt(load_graph_text(dds_header(104) + "components:\n  - {id: src, plugin: test_source, outputs: {out: /a}}\n",
                                 "g.yaml"),
                 o);
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  }();
  EXPECT_NE(e.find("--only: no component 'nobody' in the graph (components: src)"), std::string::npos) << e;
}

}  // namespace
