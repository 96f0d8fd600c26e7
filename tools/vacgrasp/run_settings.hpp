// What `vacgrasp run` and `vacgrasp graph --check` share: the options that
// decide what a process runs, and the one validation both do, so a graph the
// check passes is a graph `run` starts, and a graph `run` refuses is refused
// by the check with the same lines (tests/tools/bad_graphs_test.cc).
#pragma once

#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include <vacgrasp/runtime/runtime.hpp>

namespace vacgrasp::cli {

struct RunSettings {
  std::string graph_path;
  RuntimeOptions options;
  RunLimits limits;
  std::string middleware;  // empty: the graph's
  std::vector<std::string> only, sets;
  int domain = 0;
  std::string clock;
  double stop_timeout_s = 0;
  // Set by the supervisor on the command line of an isolated component's
  // child process: run the --only component here, spawn nothing.
  bool isolated_child = false;
};

// Every option of `vacgrasp run` but the GRAPH argument.
void add_run_options(CLI::App& app, RunSettings& s);
// After parsing: --set, --clock, --only, --domain, --stop-timeout into
// s.options. Throws UsageError naming the option.
void finish_run_options(const CLI::App& app, RunSettings& s);

// Loads the graph and builds its components as `run` does: every plugin
// loaded and checked, the components of this process constructed from their
// parameters (which checks them and the files they name), every binding and
// topic type checked. Creates no DDS participant, opens no socket, starts
// nothing. On a mistake prints "vacgrasp VERB: the graph has errors; nothing
// was started:" and every problem, one a line, to `err` and returns the exit
// status (3; 2 for a usage error); else sets `runtime` and returns 0.
// The components this process runs itself, and those it must start as
// isolated child processes (`isolate: true`), from the --only selection.
struct Placement {
  std::vector<std::string> here;
  std::vector<std::string> isolated;
};
Placement place_components(const Graph& graph, const RunSettings& s);

// The command line of the child process that runs isolated component `id`.
std::vector<std::string> isolated_child_argv(const RunSettings& s, const std::string& id);

int build_checked_runtime(const std::string& verb, RunSettings& s, std::unique_ptr<Runtime>& runtime,
                          std::ostream& err);

}  // namespace vacgrasp::cli
