#include <csignal>
#include <iostream>
#include <sstream>

#include <vacgrasp/runtime/runtime.hpp>

#include "commands.hpp"

namespace vacgrasp {
namespace cli {
namespace {

std::atomic<bool> g_interrupted{false};  // written by the signal handler only

extern "C" void on_signal(int) { g_interrupted.store(true); }

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, sep)) {
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

const char* kRunUsage =
    "usage: vacgrasp run GRAPH.yaml [--only ID[,ID...]] [--duration S] [--max-samples N]\n"
    "                    [--domain D] [--middleware fastdds|cyclonedds] [--set ID.PARAM=VALUE]...\n"
    "  --only         run only these components (the rest of the graph runs elsewhere)\n"
    "  --duration     stop after S seconds\n"
    "  --max-samples  stop after N samples reached the sink components (those with no outputs)\n"
    "  --domain       DDS domain id (overrides dds.domain_id)\n"
    "  --middleware   DDS implementation (overrides dds.middleware)\n"
    "  --set          override a component parameter, e.g. --set camera.rate_hz=5\n";

}  // namespace

int run_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string graph_path;
  RuntimeOptions options;
  RunLimits limits;
  std::string middleware;  // empty: the graph's
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) throw std::invalid_argument(std::string(flag) + " needs a value");
      return args[++i];
    };
    if (a == "--help" || a == "-h") {
      out << kRunUsage;
      return 0;
    } else if (a == "--only") {
      for (const auto& id : split(value("--only"), ',')) options.only.push_back(id);
    } else if (a == "--duration") {
      limits.duration_s = std::stod(value("--duration"));
    } else if (a == "--max-samples") {
      limits.max_samples = std::stoull(value("--max-samples"));
    } else if (a == "--domain") {
      options.domain_id = std::stoi(value("--domain"));
    } else if (a == "--middleware") {
      middleware = value("--middleware");
    } else if (a == "--set") {
      const std::string kv = value("--set");
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw std::invalid_argument("--set expects ID.PARAM=VALUE, got '" + kv + "'");
      options.param_overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    } else if (!a.empty() && a[0] == '-') {
      err << "vacgrasp run: unknown option '" << a << "'\n" << kRunUsage;
      return 2;
    } else if (graph_path.empty()) {
      graph_path = a;
    } else {
      err << "vacgrasp run: one graph file only (got '" << graph_path << "' and '" << a << "')\n";
      return 2;
    }
  }
  if (graph_path.empty()) {
    err << kRunUsage;
    return 2;
  }
  std::unique_ptr<Runtime> runtime;
  try {
    Graph graph = load_graph_file(graph_path);
    if (!middleware.empty()) graph.transport.middleware = middleware;  // checked by make_transport at start
    runtime = std::make_unique<Runtime>(std::move(graph), options);
  } catch (const ConfigError& e) {
    err << "vacgrasp run: the graph has errors; nothing was started:\n" << e.what() << "\n";
    return 3;
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  runtime->start();
  const std::string why = runtime->run(limits, g_interrupted);
  err << "vacgrasp run: stopping: " << why << "\n";
  for (const auto& s : runtime->stats()) {
    err << "  " << s.id << ": " << s.delivered << " samples in, " << s.dropped << " dropped, " << s.errors
        << " errors\n";
  }
  runtime->stop();
  return 0;
}

}  // namespace cli
}  // namespace vacgrasp
