// The graph file: the whole deployment as data (dora-rs style).
//
//   dds: {domain_id: 0, interfaces: [127.0.0.1], initial_peers: [127.0.0.1], shared_memory: true}
//   clock: system                          # or replay (the recording's time, from /clock), or {source: replay, topic: /t}
//   plugin_path: [./my_plugins]            # searched before VACGRASP_PLUGIN_PATH and the defaults
//   topics:
//     - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, durability: volatile, history: keep_last, depth: 2}}
//   components:
//     - id: camera
//       plugin: file_sensor
//       params: {path: data/scene.pcd, rate_hz: 1}
//       outputs: {cloud: /camera/cloud}
//
// See docs/graph.md for every field.
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/params.hpp>
#include <vacgrasp/runtime/clock.hpp>
#include <vacgrasp/runtime/transport.hpp>

namespace vacgrasp {

struct TopicConfig {
  std::string name;
  std::string type_name;  // "vg::PointCloud"; empty when the graph leaves it to the ports
  QosSpec qos;
  std::string location;   // file:line of the declaration
};

struct PortBinding {
  std::string port;
  std::vector<std::string> topics;  // one topic, or several for a recorder-style port
  std::string location;
};

struct ComponentConfig {
  std::string id;
  std::string plugin;
  Params params;
  std::vector<PortBinding> inputs;
  std::vector<PortBinding> outputs;
  std::string location;
};

struct Graph {
  std::string source;       // file path
  std::string yaml_text;    // the file as read, for recordings
  TransportConfig transport;
  ClockConfig clock;        // `clock: system | replay` (default system)
  std::vector<std::string> plugin_path;   // absolute
  std::vector<TopicConfig> topics;
  std::vector<ComponentConfig> components;

  const TopicConfig* find_topic(const std::string& name) const;
  const ComponentConfig* find_component(const std::string& id) const;
};

// Parses and checks the structure of a graph (fields, types, duplicates,
// QoS values). Throws ConfigError listing every problem found, each located.
Graph load_graph_file(const std::string& path);
Graph load_graph_text(const std::string& yaml_text, const std::string& source);

// Parses "reliable", "transient_local", ... from a QoS map; used by the graph
// and by the tools (`topic echo --qos`).
QosSpec parse_qos(const Params& qos_map);

}  // namespace vacgrasp
