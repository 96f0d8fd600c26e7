// vacuum_gripper_sim: a simulated two-cup vacuum gripper (libs/gripper_sim) that
// picks what the grasp solver commands and publishes the VacuumStatus a real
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
// Output ports:
//   status (vg::VacuumStatus)  at rate_hz: state, commanded level and pressure,
//                              vacuum and seal of each cup, part present, fault.
//                              header: stamp = now, seq from 0, frame_id "gripper",
//                              source_stamp = that of the command being picked.
// Parameters (defaults in brackets):
//   rate_hz                     status rate and model step rate, Hz, > 0, <= 1000 [20]
//   publish                     periodic: every tick; on_change: only when the state,
//                               fault or commanded level changed (the model still
//                               steps at rate_hz; the first tick always publishes) [periodic]
//   evacuation_time_constant_s  first-order time constant of a cup's vacuum, s, > 0 [0.1]
//   release_time_constant_s     time constant of the blow-off after the release, s, > 0 [0.05]
//   holding_tolerance_bar       a cup holds within this of the commanded vacuum, bar, > 0 [0.02]
//   evacuation_timeout_s        FAULT when not holding after this long, s, > 0 [1.0]
//   hold_time_s                 time held before the release, s, >= 0 [0.5]
//   leak_rate_per_s             [cup0, cup1] leak of each cup's seal, 1/s, >= 0 [[0, 0]]
// The physics and the state machine: libs/gripper_sim/include/vacgrasp/gripper_sim/vacuum_gripper.hpp.
#include <vacgrasp/component.hpp>
#include <vacgrasp/gripper_sim/vacuum_gripper.hpp>

#include <algorithm>
#include <chrono>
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

vg::GripperState to_msg(gs::GripperState s) {
  switch (s) {
    case gs::GripperState::kIdle: return vg::GRIPPER_IDLE;
    case gs::GripperState::kEvacuating: return vg::GRIPPER_EVACUATING;
    case gs::GripperState::kHolding: return vg::GRIPPER_HOLDING;
    case gs::GripperState::kReleased: return vg::GRIPPER_RELEASED;
    case gs::GripperState::kFault: return vg::GRIPPER_FAULT;
  }
  return vg::GRIPPER_FAULT;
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
                    " s, timeout " + std::to_string(p.evacuation_timeout_s) + " s");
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
    const auto accepted = gripper_.command(*pick);
    if (accepted == gs::VacuumGripper::Accepted::kReplacedWaiting)
      ctx_.log().info("grasp command seq " + std::to_string(command.header().seq()) +
                      " replaces the one waiting for the current pick to end");
    report_fault_once();
  }

  void tick() {
    advance();
    report_fault_once();
    const gs::GripperStatus s = gripper_.status();
    const bool changed = !published_any_ || s.state != last_.state || s.fault_code != last_.fault_code ||
                         s.fault_text != last_.fault_text || s.commanded_level != last_.commanded_level;
    if (on_change_ && !changed) return;
    fill(s);
    out_.publish(message_);
    last_ = s;
    published_any_ = true;
  }

  void report_fault_once() {
    const gs::GripperStatus s = gripper_.status();
    if (s.state == gs::GripperState::kFault && s.fault_text != logged_fault_) ctx_.log().warn("FAULT: " + s.fault_text);
    logged_fault_ = s.state == gs::GripperState::kFault ? s.fault_text : std::string();
  }

  void fill(const gs::GripperStatus& s) {
    message_.header().stamp(ctx_.now());
    message_.header().source_stamp(to_time(s.source_stamp_ns));
    message_.header().frame_id("gripper");
    message_.header().seq(seq_++);
    message_.state(to_msg(s.state));
    message_.commanded_level(s.commanded_level);
    message_.commanded_pressure_bar(s.commanded_pressure_bar);
    message_.cup_pressure_bar(s.cup_pressure_bar);
    message_.seal_ok(s.seal_ok);
    message_.part_present(s.part_present);
    message_.fault_code(static_cast<std::uint32_t>(s.fault_code));
    message_.fault_text(s.fault_text);
  }

  vacgrasp::Context& ctx_;
  double rate_hz_;
  bool on_change_;
  gs::VacuumGripper gripper_;
  vacgrasp::Output<vg::VacuumStatus>& out_;
  std::optional<std::int64_t> last_step_ns_;  // graph clock of the last model step
  gs::GripperStatus last_;
  bool published_any_ = false;
  std::string logged_fault_;
  std::uint64_t seq_ = 0;
  vg::VacuumStatus message_;  // reused between ticks
};

}  // namespace

VACGRASP_PLUGIN(VacuumGripperSim, "vacuum_gripper_sim",
                "Simulated two-cup vacuum gripper: picks the commanded grasp, publishes VacuumStatus")
