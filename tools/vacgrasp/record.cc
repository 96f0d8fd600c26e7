// vacgrasp record / vacgrasp play: one-node graphs around the recorder and
// player components, so the command line and a graph behave the same.
#include <csignal>
#include <iostream>
#include <sstream>

#include <vacgrasp/mcap/cli.hpp>
#include <vacgrasp/runtime/runtime.hpp>

#include "commands.hpp"

namespace vacgrasp {
namespace cli {
namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_record_signal(int) { g_interrupted.store(true); }

// YAML scalar quoting for values that come from the command line.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

struct Common {
  std::string dds = "{domain_id: 0}";
  std::string topics_yaml;  // the `topics:` of a --graph, for QoS and types
  std::string graph_path;   // --graph, stored with a recording
  std::optional<int> domain;
  std::string middleware;  // empty: fastdds, or the --graph's
  bool loopback = false;
  double duration_s = 0;
};

// Parses the options both verbs share; returns false when `a` is not one.
bool common_option(const std::vector<std::string>& args, std::size_t& i, Common& c) {
  const std::string& a = args[i];
  auto value = [&]() -> std::string {
    if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
    return args[++i];
  };
  if (a == "--domain") c.domain = std::stoi(value());
  else if (a == "--middleware") c.middleware = value();
  else if (a == "--loopback") c.loopback = true;
  else if (a == "--duration") c.duration_s = std::stod(value());
  else if (a == "--graph") {
    c.graph_path = value();
    const Graph g = load_graph_file(c.graph_path);
    c.domain = c.domain ? c.domain : std::optional<int>(g.transport.domain_id);
    if (c.middleware.empty()) c.middleware = g.transport.middleware;
    std::ostringstream t;
    for (const auto& topic : g.topics) {
      t << "  - {name: " << quoted(topic.name);
      if (!topic.type_name.empty()) t << ", type: " << topic.type_name;
      t << ", qos: {reliability: " << (topic.qos.reliable ? "reliable" : "best_effort")
        << ", durability: " << (topic.qos.transient_local ? "transient_local" : "volatile")
        << ", history: " << (topic.qos.keep_all ? "keep_all" : "keep_last") << ", depth: " << topic.qos.depth
        << "}}\n";
    }
    c.topics_yaml = t.str();
  } else return false;
  return true;
}

std::string dds_yaml(const Common& c) {
  std::string s = "dds: {domain_id: " + std::to_string(c.domain.value_or(0));
  if (!c.middleware.empty()) s += ", middleware: " + quoted(c.middleware);  // the graph loader checks the name
  if (c.loopback) s += ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]";
  return s + "}\n" + (c.topics_yaml.empty() ? "" : "topics:\n" + c.topics_yaml);
}

int run_one_node(const std::string& yaml, const Common& c, const std::string& verb, std::ostream& err) {
  std::unique_ptr<Runtime> runtime;
  try {
    runtime = std::make_unique<Runtime>(load_graph_text(yaml, "vacgrasp " + verb), RuntimeOptions{});
  } catch (const ConfigError& e) {
    err << "vacgrasp " << verb << ": " << e.what() << "\n";
    return 3;
  }
  std::signal(SIGINT, on_record_signal);
  std::signal(SIGTERM, on_record_signal);
  runtime->start();
  RunLimits limits;
  limits.duration_s = c.duration_s;
  const std::string why = runtime->run(limits, g_interrupted);
  err << "vacgrasp " << verb << ": stopping: " << why << "\n";
  runtime->stop();  // the recorder closes its file (summary, footer) here
  return 0;
}

const char* kCommonUsage =
    "         [--duration S] [--domain D] [--loopback] [--middleware fastdds|cyclonedds]\n"
    "         [--graph G.yaml (DDS settings and topic QoS of a graph)]\n";

// Splits the options this file handles (DDS, duration) from the component's,
// which vacgrasp::mcap turns into the recorder's or player's parameters.
std::vector<std::string> take_common(const std::vector<std::string>& args, Common& c) {
  std::vector<std::string> rest;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (!common_option(args, i, c)) rest.push_back(args[i]);
  }
  return rest;
}

bool wants_help(const std::vector<std::string>& args) {
  for (const auto& a : args) {
    if (a == "--help" || a == "-h") return true;
  }
  return false;
}

int run_component_verb(const std::vector<std::string>& args, std::ostream& out, std::ostream& err,
                       const std::string& verb, const std::string& plugin,
                       std::string (*params_from_args)(const std::vector<std::string>&), const std::string& usage) {
  if (wants_help(args)) {
    out << usage << kCommonUsage;
    return 0;
  }
  Common c;
  std::vector<std::string> rest = take_common(args, c);
  if (verb == "record" && !c.graph_path.empty()) {  // the deployment the recording came from
    rest.push_back("--attach");
    rest.push_back(c.graph_path);
  }
  std::string params;
  try {
    params = params_from_args(rest);
  } catch (const std::exception& e) {
    err << "vacgrasp " << verb << ": " << e.what() << "\n" << usage << kCommonUsage;
    return 2;
  }
  const std::string yaml = dds_yaml(c) + "components:\n  - id: " + verb + "\n    plugin: " + plugin +
                           "\n    params: " + params + "\n";
  return run_one_node(yaml, c, verb, err);
}

}  // namespace

int record_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return run_component_verb(args, out, err, "record", "recorder", mcap::record_params_from_args, mcap::record_usage());
}

int play_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  return run_component_verb(args, out, err, "play", "player", mcap::play_params_from_args, mcap::play_usage());
}

}  // namespace cli
}  // namespace vacgrasp
