#include <vacgrasp/gripper_sim/vacuum_gripper.hpp>

#include <cmath>
#include <cstdio>
#include <utility>

namespace vacgrasp::gripper_sim {

namespace {

// Sums of many dt steps are not exact (100 x 0.01 != 1.0): a deadline counts
// as reached within this margin, so "after 1 s in steps of 10 ms" is step 100.
constexpr double kTimeEpsilonS = 1e-9;

std::string fixed(double value, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, value);
  return buf;
}

std::string number(double value) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

void require(bool ok, const char* field, const std::string& rule, double value) {
  if (!ok) throw ParameterError(field, "expected " + rule + ", got " + number(value));
}

void require_positive(const char* field, double value) { require(std::isfinite(value) && value > 0.0, field, "> 0", value); }

void require_non_negative(const char* field, double value) {
  require(std::isfinite(value) && value >= 0.0, field, ">= 0", value);
}

}  // namespace

const char* state_name(GripperState state) {
  switch (state) {
    case GripperState::kIdle: return "IDLE";
    case GripperState::kEvacuating: return "EVACUATING";
    case GripperState::kHolding: return "HOLDING";
    case GripperState::kReleased: return "RELEASED";
    case GripperState::kFault: return "FAULT";
  }
  return "?";
}

const char* fault_policy_name(FaultPolicy policy) {
  switch (policy) {
    case FaultPolicy::kHold: return "hold";
    case FaultPolicy::kNext: return "next";
  }
  return "?";
}

ParameterError::ParameterError(std::string field, std::string problem)
    : std::invalid_argument(field + ": " + problem), field_(std::move(field)), problem_(std::move(problem)) {}

void validate(const GripperParameters& p) {
  require_positive("evacuation_time_constant_s", p.evacuation_time_constant_s);
  require_positive("release_time_constant_s", p.release_time_constant_s);
  require_positive("holding_tolerance_bar", p.holding_tolerance_bar);
  require_positive("evacuation_timeout_s", p.evacuation_timeout_s);
  require_non_negative("hold_time_s", p.hold_time_s);
  for (int cup = 0; cup < kCupCount; ++cup) {
    const double leak = p.leak_rate_per_s[cup];
    if (!std::isfinite(leak) || leak < 0.0)
      throw ParameterError("leak_rate_per_s", "cup " + std::to_string(cup) + ": expected >= 0, got " + number(leak));
  }
}

VacuumGripper::VacuumGripper(const GripperParameters& parameters) : parameters_(parameters) { validate(parameters_); }

VacuumGripper::Accepted VacuumGripper::command(const PickRequest& request) {
  if (!busy()) {
    // Only in FAULT with on_fault kNext, before the step that starts it: this
    // newer command wins, as it would have while the pick was under way.
    if (waiting_) {
      waiting_.reset();
      ++counters_.commands_replaced;
    }
    start(request);
    return Accepted::kStarted;
  }
  const bool replaced = waiting_.has_value();
  if (replaced) ++counters_.commands_replaced;
  waiting_ = request;
  return replaced ? Accepted::kReplacedWaiting : Accepted::kQueued;
}

void VacuumGripper::step(double dt_s) {
  if (!std::isfinite(dt_s) || dt_s < 0.0)
    throw std::invalid_argument("VacuumGripper::step: dt_s: expected >= 0 and finite, got " + number(dt_s));

  // Exact solution of dp/dt = (target - p) / tau - leak * p over dt_s.
  const double tau = valve_on_ ? parameters_.evacuation_time_constant_s : parameters_.release_time_constant_s;
  const double target = valve_on_ ? commanded_pressure_bar_ : 0.0;
  for (int cup = 0; cup < kCupCount; ++cup) {
    const double rate = 1.0 / tau + parameters_.leak_rate_per_s[cup];
    const double settled = target / (tau * rate);
    pressure_bar_[cup] = settled + (pressure_bar_[cup] - settled) * std::exp(-rate * dt_s);
  }
  time_s_ += dt_s;
  time_in_state_s_ += dt_s;
  entered_in_this_step_ = false;

  switch (state_) {
    case GripperState::kEvacuating: {
      std::array<bool, kCupCount> held{};
      for (int cup = 0; cup < kCupCount; ++cup) held[cup] = within(pressure_bar_[cup], commanded_pressure_bar_);
      if (held[0] && held[1]) {
        enter(GripperState::kHolding);
      } else if (time_in_state_s_ >= parameters_.evacuation_timeout_s - kTimeEpsilonS) {
        std::string text = "evacuation timeout: holding pressure not reached within " +
                           fixed(parameters_.evacuation_timeout_s, 3) + " s:";
        std::string reached;
        for (int cup = 0; cup < kCupCount; ++cup) {
          const std::string where = " cup " + std::to_string(cup) + " at " + fixed(pressure_bar_[cup], 3) + " bar";
          if (held[cup]) {
            reached += ";" + where + " (held)";
          } else {
            text += where + ",";
          }
        }
        text += " commanded " + fixed(commanded_pressure_bar_, 3) + " bar, tolerance " +
                fixed(parameters_.holding_tolerance_bar, 3) + " bar" + reached +
                " (leak or no part under the cup)";
        fault(FaultCode::kEvacuationTimeout, std::move(text));
      }
      break;
    }
    case GripperState::kHolding:
      if (time_in_state_s_ >= parameters_.hold_time_s - kTimeEpsilonS) {
        valve_off();
        enter(GripperState::kReleased);
      }
      break;
    case GripperState::kReleased:
      if (within(pressure_bar_[0], 0.0) && within(pressure_bar_[1], 0.0)) enter(GripperState::kIdle);
      break;
    case GripperState::kIdle:
    case GripperState::kFault:
      break;
  }

  // The end of a pick starts the waiting one in the same step (the IDLE in
  // between is recorded as a transition). A FAULT is left only at a later
  // step (on_fault kNext; with kHold no command waits in FAULT), so it is the
  // state for one step at least.
  const bool may_start = state_ == GripperState::kIdle ||
                         (state_ == GripperState::kFault && !entered_in_this_step_ &&
                          parameters_.on_fault == FaultPolicy::kNext);
  if (may_start && waiting_) {
    const PickRequest next = std::move(*waiting_);
    waiting_.reset();
    start(next);
  }
}

std::deque<Transition> VacuumGripper::take_transitions() {
  std::deque<Transition> out;
  out.swap(transitions_);
  return out;
}

GripperStatus VacuumGripper::status() const {
  GripperStatus s;
  s.state = state_;
  s.commanded_level = valve_on_ ? commanded_level_ : std::string();
  s.commanded_pressure_bar = valve_on_ ? commanded_pressure_bar_ : 0.0;
  s.cup_pressure_bar = pressure_bar_;
  for (int cup = 0; cup < kCupCount; ++cup) s.seal_ok[cup] = valve_on_ && within(pressure_bar_[cup], commanded_pressure_bar_);
  s.part_present = state_ == GripperState::kHolding;
  s.fault_code = fault_code_;
  s.fault_text = fault_text_;
  s.object_id = object_id_;
  s.source_stamp_ns = source_stamp_ns_;
  return s;
}

bool VacuumGripper::busy() const {
  return state_ == GripperState::kEvacuating || state_ == GripperState::kHolding || state_ == GripperState::kReleased;
}

void VacuumGripper::start(const PickRequest& request) {
  object_id_ = request.object_id;
  source_stamp_ns_ = request.source_stamp_ns;
  fault_code_ = FaultCode::kNone;
  fault_text_.clear();
  const std::string object = "object " + std::to_string(request.object_id);
  if (!request.feasible) {
    fault(FaultCode::kInfeasibleGrasp, "grasp of " + object + " is not feasible: " +
                                           (request.reason.empty() ? std::string("(no reason given)") : request.reason));
    return;
  }
  if (!request.has_vacuum_level || !std::isfinite(request.level_pressure_bar) || request.level_pressure_bar <= 0.0) {
    fault(FaultCode::kNoVacuumLevel,
          "grasp of " + object + " has no usable vacuum level" +
              (request.has_vacuum_level ? " (level '" + request.level_name + "' at " +
                                              fixed(request.level_pressure_bar, 3) + " bar)"
                                        : std::string()));
    return;
  }
  // The solver picks force_n >= F_v,min; allow for its rounding only. Written
  // so that a NaN force on either side faults too.
  if (!(request.level_force_n >= request.required_force_n - 1e-9)) {
    fault(FaultCode::kLevelTooWeak, "vacuum level '" + request.level_name + "' gives " +
                                        fixed(request.level_force_n, 3) + " N per cup, below F_v,min " +
                                        fixed(request.required_force_n, 3) + " N per cup of " + object);
    return;
  }
  commanded_pressure_bar_ = request.level_pressure_bar;
  commanded_level_ = request.level_name;
  valve_on_ = true;
  enter(GripperState::kEvacuating);
}

void VacuumGripper::enter(GripperState state) { enter(state, Transition{}); }

void VacuumGripper::enter(GripperState state, Transition transition) {
  state_ = state;
  time_in_state_s_ = 0.0;
  entered_in_this_step_ = true;
  transition.time_s = time_s_;
  transition.status = status();
  if (transitions_.size() >= kMaxTransitions) {
    transitions_.pop_front();
    ++counters_.transitions_lost;
  }
  transitions_.push_back(std::move(transition));
}

void VacuumGripper::fault(FaultCode code, std::string text) {
  valve_off();
  fault_code_ = code;
  fault_text_ = std::move(text);
  Transition t;
  t.fault_number = ++counters_.faults;
  // The waiting command was sent before the fault: with kHold it is stale.
  if (waiting_ && parameters_.on_fault == FaultPolicy::kHold) {
    t.dropped_waiting_command = true;
    t.dropped_object_id = waiting_->object_id;
    waiting_.reset();
    ++counters_.commands_dropped_on_fault;
  }
  enter(GripperState::kFault, std::move(t));
}

void VacuumGripper::valve_off() {
  valve_on_ = false;
  commanded_pressure_bar_ = 0.0;
  commanded_level_.clear();
}

bool VacuumGripper::within(double pressure_bar, double target_bar) const {
  return std::abs(pressure_bar - target_bar) <= parameters_.holding_tolerance_bar + 1e-12;
}

}  // namespace vacgrasp::gripper_sim
