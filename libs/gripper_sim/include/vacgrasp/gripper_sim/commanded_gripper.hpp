// The simulated two-cup gripper driven by a cell controller's commands
// (GripperCommand: GRIP, LIFT, RELEASE) and judging each grasp on the TRUE
// objects (true_physics.hpp). The pressure model is VacuumGripper's (the
// same first-order evacuation and release, integrated exactly, the same
// leaks); a cup that is not on the true surface leaks unsealed_leak_per_s.
//
//   IDLE/RELEASED/FAULT --GRIP--> EVACUATING     valve on at the commanded level; the seal judged now
//   EVACUATING -> HOLDING                        both cups within holding_tolerance_bar (part present)
//   EVACUATING -> FAULT 4 (evacuation timeout)   not holding after evacuation_timeout_s: the text says why
//                                                (which cup is off the true surface, by how much)
//   HOLDING --LIFT--> HOLDING (lifted)           the hold judged on the truth at the force the cups pull
//              or --> FAULT 5 (part dropped)     text: "force: ..." or "moment: ...", part no longer present
//   any --RELEASE--> RELEASED -> IDLE            valve off; a part lifted and released is placed (removed
//                                                from the table: take_placed())
//   LIFT when not HOLDING -> FAULT 6; GRIP with an unknown level or no pressure -> FAULT 2.
// Pure model: no clock; step(dt_s) advances it.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <vacgrasp/grasp/problem.hpp>
#include <vacgrasp/gripper_sim/true_physics.hpp>
#include <vacgrasp/gripper_sim/vacuum_gripper.hpp>

namespace vacgrasp::gripper_sim {

struct GripperAction {
  enum Kind { kGrip, kLift, kRelease } kind = kGrip;
  std::array<Eigen::Vector3d, 2> cups_rcs{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  std::string level_name;
  double pressure_bar = 0.0;
  double lift_acceleration_mps2 = 0.0;
  double tilt_rad = 0.0;
  std::uint32_t object_id = 0;        // the controller's (perception's) id, carried to the status
  std::int64_t source_stamp_ns = 0;
};

// What the last grasp met (for logs and benchmarks).
struct GraspOutcome {
  SealJudgement seal;
  std::optional<HoldJudgement> hold;  // set by a LIFT
  double force_per_cup_n = 0.0;       // at the LIFT
};

class CommandedGripper {
 public:
  // levels: the gripper's vacuum levels (name -> force per cup at its pressure).
  // Throws ParameterError for a parameter out of range.
  CommandedGripper(const GripperParameters& pressure, const JudgeParameters& judge,
                   std::vector<grasp::VacuumLevel> levels, std::vector<TrueObject> world,
                   double unsealed_leak_per_s = 50.0);

  void command(const GripperAction& action);
  void step(double dt_s);

  GripperStatus status() const;
  GripperState state() const { return state_; }
  // True once per change of state (or of part_present) since the last call.
  bool take_changed();
  // World indices of the parts lifted and released since the last call.
  std::vector<int> take_placed();
  const GraspOutcome& last_outcome() const { return outcome_; }
  const std::vector<TrueObject>& world() const { return world_; }
  // A new truth (the sensor's): objects placed before stay removed (by index).
  void set_world(std::vector<TrueObject> world);

 private:
  void enter(GripperState state);
  void fault(FaultCode code, std::string text);

  GripperParameters p_;
  JudgeParameters judge_;
  std::vector<grasp::VacuumLevel> levels_;
  std::vector<TrueObject> world_;
  double unsealed_leak_per_s_;
  GripperState state_ = GripperState::kIdle;
  std::array<double, kCupCount> pressure_bar_{0.0, 0.0};
  std::array<bool, kCupCount> on_surface_{false, false};
  bool valve_on_ = false;
  bool lifted_ = false;
  bool dropped_ = false;
  double commanded_pressure_bar_ = 0.0;
  double level_force_n_ = 0.0;
  std::string commanded_level_;
  FaultCode fault_code_ = FaultCode::kNone;
  std::string fault_text_;
  std::uint32_t object_id_ = 0;
  std::int64_t source_stamp_ns_ = 0;
  double time_in_state_s_ = 0.0;
  bool changed_ = true;
  std::vector<int> placed_;
  GraspOutcome outcome_;
};

}  // namespace vacgrasp::gripper_sim
