// What `vacgrasp record` and `vacgrasp play` share: each runs a one-node graph
// around the recorder or player component, built as data (a Graph with the
// component's parameters as a YAML node), so the command line and a graph
// file behave the same.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include <CLI/CLI.hpp>

#include <vacgrasp/runtime/graph.hpp>

namespace vacgrasp::cli {

// The DDS options of both verbs.
struct DdsOptions {
  std::string graph_path;  // --graph: its DDS settings and topic QoS; recorded with a recording
  int domain = 0;
  std::string middleware;  // empty: the --graph's, else fastdds
  bool loopback = false;
  double duration_s = 0;
  // Set (play --clock): the one-node graph runs under `clock: replay` on this
  // topic, so the player's samples carry the recording's time.
  std::string replay_clock_topic;
};
void add_dds_options(CLI::App& app, DdsOptions& o);

// The recorder's / player's parameters from the verb's arguments (DDS options
// accepted and ignored). Throw UsageError naming the option:
// "record: give topic names or --all", "--rate: expected a number > 0, got 'fast'".
YAML::Node record_params_from_args(const std::vector<std::string>& args);
YAML::Node play_params_from_args(const std::vector<std::string>& args);

// A parameter node as one line of YAML flow text (tests write it into graph files).
std::string to_flow_yaml(const YAML::Node& node);

// Runs `plugin` as component `verb` with `params` on the DDS settings of `dds`
// until it stops, SIGINT/SIGTERM or --duration. 3: the graph has errors.
int run_one_node(const std::string& verb, const std::string& plugin, const YAML::Node& params, const CLI::App& app,
                 const DdsOptions& dds, std::ostream& err);

}  // namespace vacgrasp::cli
