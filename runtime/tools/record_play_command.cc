// vacgrasp record / vacgrasp play: one-node graphs around the recorder and
// player components, so the command line and a graph behave the same.
#include <csignal>
#include <iostream>
#include <sstream>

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

std::string list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + quoted(items[i]);
  return out + "]";
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

struct Common {
  std::string dds = "{domain_id: 0}";
  std::string topics_yaml;  // the `topics:` of a --graph, for QoS and types
  std::string graph_path;   // --graph, stored with a recording
  std::optional<int> domain;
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
  else if (a == "--loopback") c.loopback = true;
  else if (a == "--duration") c.duration_s = std::stod(value());
  else if (a == "--graph") {
    c.graph_path = value();
    const Graph g = load_graph_file(c.graph_path);
    c.domain = c.domain ? c.domain : std::optional<int>(g.transport.domain_id);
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

const char* kRecordUsage =
    "usage: vacgrasp record [TOPIC...] [--all] [--exclude REGEX] -o FILE.mcap\n"
    "         [--compression none|zstd|lz4] [--split-size MB] [--split-duration S]\n"
    "         [--snapshot S] [--attach FILE]... [--duration S]\n"
    "         [--domain D] [--loopback] [--graph G.yaml (DDS settings and topic QoS of a graph)]\n"
    "  Ctrl-C stops and closes the file. Per-topic counts are shown live and at the end.\n";

const char* kPlayUsage =
    "usage: vacgrasp play FILE.mcap [FILE...] [--rate R] [--loop] [--topics A,B] [--start-offset S]\n"
    "         [--remap FROM:=TO]... [--as-fast-as-possible] [--lockstep REPLY_TOPIC]\n"
    "         [--domain D] [--loopback] [--graph G.yaml]\n";

}  // namespace

int record_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Common c;
  std::vector<std::string> topics, attachments;
  std::ostringstream params;
  std::string output;
  bool all = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      out << kRecordUsage;
      return 0;
    }
    if (common_option(args, i, c)) continue;
    if (a == "-o" || a == "--output") output = value();
    else if (a == "--all") all = true;
    else if (a == "--exclude") params << ", exclude: " << quoted(value());
    else if (a == "--compression") params << ", compression: " << quoted(value());
    else if (a == "--split-size") params << ", split_size_mb: " << std::stod(value());
    else if (a == "--split-duration") params << ", split_duration_s: " << std::stod(value());
    else if (a == "--snapshot") params << ", snapshot_s: " << std::stod(value());
    else if (a == "--attach") attachments.push_back(value());
    else if (!a.empty() && a[0] == '-') {
      err << "vacgrasp record: unknown option '" << a << "'\n" << kRecordUsage;
      return 2;
    } else topics.push_back(a);
  }
  if (!c.graph_path.empty()) attachments.push_back(c.graph_path);  // the deployment the recording came from
  if (output.empty() || (topics.empty() && !all)) {
    err << "vacgrasp record: give -o FILE.mcap and topics (or --all)\n" << kRecordUsage;
    return 2;
  }
  std::string yaml = dds_yaml(c) + "components:\n  - id: recorder\n    plugin: recorder\n    params: {output: " +
                     quoted(output) + ", all: " + (all ? "true" : "false") +
                     (topics.empty() ? "" : ", topics: " + list(topics)) +
                     (attachments.empty() ? "" : ", attachments: " + list(attachments)) + params.str() + "}\n";
  return run_one_node(yaml, c, "record", err);
}

int play_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  Common c;
  std::vector<std::string> files, remaps;
  std::ostringstream params;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(a + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      out << kPlayUsage;
      return 0;
    }
    if (common_option(args, i, c)) continue;
    if (a == "--rate") params << ", rate: " << std::stod(value());
    else if (a == "--loop") params << ", loop: true";
    else if (a == "--topics") params << ", topics: " << list(split_commas(value()));
    else if (a == "--start-offset") params << ", start_offset_s: " << std::stod(value());
    else if (a == "--remap") remaps.push_back(value());
    else if (a == "--as-fast-as-possible") params << ", as_fast_as_possible: true";
    else if (a == "--lockstep") params << ", lockstep_reply_topic: " << quoted(value());
    else if (!a.empty() && a[0] == '-') {
      err << "vacgrasp play: unknown option '" << a << "'\n" << kPlayUsage;
      return 2;
    } else files.push_back(a);
  }
  if (files.empty()) {
    err << kPlayUsage;
    return 2;
  }
  std::string yaml = dds_yaml(c) + "components:\n  - id: player\n    plugin: player\n    params: {files: " +
                     list(files) + (remaps.empty() ? "" : ", remap: " + list(remaps)) + params.str() + "}\n";
  return run_one_node(yaml, c, "play", err);
}

}  // namespace cli
}  // namespace vacgrasp
