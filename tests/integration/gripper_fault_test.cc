// Issue 16: a gripper FAULT is an event the cell must see. The
// vacuum_gripper_sim component in the real runtime over real Fast DDS
// (loopback, domains 30-36 belong to these tests), with a cup leak that never
// lets the evacuation hold and commands that arrive faster than the evacuation
// timeout (a camera that re-plans every frame): every fault is published as a
// VacuumStatus with state FAULT and the evacuation-timeout code, in both publish
// modes, logged once and counted; on_fault: hold drops the command that waited
// for the faulted pick, on_fault: next starts it; a recorder in snapshot mode
// writes its file on the fault.
#include <gtest/gtest.h>

#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/runtime/runtime.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using vacgrasp::Runtime;
using vacgrasp::RuntimeOptions;
using vacgrasp::load_graph_text;

namespace {

constexpr std::uint32_t kEvacuationTimeoutCode = 4;  // gripper_sim::FaultCode::kEvacuationTimeout

// Both cups leak so much that they settle at a quarter of the level (0.6 / (1 + 30 * 0.1)):
// the evacuation never holds and times out after 0.3 s.
const std::string kLeakingGripper =
    "rate_hz: 20, leak_rate_per_s: [30, 30], evacuation_timeout_s: 0.3, evacuation_time_constant_s: 0.1";

std::string graph(int domain_id, const std::string& gripper_params, const std::string& more_components = "") {
  return "dds: {domain_id: " + std::to_string(domain_id) +
         ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
         "plugin_path: [" VACGRASP_PLUGIN_DIR "]\n"
         "topics:\n"
         "  - {name: /t/grasps, type: GraspCommand, qos: {durability: transient_local, depth: 1}}\n"
         "  - {name: /t/status, type: VacuumStatus, qos: {durability: transient_local, depth: 100}}\n"
         "components:\n"
         "  - id: gripper\n"
         "    plugin: vacuum_gripper_sim\n"
         "    params: {" +
         gripper_params +
         "}\n"
         "    inputs: {grasps: /t/grasps}\n"
         "    outputs: {status: /t/status}\n" +
         more_components;
}

vacgrasp::TransportConfig loopback(int domain_id) {
  vacgrasp::TransportConfig c;
  c.domain_id = domain_id;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.participant_name = "gripper_fault_test";
  return c;
}

// A feasible level I pick of object 4; `number` goes to source_stamp.sec, so
// each status tells which command it belongs to.
vg::GraspCommand command(std::int32_t number) {
  vg::GraspCommand cmd;
  cmd.header().frame_id("rcs");
  cmd.header().seq(static_cast<std::uint64_t>(number));
  cmd.header().source_stamp().sec(number);
  cmd.pick_order("highest_first");
  vg::Grasp g;
  g.object_id(4);
  g.rank(0);
  g.feasible(true);
  g.vacuum_force_min_n(2.67);
  g.has_vacuum_level(true);
  g.vacuum_level().name("I");
  g.vacuum_level().pressure_bar(0.6);
  g.vacuum_level().force_n(4.0);
  cmd.grasps().push_back(g);
  return cmd;
}

using Samples = std::vector<vg::VacuumStatus>;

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
  Samples wait(double timeout_s, Pred done) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, std::chrono::duration<double>(timeout_s), [&] { return done(samples_); });
    return samples_;
  }
  Samples all() {
    std::lock_guard<std::mutex> lock(mutex_);
    return samples_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  Samples samples_;
};

// The runtime with the gripper graph, and this test's own participant that
// writes commands and reads statuses.
struct Bench {
  Bench(int domain_id, const std::string& gripper_params, const std::string& more_components = "")
      : runtime(load_graph_text(graph(domain_id, gripper_params, more_components), "g.yaml"), options()),
        transport(vacgrasp::make_transport(loopback(domain_id))) {
    vacgrasp::QosSpec q;
    q.transient_local = true;
    q.depth = 1;
    command_writer = transport->create_writer("/t/grasps", "vg::GraspCommand", q);
    vacgrasp::QosSpec r;
    r.transient_local = true;
    r.depth = 1000;  // keep every sample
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
  // Sends a new command every period_s (numbered from `first`) until
  // `done(samples)` or timeout_s; returns the samples. The camera of the issue:
  // a command per frame, whatever the gripper does.
  template <class Pred>
  Samples send_every(double period_s, std::int32_t first, double timeout_s, Pred done) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    for (std::int32_t n = first; std::chrono::steady_clock::now() < until; ++n) {
      send(command(n));
      const Samples s = statuses.wait(period_s, done);
      if (done(s)) return s;
    }
    return statuses.all();
  }
  // Stops the runtime (so the log is complete) and returns the log.
  std::string stop() {
    runtime.stop();
    return log_text.str();
  }

  std::ostringstream log_text;  // the runtime's log (written on its threads; read after stop)
  StatusLog statuses;           // outlives the reader that fills it
  Runtime runtime;
  std::unique_ptr<vacgrasp::Transport> transport;
  std::unique_ptr<vacgrasp::TransportWriter> command_writer;
  std::unique_ptr<vacgrasp::TransportReader> status_reader;
};

// Runs of equal state (consecutive repeats removed).
std::vector<vg::GripperState> state_changes(const Samples& samples) {
  std::vector<vg::GripperState> out;
  for (const auto& s : samples)
    if (out.empty() || out.back() != s.state()) out.push_back(s.state());
  return out;
}

std::size_t count_state(const std::vector<vg::GripperState>& states, vg::GripperState state) {
  std::size_t n = 0;
  for (auto s : states) n += s == state;
  return n;
}

std::size_t count_substr(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

std::string names(const Samples& samples) {
  static const char* kNames[] = {"IDLE", "EVACUATING", "HOLDING", "RELEASED", "FAULT"};
  std::ostringstream out;
  for (const auto& s : samples) out << kNames[static_cast<int>(s.state())] << "(" << s.header().source_stamp().sec() << ") ";
  return out.str();
}

auto faults_seen(std::size_t n) {
  return [n](const Samples& s) { return count_state(state_changes(s), vg::GRIPPER_FAULT) >= n; };
}

bool last_is_fault(const Samples& s) { return !s.empty() && s.back().state() == vg::GRIPPER_FAULT; }

// Every FAULT sample: the evacuation timeout, its text, the valve closed.
void expect_evacuation_timeout_faults(const Samples& samples) {
  for (const auto& s : samples) {
    if (s.state() != vg::GRIPPER_FAULT) continue;
    EXPECT_EQ(s.fault_code(), kEvacuationTimeoutCode) << s.fault_text();
    EXPECT_NE(s.fault_text().find("evacuation timeout: holding pressure not reached within 0.300 s"),
              std::string::npos)
        << s.fault_text();
    EXPECT_EQ(s.commanded_level(), "");
    EXPECT_FALSE(s.part_present());
  }
}

// Checks the publication, log and counts of a run of the scenario
// in one publish mode, with the default on_fault: hold.
void leak_with_commands_faster_than_the_timeout(int domain_id, const std::string& publish) {
  Bench bench(domain_id, kLeakingGripper + ", publish: " + publish);
  ASSERT_FALSE(bench.statuses.wait(10.0, [](const Samples& s) { return !s.empty(); }).empty())
      << "no VacuumStatus within 10 s";
  // A command every 0.1 s, against a 0.3 s timeout: a command is always
  // waiting when the evacuation times out. Two faults: the gripper resumes on
  // a command sent after the first.
  Samples samples = bench.send_every(0.1, 1, 30.0, faults_seen(2));
  ASSERT_TRUE(faults_seen(2)(samples)) << names(samples) << "\n" << bench.stop();
  // No more commands: the last pick times out, then the FAULT holds.
  samples = bench.statuses.wait(10.0, last_is_fault);
  ASSERT_TRUE(last_is_fault(samples)) << names(samples);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  samples = bench.statuses.all();
  const std::string log = bench.stop();

  expect_evacuation_timeout_faults(samples);
  const auto changes = state_changes(samples);
  EXPECT_EQ(changes.back(), vg::GRIPPER_FAULT) << names(samples) << "\nhold: nothing starts after the last fault";
  // Each fault published (at least one FAULT status), logged once, counted.
  const std::size_t faults = count_state(changes, vg::GRIPPER_FAULT);
  EXPECT_EQ(count_substr(log, "FAULT: evacuation timeout"), faults) << log;
  EXPECT_NE(log.find("faults " + std::to_string(faults) + ","), std::string::npos) << log;
  // The command that waited for a faulted pick was dropped, and counted.
  EXPECT_NE(log.find("dropped the waiting command for object 4 (sent before the fault)"), std::string::npos) << log;
  EXPECT_EQ(log.find(" 0 commands dropped on a fault"), std::string::npos) << log;
  // The held FAULT: on_change published it once, periodic at every tick.
  std::size_t last_run = 0;
  for (std::size_t i = samples.size(); i-- > 0 && samples[i].state() == vg::GRIPPER_FAULT;) ++last_run;
  if (publish == "on_change") {
    EXPECT_EQ(last_run, 1u) << names(samples);
    for (std::size_t i = 1; i < samples.size(); ++i)
      EXPECT_EQ(samples[i].header().seq(), samples[i - 1].header().seq() + 1) << "every sample arrived";
  } else {
    EXPECT_GE(last_run, 2u) << names(samples);
  }
  for (std::size_t i = 1; i < samples.size(); ++i) {
    EXPECT_GT(samples[i].header().seq(), samples[i - 1].header().seq());
    EXPECT_GE(samples[i].header().stamp().sec() * 1000000000LL + samples[i].header().stamp().nanosec(),
              samples[i - 1].header().stamp().sec() * 1000000000LL + samples[i - 1].header().stamp().nanosec())
        << "stamps in order at sample " << i;
  }
}

}  // namespace

TEST(GripperFault, LeakWithCommandsFasterThanTheTimeoutPublishesEachFaultPeriodic) {
  leak_with_commands_faster_than_the_timeout(30, "periodic");
}

TEST(GripperFault, LeakWithCommandsFasterThanTheTimeoutPublishesEachFaultOnChange) {
  leak_with_commands_faster_than_the_timeout(31, "on_change");
}

TEST(GripperFault, OnFaultNextStartsTheWaitingCommandAfterPublishingTheFault) {
  Bench bench(32, kLeakingGripper + ", publish: on_change, on_fault: next");
  ASSERT_FALSE(bench.statuses.wait(10.0, [](const Samples& s) { return !s.empty(); }).empty());
  // Command 1 picks; command 2 is sent during its evacuation and waits.
  bench.send(command(1));
  Samples samples = bench.statuses.wait(10.0, [](const Samples& s) {
    return !s.empty() && s.back().state() == vg::GRIPPER_EVACUATING;
  });
  ASSERT_EQ(samples.back().state(), vg::GRIPPER_EVACUATING) << names(samples);
  bench.send(command(2));
  // Both time out; no third command: the gripper ends in FAULT.
  samples = bench.statuses.wait(10.0, faults_seen(2));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  samples = bench.statuses.all();
  const std::string log = bench.stop();

  ASSERT_EQ(samples.size(), 5u) << names(samples);
  const std::vector<std::pair<vg::GripperState, std::int32_t>> expected = {
      {vg::GRIPPER_IDLE, 0}, {vg::GRIPPER_EVACUATING, 1}, {vg::GRIPPER_FAULT, 1}, {vg::GRIPPER_EVACUATING, 2},
      {vg::GRIPPER_FAULT, 2}};
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].state(), expected[i].first) << names(samples);
    EXPECT_EQ(samples[i].header().source_stamp().sec(), expected[i].second) << names(samples);
  }
  expect_evacuation_timeout_faults(samples);
  EXPECT_EQ(count_substr(log, "FAULT: evacuation timeout"), 2u) << log;
  EXPECT_EQ(log.find("dropped the waiting command"), std::string::npos) << log;
  EXPECT_NE(log.find("on fault next"), std::string::npos) << log;
  EXPECT_NE(log.find("faults 2, 0 commands dropped on a fault"), std::string::npos) << log;
}

TEST(GripperFault, RecorderInSnapshotModeWritesItsFileOnTheEvacuationTimeout) {
  const std::string dir = std::string(VACGRASP_TEST_TMP) + "/gripper_fault_recorder_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string out = dir + "/rec.mcap";
  // The default: publish on_change.
  Bench bench(33, kLeakingGripper + ", publish: on_change",
              "  - {id: rec, plugin: recorder, params: {output: " + out +
                  ", snapshot_s: 30, stats_period_s: 0}, inputs: {topics: [/t/status]}}\n");
  ASSERT_FALSE(bench.statuses.wait(10.0, [](const Samples& s) { return !s.empty(); }).empty());
  auto snapshots = [&] {
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::directory_iterator(dir))
      if (e.path().filename().string().rfind("rec_snapshot_", 0) == 0) files.push_back(e.path().string());
    return files;
  };
  // Commands every 0.1 s until the recorder has written a snapshot.
  bench.send_every(0.1, 1, 30.0, [&](const Samples&) { return !snapshots().empty(); });
  const std::string log = bench.stop();
  const auto files = snapshots();
  ASSERT_FALSE(files.empty()) << log;

  vacgrasp::mcap::Reader reader(files.front());
  std::string reason;
  for (const auto& index : reader.attachment_indexes())
    if (index.name == "snapshot_reason.txt") reason = reader.read_attachment(index).data;
  EXPECT_EQ(reason, "VacuumStatus fault");
  std::size_t faults = 0, statuses = 0;
  auto it = reader.messages();
  vacgrasp::mcap::Message m;
  while (it.next(m)) {
    vg::VacuumStatus s;
    vacgrasp::deserialize_message(m.data, s);
    ++statuses;
    if (s.state() != vg::GRIPPER_FAULT) continue;
    ++faults;
    EXPECT_EQ(s.fault_code(), kEvacuationTimeoutCode) << s.fault_text();
  }
  EXPECT_GE(statuses, 3u) << "IDLE, EVACUATING, FAULT at least";
  EXPECT_GE(faults, 1u);
  EXPECT_NE(log.find("snapshot (VacuumStatus fault) written to " + files.front()), std::string::npos) << log;
  std::filesystem::remove_all(dir);
}

TEST(GripperFault, RecorderInSnapshotModeWritesOneFileForAFaultHeldAndPublishedPeriodically) {
  const std::string dir = std::string(VACGRASP_TEST_TMP) + "/gripper_fault_held_" + std::to_string(::getpid());
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string out = dir + "/held.mcap";
  Bench bench(35, kLeakingGripper + ", publish: periodic",
              "  - {id: rec, plugin: recorder, params: {output: " + out +
                  ", snapshot_s: 30, stats_period_s: 0}, inputs: {topics: [/t/status]}}\n");
  ASSERT_FALSE(bench.statuses.wait(10.0, [](const Samples& s) { return !s.empty(); }).empty());
  bench.send(command(1));
  // One pick, one fault, then 20 more ticks of the held FAULT (on_fault: hold, no new command).
  auto held_fault_samples = [](const Samples& s) {
    std::size_t n = 0;
    for (const auto& x : s) n += x.state() == vg::GRIPPER_FAULT;
    return n >= 21;
  };
  const Samples samples = bench.statuses.wait(30.0, held_fault_samples);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the recorder's 0.1 s trigger poll
  const std::string log = bench.stop();
  ASSERT_TRUE(held_fault_samples(samples)) << names(samples);
  EXPECT_EQ(count_state(state_changes(samples), vg::GRIPPER_FAULT), 1u) << names(samples);
  std::size_t files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    files += e.path().filename().string().rfind("held_snapshot_", 0) == 0;
  EXPECT_EQ(files, 1u) << log;
  EXPECT_EQ(count_substr(log, "snapshot (VacuumStatus fault) written to"), 1u) << log;
  std::filesystem::remove_all(dir);
}

// The same pattern as the fault (a state entered and left within one step):
// the IDLE between a pick and the command that waited for it.
TEST(GripperFault, OnChangePublishesTheIdleBetweenAPickAndTheCommandThatWaited) {
  Bench bench(36, "rate_hz: 20, publish: on_change, evacuation_time_constant_s: 0.05, hold_time_s: 0.3");
  ASSERT_FALSE(bench.statuses.wait(10.0, [](const Samples& s) { return !s.empty(); }).empty());
  bench.send(command(1));
  Samples samples = bench.statuses.wait(10.0, [](const Samples& s) {
    return !s.empty() && s.back().state() == vg::GRIPPER_HOLDING;
  });
  ASSERT_EQ(samples.back().state(), vg::GRIPPER_HOLDING) << names(samples);
  bench.send(command(2));  // waits for pick 1 to end
  auto two_picks_done = [](const Samples& s) {
    return count_state(state_changes(s), vg::GRIPPER_IDLE) >= 3 && s.back().state() == vg::GRIPPER_IDLE;
  };
  samples = bench.statuses.wait(10.0, two_picks_done);
  const std::string log = bench.stop();
  ASSERT_TRUE(two_picks_done(samples)) << names(samples);
  const std::vector<std::pair<vg::GripperState, std::int32_t>> expected = {
      {vg::GRIPPER_IDLE, 0},     {vg::GRIPPER_EVACUATING, 1}, {vg::GRIPPER_HOLDING, 1},
      {vg::GRIPPER_RELEASED, 1}, {vg::GRIPPER_IDLE, 1},       {vg::GRIPPER_EVACUATING, 2},
      {vg::GRIPPER_HOLDING, 2},  {vg::GRIPPER_RELEASED, 2},   {vg::GRIPPER_IDLE, 2}};
  ASSERT_EQ(samples.size(), expected.size()) << names(samples);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    EXPECT_EQ(samples[i].state(), expected[i].first) << names(samples);
    EXPECT_EQ(samples[i].header().source_stamp().sec(), expected[i].second) << names(samples);
  }
  // The IDLE lasted no time: it is stamped with the start of pick 2.
  EXPECT_EQ(samples[4].header().stamp().sec(), samples[5].header().stamp().sec());
  EXPECT_EQ(samples[4].header().stamp().nanosec(), samples[5].header().stamp().nanosec());
  EXPECT_NE(log.find("faults 0, 0 commands dropped on a fault, 0 replaced while waiting"), std::string::npos) << log;
}
