#include <chrono>
#include <csignal>
#include <thread>
#include <iostream>
#include <sstream>

#include <vacgrasp/runtime/runtime.hpp>

#include "cli_support.hpp"
#include "commands.hpp"
#include "run_settings.hpp"
#include "supervisor.hpp"

namespace vacgrasp {
namespace cli {
namespace {

std::atomic<bool> g_interrupted{false};  // written by the signal handler only

extern "C" void on_signal(int) { g_interrupted.store(true); }

// A process whose every component is isolated only supervises: it waits for
// a signal or --duration (--max-samples counts this process's sinks: none).
std::string supervise_only(const RunLimits& limits) {
  const auto begin = std::chrono::steady_clock::now();
  while (!g_interrupted.load()) {
    if (limits.duration_s > 0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count() >= limits.duration_s) {
      return "ran " + std::to_string(limits.duration_s) + " s (--duration)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return "interrupted";
}

}  // namespace

int run_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  RunSettings s;
  CLI::App app("runs a graph (or part of it: --only) until stopped (Ctrl-C), --duration or --max-samples",
               "vacgrasp run");
  app.add_option("GRAPH", s.graph_path, "the graph file (YAML)");
  add_run_options(app, s);
  try {
    if (!parse_args(app, args, out)) return 0;
    finish_run_options(app, s);
  } catch (const UsageError& e) {
    return usage_error(err, "run", e.what());
  }
  if (s.graph_path.empty()) {
    err << app.help();
    return 2;
  }
  std::unique_ptr<Runtime> runtime;
  s.options.on_stop_timeout = [&err](const std::string& report) { err << "vacgrasp run: " << report << std::endl; };
  if (const int status = build_checked_runtime("run", s, runtime, err); status != 0) return status;
  // Isolated components run in child processes; this one runs the others.
  const Placement placement = place_components(runtime->graph(), s);
  std::unique_ptr<Supervisor> supervisor;
  if (!placement.isolated.empty()) {
    runtime.reset();  // checked whole; now built again with this process's part only
    if (!placement.here.empty()) {
      RunSettings here = s;
      here.options.only = placement.here;
      if (const int status = build_checked_runtime("run", here, runtime, err); status != 0) return status;
    }
    std::vector<std::pair<std::string, std::vector<std::string>>> children;
    for (const auto& id : placement.isolated) children.emplace_back(id, isolated_child_argv(s, id));
    supervisor = std::make_unique<Supervisor>(std::move(children), err);
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  if (runtime) runtime->start();
  if (supervisor) supervisor->start();
  const std::string why = runtime ? runtime->run(s.limits, g_interrupted) : supervise_only(s.limits);
  err << "vacgrasp run: stopping: " << why << "\n";
  if (runtime) {
    for (const auto& st : runtime->stats()) {
      err << "  " << st.id << ": " << st.delivered << " samples in, " << st.dropped << " dropped, " << st.errors
          << " errors\n";
    }
  }
  bool clean = true;
  if (supervisor) {
    const double timeout_s = s.options.stop_timeout_s.value_or(runtime ? runtime->graph().stop_timeout_s : 5.0);
    clean = supervisor->stop(timeout_s + 1.0);  // a child has its own stop timeout; 1 s more to report it
    err << supervisor->summary();
  }
  if (runtime) runtime->stop();  // a stuck component: the stop timeout names it and exits with status 4
  return clean ? 0 : kStopTimeoutExitCode;
}

}  // namespace cli
}  // namespace vacgrasp
