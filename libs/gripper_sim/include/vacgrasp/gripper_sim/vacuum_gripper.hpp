// A simulated two-cup vacuum gripper on one vacuum line: what the PLC or HMI
// of a cell sees of the real one (state, per-cup vacuum, seal, faults), so a
// cell can be integrated and each component tested before the hardware is wired.
//
// Pure model: no middleware, no clock. Time advances only through step(dt_s),
// so a run is exactly reproducible from its inputs and its time steps.
//
// Pressures are vacuum levels in bar, as in the gripper files and VacuumLevel:
// how far below ambient the air in a cup is (0 = ambient, larger = stronger).
//
// Physics, per cup i (p_i its vacuum, p_cmd the valve's commanded level, 0 when
// the valve is off):
//   valve on : dp_i/dt = (p_cmd - p_i) / evacuation_time_constant_s - leak_i * p_i
//   valve off: dp_i/dt = -p_i / release_time_constant_s - leak_i * p_i
// integrated exactly (exponentials), so the result does not depend on how a
// duration is cut into steps. A sealed cup (leak 0) reaches 1 - 1/e of p_cmd
// after one time constant; a leaking cup settles at p_cmd / (1 + leak_i * tau),
// below the commanded level.
//
// State machine (transitions are checked at the end of each step, as a
// controller scanning at the step rate would; at most one per step, plus the
// start of a waiting command):
//   IDLE --start_pick--> EVACUATING        valve on at the grasp's vacuum level
//   EVACUATING -> HOLDING                  both cups within holding_tolerance_bar of p_cmd
//   EVACUATING -> FAULT (evacuation timeout) not HOLDING after evacuation_timeout_s
//   HOLDING -> RELEASED                    after hold_time_s: valve off, part let go
//   RELEASED -> IDLE                       both cups back within holding_tolerance_bar of ambient
//   start_pick of an infeasible grasp, of one without a usable vacuum level, or
//   of a level weaker than the grasp's F_v,min -> FAULT at once (valve stays off)
//   FAULT --start_pick--> EVACUATING (or FAULT again): a new command is the reset
// A command that arrives while a pick is under way (EVACUATING, HOLDING,
// RELEASED) waits for the end of that pick; a newer one replaces a waiting one
// (a pick in progress is never aborted: that would drop the part). See command().
//
// Faults are latched events, not states a waiting command may skip over:
//   - on_fault kHold (the default): the FAULT stays until a new command (the
//     reset); a command that was waiting when the fault happened is older than
//     the fault and is dropped (counted), never started by the gripper itself.
//   - on_fault kNext: the waiting command starts at the step after the one that
//     entered FAULT, so the FAULT is the state for at least one step.
// Every state entered is recorded as a Transition (take_transitions()), also
// one entered and left between two reads of status() (an IDLE between a pick
// and the waiting one, a FAULT left by a new command at once), so a publisher
// can show the cell each of them.
#pragma once

#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <stdexcept>
#include <string>

namespace vacgrasp::gripper_sim {

constexpr int kCupCount = 2;

enum class GripperState { kIdle, kEvacuating, kHolding, kReleased, kFault };
// "IDLE", "EVACUATING", "HOLDING", "RELEASED", "FAULT".
const char* state_name(GripperState state);

// VacuumStatus.fault_code values.
enum class FaultCode : std::uint32_t {
  kNone = 0,
  kInfeasibleGrasp = 1,     // the commanded grasp says it is not feasible (text: its reason)
  kNoVacuumLevel = 2,       // the grasp carries no vacuum level, or one of pressure <= 0
  kLevelTooWeak = 3,        // the level's force per cup is below the grasp's F_v,min
  kEvacuationTimeout = 4,   // the holding pressure was not reached in evacuation_timeout_s
  // CommandedGripper (commanded_gripper.hpp) only:
  kPartDropped = 5,         // the true object fell off the cups during the lift (text: force or moment)
  kNotHolding = 6,          // LIFT without a held part
};

// What the gripper does with the command that was waiting when it faulted.
enum class FaultPolicy {
  kHold,  // drop it (counted): stay in FAULT until a new command
  kNext,  // start it at the next step (the FAULT lasts one step)
};
// "hold", "next".
const char* fault_policy_name(FaultPolicy policy);

struct GripperParameters {
  // How fast a sealed cup's vacuum follows the valve, seconds: the ejector's
  // flow against the volume of cup, hose and line. Typical 0.05-0.3 s.
  double evacuation_time_constant_s = 0.1;
  // How fast the vacuum falls when the valve closes and the blow-off opens,
  // seconds. Typical 0.02-0.1 s.
  double release_time_constant_s = 0.05;
  // A cup holds when its vacuum is within this of the commanded level, bar:
  // the vacuum switch's hysteresis. Also the "back at ambient" threshold of
  // the release. Typical 0.01-0.05 bar.
  double holding_tolerance_bar = 0.02;
  // Longest evacuation before the controller gives up (leak, missing part),
  // seconds. Typical 0.5-2 s: several time constants.
  double evacuation_timeout_s = 1.0;
  // How long the part is held before the release (the transfer move), seconds.
  double hold_time_s = 0.5;
  // Leak of each cup, per second: the fraction of its vacuum lost per second
  // through a seal that is not tight (a rough or curved surface, a torn lip).
  // 0 = tight seal. A cup settles at p_cmd / (1 + leak * tau); it holds only if
  // that is within holding_tolerance_bar of p_cmd.
  std::array<double, kCupCount> leak_rate_per_s{0.0, 0.0};
  // What a fault does to the command waiting for the pick that faulted.
  FaultPolicy on_fault = FaultPolicy::kHold;
};

// A parameter out of its range. what() is "<field>: <problem>", e.g.
// "hold_time_s: expected >= 0, got -1"; problem() is the part after the name.
class ParameterError : public std::invalid_argument {
 public:
  ParameterError(std::string field, std::string problem);
  const std::string& field() const { return field_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string field_;
  std::string problem_;
};

// Throws ParameterError for the first parameter out of range.
void validate(const GripperParameters& parameters);

// One grasp to pick, as the simulated controller needs it (the component fills
// it from the GraspCommand's chosen Grasp).
struct PickRequest {
  std::uint32_t object_id = 0;
  bool feasible = true;
  std::string reason;               // why it is not feasible
  bool has_vacuum_level = true;
  std::string level_name;           // VacuumLevel.name
  double level_pressure_bar = 0.0;  // VacuumLevel.pressure_bar: the commanded vacuum
  double level_force_n = 0.0;       // VacuumLevel.force_n, per cup
  double required_force_n = 0.0;    // Grasp.vacuum_force_min_n (F_v,min), per cup
  std::int64_t source_stamp_ns = 0; // carried to GripperStatus untouched (end-to-end tracing)
};

// Everything VacuumStatus carries besides its header.
struct GripperStatus {
  GripperState state = GripperState::kIdle;
  std::string commanded_level;               // empty while the valve is off
  double commanded_pressure_bar = 0.0;       // 0 while the valve is off
  std::array<double, kCupCount> cup_pressure_bar{0.0, 0.0};
  std::array<bool, kCupCount> seal_ok{false, false};  // valve on and cup within tolerance of p_cmd
  bool part_present = false;                 // HOLDING: both cups hold the part
  FaultCode fault_code = FaultCode::kNone;
  std::string fault_text;                    // empty when fault_code is kNone
  std::uint32_t object_id = 0;               // of the current (or last) pick
  std::int64_t source_stamp_ns = 0;          // of the current (or last) pick's request
};

// A state entered, with the status at that moment.
struct Transition {
  double time_s = 0.0;        // model time when it was entered (VacuumGripper::time_s())
  GripperStatus status;       // status() right after it was entered
  // kFault only: the fault's number since construction (1, 2, ...), and the
  // command that was waiting and was dropped by it (on_fault kHold).
  std::uint64_t fault_number = 0;
  bool dropped_waiting_command = false;
  std::uint32_t dropped_object_id = 0;
};

// Since construction.
struct GripperCounters {
  std::uint64_t faults = 0;                     // FAULTs entered
  std::uint64_t commands_dropped_on_fault = 0;  // waiting commands dropped by a fault (on_fault kHold)
  std::uint64_t commands_replaced = 0;          // waiting commands replaced by a newer one
  std::uint64_t transitions_lost = 0;           // not taken before the queue was full (kMaxTransitions)
};

class VacuumGripper {
 public:
  // Transitions kept until take_transitions(); older ones are dropped (counted).
  static constexpr std::size_t kMaxTransitions = 256;

  // Throws ParameterError (see validate()).
  explicit VacuumGripper(const GripperParameters& parameters);

  // What command() did with a request.
  enum class Accepted {
    kStarted,           // the pick started now (or faulted now: see status())
    kQueued,            // a pick is under way; this one starts when it ends
    kReplacedWaiting,   // as kQueued, and the request that was waiting is dropped
  };
  // A new pick command: starts it when the gripper is IDLE or in FAULT (a
  // command is the reset of a fault; it replaces a command still waiting
  // there, on_fault kNext), else keeps it as the next pick (one waiting at
  // most: the newest wins).
  Accepted command(const PickRequest& request);

  // Advances the model by dt_s seconds (>= 0, finite; else std::invalid_argument).
  // A waiting command starts at the end of the step that ends a pick (IDLE),
  // or, on_fault kNext, at the end of the step after the one that faulted.
  void step(double dt_s);

  // The states entered since the last call, oldest first (see Transition).
  std::deque<Transition> take_transitions();
  GripperCounters counters() const { return counters_; }

  GripperStatus status() const;
  GripperState state() const { return state_; }
  double cup_pressure_bar(int cup) const { return pressure_bar_.at(static_cast<std::size_t>(cup)); }
  // EVACUATING, HOLDING or RELEASED: a pick is under way.
  bool busy() const;
  bool has_waiting_command() const { return waiting_.has_value(); }
  // Model time: the sum of every dt_s so far.
  double time_s() const { return time_s_; }
  // Time since the current state was entered.
  double time_in_state_s() const { return time_in_state_s_; }
  const GripperParameters& parameters() const { return parameters_; }

 private:
  void start(const PickRequest& request);
  void enter(GripperState state);
  void enter(GripperState state, Transition transition);  // fault data filled in
  void fault(FaultCode code, std::string text);
  void valve_off();
  bool within(double pressure_bar, double target_bar) const;

  GripperParameters parameters_;
  GripperState state_ = GripperState::kIdle;
  std::array<double, kCupCount> pressure_bar_{0.0, 0.0};
  bool valve_on_ = false;
  double commanded_pressure_bar_ = 0.0;
  std::string commanded_level_;
  FaultCode fault_code_ = FaultCode::kNone;
  std::string fault_text_;
  std::uint32_t object_id_ = 0;
  std::int64_t source_stamp_ns_ = 0;
  std::optional<PickRequest> waiting_;
  std::deque<Transition> transitions_;
  GripperCounters counters_;
  // state_ was entered after the start of the last step() (reset there): a
  // FAULT entered by a step is left at a later one (on_fault kNext).
  bool entered_in_this_step_ = false;
  double time_s_ = 0.0;
  double time_in_state_s_ = 0.0;
};

}  // namespace vacgrasp::gripper_sim
