// The commanded gripper on the true objects: see commanded_gripper.hpp.
#include <vacgrasp/gripper_sim/commanded_gripper.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace vacgrasp::gripper_sim {
namespace {

constexpr double kTimeEpsilonS = 1e-9;

std::string bar(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f bar", v);
  return buf;
}

}  // namespace

CommandedGripper::CommandedGripper(const GripperParameters& pressure, const JudgeParameters& judge,
                                   std::vector<grasp::VacuumLevel> levels, std::vector<TrueObject> world,
                                   double unsealed_leak_per_s)
    : p_(pressure), judge_(judge), levels_(std::move(levels)), world_(std::move(world)),
      unsealed_leak_per_s_(unsealed_leak_per_s) {
  validate(p_);
  if (!(unsealed_leak_per_s_ >= 0))
    throw ParameterError("unsealed_leak_per_s", "expected >= 0, got " + std::to_string(unsealed_leak_per_s_));
}

void CommandedGripper::set_world(std::vector<TrueObject> world) {
  for (auto& o : world)
    for (const auto& old : world_)
      if (old.index == o.index && old.removed) o.removed = true;
  world_ = std::move(world);
}

void CommandedGripper::enter(GripperState state) {
  if (state != state_) changed_ = true;
  state_ = state;
  time_in_state_s_ = 0.0;
}

void CommandedGripper::fault(FaultCode code, std::string text) {
  fault_code_ = code;
  fault_text_ = std::move(text);
  enter(GripperState::kFault);
  changed_ = true;
}

void CommandedGripper::command(const GripperAction& a) {
  object_id_ = a.object_id;
  source_stamp_ns_ = a.source_stamp_ns;
  switch (a.kind) {
    case GripperAction::kGrip: {
      fault_code_ = FaultCode::kNone;
      fault_text_.clear();
      lifted_ = false;
      dropped_ = false;
      outcome_ = {};
      const auto level = std::find_if(levels_.begin(), levels_.end(),
                                      [&](const grasp::VacuumLevel& l) { return l.name == a.level_name; });
      if (level == levels_.end() || !(a.pressure_bar > 0)) {
        valve_on_ = false;
        fault(FaultCode::kNoVacuumLevel, "GRIP with level '" + a.level_name + "' at " + bar(a.pressure_bar) +
                                             ": not a level of this gripper, or no pressure");
        return;
      }
      // The force a cup pulls scales with the vacuum it reaches; the level's
      // force is the one at its own pressure.
      level_force_n_ = level->force_n * a.pressure_bar / level->pressure_bar;
      commanded_level_ = a.level_name;
      commanded_pressure_bar_ = a.pressure_bar;
      valve_on_ = true;
      outcome_.seal = judge_seal(world_, a.cups_rcs, judge_);
      on_surface_ = outcome_.seal.cup_on_surface;
      enter(GripperState::kEvacuating);
      changed_ = true;
      return;
    }
    case GripperAction::kLift: {
      if (state_ != GripperState::kHolding) {
        fault(FaultCode::kNotHolding, std::string("LIFT while ") + state_name(state_) + ": no part held");
        return;
      }
      const double reached = std::min(pressure_bar_[0], pressure_bar_[1]);
      const double force = level_force_n_ * reached / commanded_pressure_bar_;
      outcome_.force_per_cup_n = force;
      const TrueObject& o = world_[static_cast<std::size_t>(outcome_.seal.object)];
      outcome_.hold = judge_hold(o, outcome_.seal.pose, force, a.lift_acceleration_mps2, a.tilt_rad, judge_);
      if (outcome_.hold->holds) {
        lifted_ = true;
        return;
      }
      dropped_ = true;
      on_surface_ = {false, false};  // the cups now suck air
      fault(FaultCode::kPartDropped, "part dropped during the lift: '" + o.name + "': " + outcome_.hold->reason);
      return;
    }
    case GripperAction::kRelease: {
      valve_on_ = false;
      commanded_level_.clear();
      commanded_pressure_bar_ = 0.0;
      if (lifted_ && !dropped_ && outcome_.seal.object >= 0) {
        world_[static_cast<std::size_t>(outcome_.seal.object)].removed = true;
        placed_.push_back(outcome_.seal.object);
      }
      lifted_ = false;
      if (state_ != GripperState::kIdle) enter(GripperState::kReleased);
      return;
    }
  }
}

void CommandedGripper::step(double dt_s) {
  if (!(dt_s >= 0) || !std::isfinite(dt_s)) throw std::invalid_argument("step: dt_s must be >= 0 and finite");
  for (int i = 0; i < kCupCount; ++i) {
    const double leak = p_.leak_rate_per_s[static_cast<std::size_t>(i)] + (on_surface_[static_cast<std::size_t>(i)] ? 0.0 : unsealed_leak_per_s_);
    const double tau = valve_on_ ? p_.evacuation_time_constant_s : p_.release_time_constant_s;
    const double k = 1.0 / tau + leak;
    const double target = valve_on_ ? (commanded_pressure_bar_ / tau) / k : 0.0;
    double& p = pressure_bar_[static_cast<std::size_t>(i)];
    p = target + (p - target) * std::exp(-k * dt_s);
  }
  time_in_state_s_ += dt_s;
  const auto near = [&](double v, double target) { return std::abs(v - target) <= p_.holding_tolerance_bar; };
  switch (state_) {
    case GripperState::kEvacuating:
      if (near(pressure_bar_[0], commanded_pressure_bar_) && near(pressure_bar_[1], commanded_pressure_bar_) &&
          on_surface_[0] && on_surface_[1]) {
        enter(GripperState::kHolding);
      } else if (time_in_state_s_ + kTimeEpsilonS >= p_.evacuation_timeout_s) {
        std::string why = outcome_.seal.reason.empty() ? "a leak" : "no seal: " + outcome_.seal.reason;
        fault(FaultCode::kEvacuationTimeout, "not holding after " + std::to_string(p_.evacuation_timeout_s).substr(0, 4) +
                                                 " s (cups at " + bar(pressure_bar_[0]) + ", " + bar(pressure_bar_[1]) +
                                                 " of " + bar(commanded_pressure_bar_) + "): " + why);
      }
      break;
    case GripperState::kReleased:
      if (near(pressure_bar_[0], 0.0) && near(pressure_bar_[1], 0.0)) enter(GripperState::kIdle);
      break;
    default:
      break;
  }
}

GripperStatus CommandedGripper::status() const {
  GripperStatus s;
  s.state = state_;
  s.commanded_level = valve_on_ ? commanded_level_ : "";
  s.commanded_pressure_bar = valve_on_ ? commanded_pressure_bar_ : 0.0;
  s.cup_pressure_bar = pressure_bar_;
  for (int i = 0; i < kCupCount; ++i)
    s.seal_ok[static_cast<std::size_t>(i)] =
        valve_on_ && on_surface_[static_cast<std::size_t>(i)] &&
        std::abs(pressure_bar_[static_cast<std::size_t>(i)] - commanded_pressure_bar_) <= p_.holding_tolerance_bar;
  s.part_present = state_ == GripperState::kHolding && s.seal_ok[0] && s.seal_ok[1];
  s.fault_code = fault_code_;
  s.fault_text = fault_text_;
  s.object_id = object_id_;
  s.source_stamp_ns = source_stamp_ns_;
  return s;
}

bool CommandedGripper::take_changed() {
  const bool c = changed_;
  changed_ = false;
  return c;
}

std::vector<int> CommandedGripper::take_placed() {
  std::vector<int> out;
  out.swap(placed_);
  return out;
}

}  // namespace vacgrasp::gripper_sim
