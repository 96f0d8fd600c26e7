// vacuum_gripper_sim: a simulated two-cup vacuum gripper (libs/gripper_sim).
// Two modes, chosen by the graph's bindings:
//   - commanded (its `command` input bound): a cell controller's GRIP / LIFT /
//     RELEASE, each grasp judged on the TRUE object: see commanded_mode.hpp;
//   - grasps (otherwise, described below): picks what the grasp solver commands and publishes the VacuumStatus a real
// gripper's controller would, so a cell's PLC/HMI can be integrated before the
// hardware is wired.
//
//                      +--------------------+
//   grasps ----------->| vacuum_gripper_sim |-----------> status
//   (vg::GraspCommand) +--------------------+  (vg::VacuumStatus)
//
// Input ports:
//   grasps (vg::GraspCommand)  each command starts a simulated pick of its best
//                              feasible grasp (the lowest rank): evacuate, hold
//                              hold_time_s, release. A command with no feasible
//                              grasp faults with the reason of its rank-0 grasp;
//                              one with no grasp at all is ignored (logged).
//                              A command that arrives during a pick waits for its
//                              end; a newer one replaces a waiting one (logged):
//                              a pick is never aborted, and stale plans never pile up.
//                              A command after a fault is its reset (the fault is
//                              published first).
// Output ports:
//   status (vg::VacuumStatus)  at rate_hz: state, commanded level and pressure,
//                              vacuum and seal of each cup, part present, fault;
//                              and every state entered, even one left before the
//                              next tick (a FAULT is always published).
//                              header: stamp = now (a tick) or when the state was
//                              entered (a transition), seq from 0, frame_id
//                              "gripper", source_stamp = that of the command being picked.
// Parameters (defaults in brackets):
//   rate_hz                     status rate and model step rate, Hz, > 0, <= 1000 [20]
//   publish                     periodic: every tick, plus each state entered and left
//                               since the last tick; on_change: each state entered, once
//                               (the model still steps at rate_hz; the first tick
//                               always publishes) [periodic]
//   on_fault                    hold: a fault drops the command waiting for the faulted
//                               pick (logged, counted), FAULT until a new command;
//                               next: the waiting command starts at the next step [hold]
//   evacuation_time_constant_s  first-order time constant of a cup's vacuum, s, > 0 [0.1]
//   release_time_constant_s     time constant of the blow-off after the release, s, > 0 [0.05]
//   holding_tolerance_bar       a cup holds within this of the commanded vacuum, bar, > 0 [0.02]
//   evacuation_timeout_s        FAULT when not holding after this long, s, > 0 [1.0]
//   hold_time_s                 time held before the release, s, >= 0 [0.5]
//   leak_rate_per_s             [cup0, cup1] leak of each cup's seal, 1/s, >= 0 [[0, 0]]
// The physics and the state machine: libs/gripper_sim/include/vacgrasp/gripper_sim/vacuum_gripper.hpp.
#include <vacgrasp/component.hpp>
#include <vacgrasp/gripper_sim/messages.hpp>
#include <vacgrasp/gripper_sim/vacuum_gripper.hpp>

#include "commanded_mode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>

namespace {

namespace gs = vacgrasp::gripper_sim;
using vacgrasp::Bounds;

gs::GripperParameters read_parameters(const vacgrasp::Params& p) {
  gs::GripperParameters g;
  g.evacuation_time_constant_s =
      p.get_double("evacuation_time_constant_s", g.evacuation_time_constant_s, Bounds::positive());
  g.release_time_constant_s = p.get_double("release_time_constant_s", g.release_time_constant_s, Bounds::positive());
  g.holding_tolerance_bar = p.get_double("holding_tolerance_bar", g.holding_tolerance_bar, Bounds::positive());
  g.evacuation_timeout_s = p.get_double("evacuation_timeout_s", g.evacuation_timeout_s, Bounds::positive());
  g.hold_time_s = p.get_double("hold_time_s", g.hold_time_s, Bounds::non_negative());
  const auto leak = p.get_doubles("leak_rate_per_s", {g.leak_rate_per_s[0], g.leak_rate_per_s[1]}, gs::kCupCount);
  for (int cup = 0; cup < gs::kCupCount; ++cup) g.leak_rate_per_s[cup] = leak[cup];
  g.on_fault = p.get_string("on_fault", "hold", {"hold", "next"}) == "next" ? gs::FaultPolicy::kNext
                                                                            : gs::FaultPolicy::kHold;
  try {
    gs::validate(g);
  } catch (const gs::ParameterError& e) {
    p.fail(e.field(), e.problem());
  }
  return g;
}

std::int64_t to_ns(const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); }

vg::Time to_time(std::int64_t ns) {
  vg::Time t;
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return t;
}

// The grasp to pick: the lowest-ranked feasible one, else the lowest-ranked
// (infeasible: the pick faults with its reason). Empty command: nothing.
std::optional<gs::PickRequest> choose_pick(const vg::GraspCommand& command) {
  const vg::Grasp* best = nullptr;
  for (const auto& g : command.grasps()) {
    if (best == nullptr || (g.feasible() && !best->feasible()) ||
        (g.feasible() == best->feasible() && g.rank() < best->rank()))
      best = &g;
  }
  if (best == nullptr) return std::nullopt;
  gs::PickRequest r;
  r.object_id = best->object_id();
  r.feasible = best->feasible();
  r.reason = best->reason();
  r.has_vacuum_level = best->has_vacuum_level();
  r.level_name = best->vacuum_level().name();
  r.level_pressure_bar = best->vacuum_level().pressure_bar();
  r.level_force_n = best->vacuum_level().force_n();
  r.required_force_n = best->vacuum_force_min_n();
  r.source_stamp_ns = to_ns(command.header().source_stamp());
  return r;
}

class VacuumGripperSim : public vacgrasp::Component {
 public:
  explicit VacuumGripperSim(vacgrasp::Context& ctx)
      : ctx_(ctx),
        rate_hz_(ctx.params().get_double("rate_hz", 20.0, Bounds{0.0, 1000.0, true, false})),
        on_change_(ctx.params().get_string("publish", "periodic", {"periodic", "on_change"}) == "on_change"),
        gripper_(read_parameters(ctx.params())),
        out_(ctx.output<vg::VacuumStatus>("status")) {
    ctx.input<vg::GraspCommand>("grasps", [this](const vg::GraspCommand& c) { on_command(c); });
    ctx.every(1.0 / rate_hz_, [this] { tick(); });
  }

  void start() override {
    const auto& p = gripper_.parameters();
    ctx_.log().info("simulated gripper on " + out_.topic() + " at " + std::to_string(rate_hz_) +
                    " Hz (" + (on_change_ ? "on change" : "periodic") + "), tau " +
                    std::to_string(p.evacuation_time_constant_s) + " s, hold " + std::to_string(p.hold_time_s) +
                    " s, timeout " + std::to_string(p.evacuation_timeout_s) + " s, on fault " +
                    gs::fault_policy_name(p.on_fault));
  }

  void stop() override {
    const gs::GripperCounters c = gripper_.counters();
    ctx_.log().info("gripper counts: faults " + std::to_string(c.faults) + ", " +
                    std::to_string(c.commands_dropped_on_fault) + " commands dropped on a fault, " +
                    std::to_string(c.commands_replaced) + " replaced while waiting" +
                    (c.transitions_lost ? ", " + std::to_string(c.transitions_lost) + " transitions not published"
                                        : std::string()));
  }

 private:
  // Brings the model to the present: time passes only here.
  void advance() {
    const std::int64_t now_ns = ctx_.now_ns();
    if (last_step_ns_) gripper_.step(std::max<std::int64_t>(0, now_ns - *last_step_ns_) * 1e-9);
    last_step_ns_ = now_ns;
  }

  void on_command(const vg::GraspCommand& command) {
    const auto pick = choose_pick(command);
    if (!pick) {
      ctx_.log().info("grasp command seq " + std::to_string(command.header().seq()) + " has no grasp: nothing to pick");
      return;
    }
    advance();
    // A fault entered up to now is published before this command, which may
    // reset it: the cell sees every fault, and this command is "after" it.
    publish_transitions(false);
    const auto accepted = gripper_.command(*pick);
    if (accepted == gs::VacuumGripper::Accepted::kReplacedWaiting)
      ctx_.log().info("grasp command seq " + std::to_string(command.header().seq()) +
                      " replaces the one waiting for the current pick to end");
  }

  void tick() {
    advance();
    if (on_change_) {
      // Each state entered, once; the first tick shows the initial state.
      if (!publish_transitions(false) && !published_any_) publish(gripper_.status(), *last_step_ns_);
      return;
    }
    // Periodic: the states entered and left since the last tick, then now.
    publish_transitions(true);
    publish(gripper_.status(), *last_step_ns_);
  }

  // Publishes (and logs, for a fault) each state the model entered since the
  // last call, stamped when it was entered. but_current: leave out the last
  // one, the current state, which the caller publishes as of now. Returns
  // whether there was any transition.
  bool publish_transitions(bool but_current) {
    auto transitions = gripper_.take_transitions();
    for (std::size_t i = 0; i < transitions.size(); ++i) {
      const gs::Transition& t = transitions[i];
      if (t.status.state == gs::GripperState::kFault) log_fault(t);
      if (but_current && i + 1 == transitions.size()) break;
      // Model time -> graph clock: the model's present is the last step.
      publish(t.status, *last_step_ns_ - std::llround((gripper_.time_s() - t.time_s) * 1e9));
    }
    return !transitions.empty();
  }

  void log_fault(const gs::Transition& t) {
    const gs::GripperCounters c = gripper_.counters();
    std::string text = "FAULT: " + t.status.fault_text + " [code " +
                       std::to_string(static_cast<std::uint32_t>(t.status.fault_code)) + ", fault #" +
                       std::to_string(t.fault_number);
    if (t.dropped_waiting_command)
      text += "; dropped the waiting command for object " + std::to_string(t.dropped_object_id) +
              " (sent before the fault), " + std::to_string(c.commands_dropped_on_fault) + " dropped since start";
    ctx_.log().warn(text + "]");
  }

  void publish(const gs::GripperStatus& s, std::int64_t stamp_ns) {
    fill(s, stamp_ns);
    out_.publish(message_);
    published_any_ = true;
  }

  void fill(const gs::GripperStatus& s, std::int64_t stamp_ns) {
    message_.header().stamp(to_time(stamp_ns));
    message_.header().source_stamp(to_time(s.source_stamp_ns));
    message_.header().frame_id("gripper");
    message_.header().seq(seq_++);
    gs::to_message(s, message_);
  }

  vacgrasp::Context& ctx_;
  double rate_hz_;
  bool on_change_;
  gs::VacuumGripper gripper_;
  vacgrasp::Output<vg::VacuumStatus>& out_;
  std::optional<std::int64_t> last_step_ns_;  // graph clock of the last model step
  bool published_any_ = false;
  std::uint64_t seq_ = 0;
  vg::VacuumStatus message_;  // reused between ticks
};

// The plugin: one of the two modes.
class GripperSimPlugin : public vacgrasp::Component {
 public:
  explicit GripperSimPlugin(vacgrasp::Context& ctx) {
    if (ctx.bound_topics("command").empty()) {
      impl_ = std::make_unique<VacuumGripperSim>(ctx);
    } else {
      const double rate_hz = ctx.params().get_double("rate_hz", 20.0, Bounds{0.0, 1000.0, true, false});
      impl_ = gs::make_commanded_mode(ctx, read_parameters(ctx.params()), rate_hz);
    }
  }
  void start() override { impl_->start(); }
  void stop() override { impl_->stop(); }

 private:
  std::unique_ptr<vacgrasp::Component> impl_;
};

}  // namespace

VACGRASP_PLUGIN(GripperSimPlugin, "vacuum_gripper_sim",
                "Simulated two-cup vacuum gripper: picks the commanded grasp (or GRIP/LIFT/RELEASE judged on the true "
                "object), publishes VacuumStatus")
