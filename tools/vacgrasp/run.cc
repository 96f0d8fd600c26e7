#include <csignal>
#include <iostream>
#include <sstream>

#include <vacgrasp/runtime/runtime.hpp>

#include "cli_support.hpp"
#include "commands.hpp"

namespace vacgrasp {
namespace cli {
namespace {

std::atomic<bool> g_interrupted{false};  // written by the signal handler only

extern "C" void on_signal(int) { g_interrupted.store(true); }

}  // namespace

int run_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string graph_path;
  RuntimeOptions options;
  RunLimits limits;
  std::string middleware;  // empty: the graph's
  std::vector<std::string> only, sets;
  int domain = 0;
  CLI::App app("runs a graph (or part of it: --only) until stopped (Ctrl-C), --duration or --max-samples",
               "vacgrasp run");
  app.add_option("GRAPH", graph_path, "the graph file (YAML)");
  app.add_option("--only", only, "run only these components, ID[,ID...] (the rest of the graph runs elsewhere)")
      ->allow_extra_args(false)->type_name("ID[,ID...]");
  app.add_option("--duration", limits.duration_s, "stop after S seconds")->check(number_at_least(0))->type_name("S");
  app.add_option("--max-samples", limits.max_samples,
                 "stop after N samples reached the sink components (those with no outputs)")
      ->check(number_at_least(0))->type_name("N");
  app.add_option("--domain", domain, "DDS domain id (overrides dds.domain_id)")->check(CLI::Range(0, 232))->type_name("D");
  app.add_option("--middleware", middleware,
                 "DDS implementation (overrides dds.middleware); inproc: this process only, no network")
      ->type_name("fastdds|cyclonedds|inproc");
  std::string clock;
  app.add_option("--clock", clock,
                 "the graph's clock (overrides clock:): replay follows the recording's time on the clock topic")
      ->type_name("system|replay");
  app.add_option("--set", sets, "override a component parameter, e.g. --set camera.rate_hz=5")
      ->allow_extra_args(false)->type_name("ID.PARAM=VALUE");
  try {
    if (!parse_args(app, args, out)) return 0;
    for (const auto& kv : sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos) throw UsageError("--set expects ID.PARAM=VALUE, got '" + kv + "'");
      options.param_overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
    }
    if (!clock.empty()) {
      options.clock = parse_clock_source(clock);
      if (!options.clock) throw UsageError("--clock: expected system or replay, got '" + clock + "'");
    }
  } catch (const UsageError& e) {
    return usage_error(err, "run", e.what());
  }
  if (graph_path.empty()) {
    err << app.help();
    return 2;
  }
  options.only = split_commas(only);
  if (app.count("--domain")) options.domain_id = domain;
  std::unique_ptr<Runtime> runtime;
  try {
    Graph graph = load_graph_file(graph_path);
    if (!middleware.empty()) graph.transport.middleware = middleware;  // checked by make_transport at start
    if (graph.transport.middleware == "inproc" && !options.only.empty()) {
      err << "vacgrasp run: --only with middleware inproc: the components left out could never reach this process"
             " (an inproc graph lives in one process); run the whole graph, or use middleware fastdds or cyclonedds\n";
      return 2;
    }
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
