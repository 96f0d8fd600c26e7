// Runs (part of) a graph in this process: loads the plugins, builds the
// components from their parameters, wires their ports to DDS topics, drives
// their lifecycle and contains their failures.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <vacgrasp/runtime/graph.hpp>

namespace vacgrasp {

struct RuntimeOptions {
  std::vector<std::string> only;                      // component ids to run here; empty = all
  std::optional<int> domain_id;                        // overrides dds.domain_id
  std::optional<ClockSource> clock;                    // overrides the graph's `clock:` (vacgrasp run --clock)
  std::vector<std::pair<std::string, std::string>> param_overrides;  // {"seg.leaf_size_m", "0.01"}
  std::ostream* log = nullptr;                         // default std::cerr
  // How long stop() may take before the process gives up (overrides the
  // graph's stop_timeout_s; vacgrasp run --stop-timeout).
  std::optional<double> stop_timeout_s;
  // Called with the report (which component is stuck, in what) when stop()
  // times out, before the process exits with kStopTimeoutExitCode; default:
  // the report goes to the log.
  std::function<void(const std::string&)> on_stop_timeout;
};

// The exit status of a process whose stop() timed out (a component stuck in
// a callback or in its stop()): the process ends without finishing the shutdown.
constexpr int kStopTimeoutExitCode = 4;

struct ComponentStats {
  std::string id;
  std::uint64_t delivered = 0;  // input samples handed to the component
  std::uint64_t dropped = 0;    // input samples dropped because the component fell behind
  std::uint64_t errors = 0;     // exceptions caught from its callbacks
};

struct RunLimits {
  double duration_s = 0;        // 0: no limit
  std::uint64_t max_samples = 0; // stop after this many samples reached sink components; 0: no limit
};

class Runtime {
 public:
  // Loads plugins, constructs components and checks every binding. Throws
  // ConfigError listing every problem (each with file:line); nothing starts then.
  Runtime(Graph graph, RuntimeOptions options);
  ~Runtime();
  Runtime(const Runtime&) = delete;
  Runtime& operator=(const Runtime&) = delete;

  void start();
  void stop();  // idempotent; also run by the destructor

  // Blocks until a limit is reached, `interrupted` becomes true, or a
  // component asks for shutdown. Returns a short reason.
  std::string run(const RunLimits& limits, const std::atomic<bool>& interrupted);

  std::uint64_t sink_samples() const;
  std::vector<ComponentStats> stats() const;
  const Graph& graph() const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace vacgrasp
