#include <vacgrasp/gripper_sim/messages.hpp>

namespace vacgrasp::gripper_sim {

vg::GripperState to_message(GripperState s) {
  switch (s) {
    case GripperState::kIdle: return vg::GRIPPER_IDLE;
    case GripperState::kEvacuating: return vg::GRIPPER_EVACUATING;
    case GripperState::kHolding: return vg::GRIPPER_HOLDING;
    case GripperState::kReleased: return vg::GRIPPER_RELEASED;
    case GripperState::kFault: return vg::GRIPPER_FAULT;
  }
  return vg::GRIPPER_FAULT;
}

void to_message(const GripperStatus& s, vg::VacuumStatus& m) {
  m.state(to_message(s.state));
  m.commanded_level(s.commanded_level);
  m.commanded_pressure_bar(s.commanded_pressure_bar);
  m.cup_pressure_bar(s.cup_pressure_bar);
  m.seal_ok(s.seal_ok);
  m.part_present(s.part_present);
  m.fault_code(static_cast<std::uint32_t>(s.fault_code));
  m.fault_text(s.fault_text);
}

GripperAction from_message(const vg::GripperCommand& c) {
  GripperAction a;
  a.kind = c.action() == vg::GRIPPER_GRIP ? GripperAction::kGrip
                                          : (c.action() == vg::GRIPPER_LIFT ? GripperAction::kLift : GripperAction::kRelease);
  for (std::size_t i = 0; i < 2; ++i) {
    const auto& v = c.cup_centers_rcs()[i];
    a.cups_rcs[i] = Eigen::Vector3d(v.x(), v.y(), v.z());
  }
  a.level_name = c.level_name();
  a.pressure_bar = c.pressure_bar();
  a.lift_acceleration_mps2 = c.lift_acceleration_mps2();
  a.tilt_rad = c.tilt_rad();
  a.object_id = c.object_id();
  a.source_stamp_ns = static_cast<std::int64_t>(c.header().source_stamp().sec()) * 1000000000 +
                      c.header().source_stamp().nanosec();
  return a;
}

}  // namespace vacgrasp::gripper_sim
