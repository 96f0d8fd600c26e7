#include <gtest/gtest.h>

#include <vacgrasp/runtime/graph.hpp>

using vacgrasp::ConfigError;
using vacgrasp::load_graph_text;

namespace {

std::string error_of(const std::string& yaml) {
  try {
    load_graph_text(yaml, "g.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(GraphFile, ParsesTopicsQosPortsAndDds) {
  const auto g = load_graph_text(
      "dds: {domain_id: 12, interfaces: [127.0.0.1]}\n"
      "topics:\n"
      "  - {name: /cloud, type: PointCloud, qos: {reliability: best_effort, depth: 3}}\n"
      "  - {name: /grasps, type: vg::GraspCommand, qos: {durability: transient_local, history: keep_all}}\n"
      "components:\n"
      "  - id: cam\n"
      "    plugin: file_sensor\n"
      "    params: {path: a.pcd}\n"
      "    outputs: {cloud: /cloud}\n"
      "  - id: rec\n"
      "    plugin: recorder\n"
      "    inputs: {topics: [/cloud, /grasps]}\n",
      "g.yaml");
  EXPECT_EQ(g.transport.domain_id, 12);
  EXPECT_EQ(g.transport.interfaces, std::vector<std::string>{"127.0.0.1"});
  ASSERT_EQ(g.topics.size(), 2u);
  EXPECT_EQ(g.topics[0].type_name, "vg::PointCloud");
  EXPECT_FALSE(g.topics[0].qos.reliable);
  EXPECT_EQ(g.topics[0].qos.depth, 3);
  EXPECT_TRUE(g.topics[1].qos.transient_local);
  EXPECT_TRUE(g.topics[1].qos.keep_all);
  ASSERT_EQ(g.components.size(), 2u);
  EXPECT_EQ(g.components[0].outputs[0].port, "cloud");
  EXPECT_EQ(g.components[1].inputs[0].topics, (std::vector<std::string>{"/cloud", "/grasps"}));
  EXPECT_EQ(g.components[0].params.require_string("path"), "a.pcd");
}

TEST(GraphFile, DuplicateComponentIdIsLocated) {
  EXPECT_EQ(error_of("components:\n  - {id: a, plugin: x}\n  - {id: a, plugin: y}\n"),
            "g.yaml:3:10: duplicate component id 'a'");
}

// Issue 14: yaml-cpp keeps both copies of a key and a lookup takes one
// silently; the graph loader refuses it (the check every YAML loader uses).
TEST(GraphFile, DuplicateKeyIsRefusedWithItsLine) {
  const auto e = error_of("components:\n  - id: a\n    plugin: x\n    params: {rate_hz: 5, rate_hz: 50}\n");
  EXPECT_NE(e.find("g.yaml:4:26"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate key 'rate_hz'"), std::string::npos) << e;
}

TEST(GraphFile, UnknownFieldListsTheKnownOnes) {
  const auto e = error_of("components:\n  - {id: a, plugin: x, parmas: {}}\n");
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown field 'parmas'"), std::string::npos) << e;
  EXPECT_NE(e.find("params"), std::string::npos) << e;
}

TEST(GraphFile, UnknownTopicTypeListsKnownTypes) {
  const auto e = error_of("topics:\n  - {name: /a, type: Cloud}\ncomponents:\n  - {id: a, plugin: x}\n");
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown type 'Cloud'"), std::string::npos) << e;
  EXPECT_NE(e.find("vg::PointCloud"), std::string::npos) << e;
}

TEST(GraphFile, BadQosValueNamesTheChoices) {
  const auto e = error_of("topics:\n  - {name: /a, qos: {reliability: sometimes}}\ncomponents:\n  - {id: a, plugin: x}\n");
  EXPECT_NE(e.find("reliability: expected one of reliable, best_effort, got 'sometimes'"), std::string::npos) << e;
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;
}

TEST(GraphFile, MissingPluginAndMissingComponentsAreReported) {
  EXPECT_NE(error_of("components:\n  - {id: a}\n").find("component 'a': missing 'plugin'"), std::string::npos);
  EXPECT_NE(error_of("topics: []\n").find("components: expected a non-empty list"), std::string::npos);
}

TEST(GraphFile, EveryProblemIsReportedInOneGo) {
  const auto e = error_of(
      "dds: {domain_id: 999}\n"
      "components:\n"
      "  - {id: a, plugin: x}\n"
      "  - {id: a, plugin: x}\n");
  EXPECT_NE(e.find("domain_id: expected >= 0 and <= 232, got 999"), std::string::npos) << e;
  EXPECT_NE(e.find("duplicate component id 'a'"), std::string::npos) << e;
}

TEST(GraphFile, InvalidYamlNamesTheLine) {
  const auto e = error_of("components:\n  - {id: a, plugin: x\n");
  EXPECT_EQ(e.rfind("g.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("invalid YAML"), std::string::npos) << e;
}

TEST(GraphFile, ASingleProblemKeepsItsLocationAndKey) {
  try {
    load_graph_text("components:\n  - {id: a, plugin: x, colour: red}\n", "g.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.location(), "g.yaml:2:24");
    EXPECT_EQ(e.key(), "colour");
    EXPECT_NE(e.message().find("unknown field 'colour'"), std::string::npos) << e.message();
    EXPECT_EQ(std::string(e.what()), e.location() + ": " + e.message());
  }
}

// --- item 7: cycles, item 14: topic names and addresses, item 4: stop timeout ---

const char* kLoop =
    "components:\n"
    "  - {id: a, plugin: test_relay, inputs: {in: /x}, outputs: {out: /y}}\n"
    "  - {id: b, plugin: test_relay, inputs: {in: /y}, outputs: {out: /x}}\n";

TEST(GraphFile, ACycleThroughTwoComponentsIsRefusedNamingTheLoop) {
  const auto e = error_of(kLoop);
  EXPECT_NE(e.find("g.yaml:2:"), std::string::npos) << e;
  EXPECT_NE(e.find("the graph has a cycle 'a' -> /y -> 'b' -> /x -> 'a'"), std::string::npos) << e;
  EXPECT_NE(e.find("allow_cycle: true"), std::string::npos) << e;
}

TEST(GraphFile, AComponentFeedingItsOwnInputIsACycle) {
  const auto e = error_of("components:\n  - {id: echo, plugin: test_relay, inputs: {in: /x}, outputs: {out: /x}}\n");
  EXPECT_NE(e.find("cycle 'echo' -> /x -> 'echo'"), std::string::npos) << e;
}

TEST(GraphFile, AllowCycleOnOneComponentOfTheLoopAcceptsIt) {
  const auto g = load_graph_text(
      "components:\n"
      "  - {id: a, plugin: test_relay, inputs: {in: /x}, outputs: {out: /y}, allow_cycle: true}\n"
      "  - {id: b, plugin: test_relay, inputs: {in: /y}, outputs: {out: /x}}\n",
      "g.yaml");
  EXPECT_TRUE(g.components[0].allow_cycle);
  EXPECT_NE(error_of("components:\n  - {id: a, plugin: p, allow_cycle: maybe}\n").find("allow_cycle: expected true or false"),
            std::string::npos);
}

TEST(GraphFile, AChainWithAFanInIsNoCycle) {
  EXPECT_NO_THROW(load_graph_text(
      "components:\n"
      "  - {id: a, plugin: test_relay, inputs: {in: /x}, outputs: {out: /y}}\n"
      "  - {id: b, plugin: test_relay, inputs: {in: /x}, outputs: {out: /y}}\n"
      "  - {id: c, plugin: test_relay, inputs: {in: /y}, outputs: {out: /z}}\n",
      "g.yaml"));
}

TEST(GraphFile, TopicNamesThatAreNumbersOrHoldSpacesAreRefusedWhereTheyAppear) {
  const auto number = error_of("topics:\n  - {name: 42, type: PointCloud}\ncomponents:\n  - {id: a, plugin: p}\n");
  EXPECT_NE(number.find("g.yaml:2:12: topics[0].name: topic name '42' must start with"), std::string::npos) << number;
  const auto spaces = error_of("components:\n  - {id: a, plugin: p, outputs: {out: my cloud}}\n");
  EXPECT_NE(spaces.find("g.yaml:2:"), std::string::npos) << spaces;
  EXPECT_NE(spaces.find("outputs.out: topic name 'my cloud' contains white space"), std::string::npos) << spaces;
}

TEST(GraphFile, InterfacesAndPeersMustBeIPv4AddressesLocatedPerEntry) {
  const auto e = error_of(
      "dds: {interfaces: [127.0.0.1, 300.1.2.3, localhost, \"::1\"], initial_peers: [not.an.ip]}\n"
      "components:\n  - {id: a, plugin: p}\n");
  EXPECT_NE(e.find("g.yaml:1:31: dds.interfaces[1]: expected an IPv4 address (four numbers 0..255), got '300.1.2.3'"),
            std::string::npos) << e;
  EXPECT_NE(e.find("dds.interfaces[2]: expected an IPv4 address, got 'localhost' (host names are not resolved"),
            std::string::npos) << e;
  EXPECT_NE(e.find("dds.interfaces[3]: '::1' is an IPv6 address"), std::string::npos) << e;
  EXPECT_NE(e.find("dds.initial_peers[0]: expected an IPv4 address, got 'not.an.ip'"), std::string::npos) << e;
}

TEST(GraphFile, StopTimeoutIsReadAndBounded) {
  EXPECT_DOUBLE_EQ(load_graph_text("components:\n  - {id: a, plugin: p}\n", "g.yaml").stop_timeout_s, 5.0);
  EXPECT_DOUBLE_EQ(load_graph_text("stop_timeout_s: 2.5\ncomponents:\n  - {id: a, plugin: p}\n", "g.yaml").stop_timeout_s,
                   2.5);
  const auto e = error_of("stop_timeout_s: -1\ncomponents:\n  - {id: a, plugin: p}\n");
  EXPECT_NE(e.find("g.yaml:1:17: stop_timeout_s: expected > 0 and <= 3600 (seconds), got '-1'"), std::string::npos) << e;
}

}  // namespace
