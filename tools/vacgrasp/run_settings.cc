#include "run_settings.hpp"

#include <algorithm>
#include <iostream>

#include "cli_support.hpp"

namespace vacgrasp::cli {

void add_run_options(CLI::App& app, RunSettings& s) {
  app.add_option("--only", s.only, "run only these components, ID[,ID...] (the rest of the graph runs elsewhere)")
      ->allow_extra_args(false)->type_name("ID[,ID...]");
  app.add_option("--duration", s.limits.duration_s, "stop after S seconds")->check(number_at_least(0))->type_name("S");
  app.add_option("--max-samples", s.limits.max_samples,
                 "stop after N samples reached the sink components (those with no outputs)")
      ->check(number_at_least(0))->type_name("N");
  app.add_option("--domain", s.domain, "DDS domain id (overrides dds.domain_id)")->check(CLI::Range(0, 232))->type_name("D");
  app.add_option("--middleware", s.middleware,
                 "DDS implementation (overrides dds.middleware); inproc: this process only, no network")
      ->type_name("fastdds|cyclonedds|inproc");
  app.add_option("--clock", s.clock,
                 "the graph's clock (overrides clock:): replay follows the recording's time on the clock topic")
      ->type_name("system|replay");
  app.add_option("--set", s.sets, "override a component parameter, e.g. --set camera.rate_hz=5")
      ->allow_extra_args(false)->type_name("ID.PARAM=VALUE");
  app.add_option("--stop-timeout", s.stop_timeout_s,
                 "give up stopping after S seconds (a component stuck in a callback), name it and exit with status 4 "
                 "(overrides stop_timeout_s; default 5)")
      ->check(number_at_least(0, true))->type_name("S");
  app.add_flag("--isolated-child", s.isolated_child)->group("");  // internal: see Supervisor
}

Placement place_components(const Graph& graph, const RunSettings& s) {
  Placement p;
  for (const auto& c : graph.components) {
    const bool selected = s.options.only.empty() ||
                          std::find(s.options.only.begin(), s.options.only.end(), c.id) != s.options.only.end();
    if (!selected) continue;
    (c.isolate && !s.isolated_child ? p.isolated : p.here).push_back(c.id);
  }
  return p;
}

std::vector<std::string> isolated_child_argv(const RunSettings& s, const std::string& id) {
  std::vector<std::string> argv{"vacgrasp", "run", s.graph_path, "--only", id, "--isolated-child"};
  for (const auto& kv : s.sets) {
    argv.push_back("--set");
    argv.push_back(kv);
  }
  if (s.options.domain_id) {
    argv.push_back("--domain");
    argv.push_back(std::to_string(*s.options.domain_id));
  }
  if (!s.middleware.empty()) {
    argv.push_back("--middleware");
    argv.push_back(s.middleware);
  }
  if (!s.clock.empty()) {
    argv.push_back("--clock");
    argv.push_back(s.clock);
  }
  if (s.options.stop_timeout_s) {
    argv.push_back("--stop-timeout");
    argv.push_back(std::to_string(*s.options.stop_timeout_s));
  }
  return argv;
}

void finish_run_options(const CLI::App& app, RunSettings& s) {
  for (const auto& kv : s.sets) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) throw UsageError("--set expects ID.PARAM=VALUE, got '" + kv + "'");
    s.options.param_overrides.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
  }
  if (!s.clock.empty()) {
    s.options.clock = parse_clock_source(s.clock);
    if (!s.options.clock) throw UsageError("--clock: expected system or replay, got '" + s.clock + "'");
  }
  if (!s.middleware.empty() && s.middleware != "fastdds" && s.middleware != "cyclonedds" && s.middleware != "inproc") {
    throw UsageError("--middleware: expected fastdds, cyclonedds or inproc, got '" + s.middleware + "'");
  }
  s.options.only = split_commas(s.only);
  if (app.count("--domain")) s.options.domain_id = s.domain;
  if (app.count("--stop-timeout")) s.options.stop_timeout_s = s.stop_timeout_s;
}

int build_checked_runtime(const std::string& verb, RunSettings& s, std::unique_ptr<Runtime>& runtime,
                          std::ostream& err) {
  try {
    Graph graph = load_graph_file(s.graph_path);
    if (!s.middleware.empty()) graph.transport.middleware = s.middleware;
    if (graph.transport.middleware == "inproc" && !s.options.only.empty()) {
      err << "vacgrasp " << verb
          << ": --only with middleware inproc: the components left out could never reach this process"
             " (an inproc graph lives in one process); run the whole graph, or use middleware fastdds or cyclonedds\n";
      return 2;
    }
    for (const auto& c : graph.components) {
      if (c.isolate && graph.transport.middleware == "inproc") {
        throw ConfigError::located(c.location, "component '" + c.id + "'", "isolate",
                                   "an isolated component runs in a child process, which middleware inproc (one "
                                   "process, no network) cannot reach: use middleware fastdds or cyclonedds, or drop "
                                   "isolate: true");
      }
    }
    if (graph.transport.middleware == "cyclonedds" && graph.transport.security) {
      throw ConfigError::located(s.graph_path, "", "dds.security",
                                 "is implemented for middleware fastdds only (middleware: cyclonedds)");
    }
    runtime = std::make_unique<Runtime>(std::move(graph), s.options);
  } catch (const ConfigError& e) {
    err << "vacgrasp " << verb << ": the graph has errors; nothing was started:\n" << e.what() << "\n";
    return 3;
  }
  return 0;
}

}  // namespace vacgrasp::cli
