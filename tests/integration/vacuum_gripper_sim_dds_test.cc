// The vacuum_gripper_sim component in the real runtime, over real Fast DDS and
// Cyclone DDS on a private loopback domain per test (176-185 and 20 belong to
// these tests): the test writes GraspCommand samples and reads the VacuumStatus
// the component publishes. The component's behaviour in detail, on the test
// harness: tests/components/vacuum_gripper_sim/vacuum_gripper_sim_test.cc.
#include <gtest/gtest.h>

#include <vacgrasp/runtime/runtime.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "../components/vacuum_gripper_sim/gripper_status_checks.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using vacgrasp::ConfigError;
using vacgrasp::Runtime;
using vacgrasp::RuntimeOptions;
using vacgrasp::load_graph_text;
using vacgrasp::testing::ends_idle_after_release;
using vacgrasp::testing::expect_one_pick;

namespace {

using Clock = std::chrono::steady_clock;

std::string graph(int domain_id, const std::string& params, int status_depth = 1,
                  const std::string& middleware = "fastdds") {
  return "dds: {middleware: " + middleware + ", domain_id: " + std::to_string(domain_id) +
         ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
         "plugin_path: [" VACGRASP_PLUGIN_DIR "]\n"
         "topics:\n"
         "  - {name: /t/grasps, type: GraspCommand, qos: {durability: transient_local, depth: 1}}\n"
         "  - {name: /t/status, type: VacuumStatus, qos: {durability: transient_local, depth: " +
         std::to_string(status_depth) +
         "}}\n"
         "components:\n"
         "  - id: gripper\n"
         "    plugin: vacuum_gripper_sim\n"
         "    params: " +
         params +
         "\n"
         "    inputs: {grasps: /t/grasps}\n"
         "    outputs: {status: /t/status}\n";
}

std::string construct_error(const std::string& params) {
  try {
    Runtime rt(load_graph_text(graph(176, params), "g.yaml"), RuntimeOptions{});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

vacgrasp::TransportConfig loopback(int domain_id, const std::string& middleware) {
  vacgrasp::TransportConfig c;
  c.middleware = middleware;
  c.domain_id = domain_id;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.participant_name = "gripper_sim_test";
  return c;
}

// Everything the test reads from /t/status, in arrival order.
class StatusLog {
 public:
  void add(const vg::VacuumStatus& s) {
    std::lock_guard<std::mutex> lock(mutex_);
    samples_.push_back(s);
    changed_.notify_all();
  }
  // Waits until `done(samples)` or the timeout; returns a copy of the samples.
  template <class Pred>
  std::vector<vg::VacuumStatus> wait(double timeout_s, Pred done) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return done(samples_); });
    return samples_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<vg::VacuumStatus> samples_;
};

// A runtime running the gripper graph, plus this test's own DDS participant
// that writes commands and reads statuses.
struct Bench {
  explicit Bench(int domain_id, const std::string& params, int status_depth = 1,
                 const std::string& middleware = "fastdds")
      : runtime(load_graph_text(graph(domain_id, params, status_depth, middleware), "g.yaml"), options()),
        transport(vacgrasp::make_transport(loopback(domain_id, middleware))) {
    vacgrasp::QosSpec q;
    q.transient_local = true;
    q.depth = 1;
    command_writer = transport->create_writer("/t/grasps", "vg::GraspCommand", q);
    vacgrasp::QosSpec r;
    r.transient_local = true;
    r.depth = 100;  // keep everything the writer's history gives us
    status_reader = transport->create_reader("/t/status", "vg::VacuumStatus", r, [this](vacgrasp::RawSample&& raw) {
      vg::VacuumStatus s;
      vacgrasp::deserialize_message(raw.cdr, s);
      statuses.add(s);
    });
    runtime.start();
  }
  RuntimeOptions options() {
    RuntimeOptions o;
    o.log = &log_text;
    return o;
  }
  void send(const vg::GraspCommand& cmd) {
    std::vector<std::uint8_t> cdr;
    vacgrasp::serialize_message(cmd, cdr);
    command_writer->write(cdr);
  }

  std::ostringstream log_text;  // the runtime's log (written on its threads; read after stop)
  StatusLog statuses;           // outlives the reader that fills it
  Runtime runtime;
  std::unique_ptr<vacgrasp::Transport> transport;
  std::unique_ptr<vacgrasp::TransportWriter> command_writer;
  std::unique_ptr<vacgrasp::TransportReader> status_reader;
};

}  // namespace

TEST(VacuumGripperSimDds, ParametersOutOfRangeAreLocatedInTheGraphFile) {
  std::string e = construct_error("{rate_hz: -1}");
  EXPECT_NE(e.find("g.yaml:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("component 'gripper': rate_hz: expected > 0"), std::string::npos) << e;
  EXPECT_NE(e.find("got -1"), std::string::npos) << e;
  e = construct_error("{hold_time_s: -0.5}");
  EXPECT_NE(e.find("g.yaml:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("component 'gripper': hold_time_s: expected >= 0, got -0.5"), std::string::npos) << e;
  e = construct_error("{evacuation_time_constant_s: 0}");
  EXPECT_NE(e.find("evacuation_time_constant_s: expected > 0, got 0"), std::string::npos) << e;
  e = construct_error("{leak_rate_per_s: [0, -1]}");
  EXPECT_NE(e.find("g.yaml:9:"), std::string::npos) << e;
  EXPECT_NE(e.find("leak_rate_per_s: cup 1: expected >= 0, got -1"), std::string::npos) << e;
  e = construct_error("{leak_rate_per_s: [0.1]}");
  EXPECT_NE(e.find("leak_rate_per_s: expected 2 numbers, got 1"), std::string::npos) << e;
  e = construct_error("{publish: sometimes}");
  EXPECT_NE(e.find("publish: expected one of"), std::string::npos) << e;
  e = construct_error("{hold_tme_s: 1}");
  EXPECT_NE(e.find("unknown parameter 'hold_tme_s'"), std::string::npos) << e;
  EXPECT_EQ(construct_error("{rate_hz: 50, hold_time_s: 0.2}"), "(no error)");
}

// One pick over `middleware`: the whole state sequence, with its timing and fields.
void pick_cycle_over(const std::string& middleware, int domain_id) {
  const double hold_time_s = 0.3;
  Bench bench(domain_id,
              "{rate_hz: 50, evacuation_time_constant_s: 0.05, release_time_constant_s: 0.03, hold_time_s: " +
                  std::to_string(hold_time_s) + "}",
              1, middleware);
  auto before = bench.statuses.wait(10.0, [](const auto& s) { return !s.empty(); });
  ASSERT_FALSE(before.empty()) << "no VacuumStatus within 10 s";
  EXPECT_EQ(before.front().state(), vg::GRIPPER_IDLE);
  const auto sent_at = Clock::now();
  bench.send(vacgrasp::testing::gripper_command_for(true, ""));
  const auto samples = bench.statuses.wait(10.0, [](const auto& s) { return ends_idle_after_release(s); });
  const double cycle_s = std::chrono::duration<double>(Clock::now() - sent_at).count();
  bench.runtime.stop();

  const double held_s = expect_one_pick(samples, hold_time_s, bench.log_text.str());
  ASSERT_GE(held_s, 0.0);
  std::cout << middleware << ": command to IDLE again: " << cycle_s << " s, held " << held_s
            << " s, " << samples.size() << " statuses\n";
}

TEST(VacuumGripperSimDds, GraspCommandOverDdsGoesIdleEvacuatingHoldingReleasedIdle) {
  pick_cycle_over("fastdds", 177);
}

TEST(VacuumGripperSimDds, GraspCommandOverCycloneDdsGoesIdleEvacuatingHoldingReleasedIdle) {
  pick_cycle_over("cyclonedds", 20);
}

TEST(VacuumGripperSimDds, ConsolePrinterSummarizesVacuumStatus) {
  const std::string dir = VACGRASP_TEST_TMP "/gripper_sim_console_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  const std::string file = dir + "/g.yaml";
  std::ofstream(file) << "dds: {domain_id: 180, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
                         "plugin_path: [" VACGRASP_PLUGIN_DIR "]\n"
                         "topics:\n"
                         "  - {name: /gripper/status, type: VacuumStatus, qos: {durability: transient_local, depth: 1}}\n"
                         "components:\n"
                         "  - id: gripper\n"
                         "    plugin: vacuum_gripper_sim\n"
                         "    params: {publish: on_change}\n"
                         "    inputs: {grasps: /vacgrasp/grasps}\n"
                         "    outputs: {status: /gripper/status}\n"
                         "  - {id: console, plugin: console_printer, inputs: {in: /gripper/status}}\n";
  std::string output;
  FILE* pipe = ::popen((std::string(VACGRASP_EXE) + " run " + file + " --duration 20 --max-samples 1 2>&1").c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) output.append(buf, n);
  const int status = ::pclose(pipe);
  std::filesystem::remove_all(dir);
  EXPECT_EQ(WEXITSTATUS(status), 0) << output;
  EXPECT_NE(output.find("/gripper/status seq 0: IDLE, cups 0.000 / 0.000 bar, seal no/no"), std::string::npos)
      << output;
  EXPECT_NE(output.find("received 1 samples (--max-samples)"), std::string::npos) << output;
}
