// The simulated gripper's status and commands as topic messages
// (idl/VacuumStatus.idl, idl/GripperCommand.idl): one conversion for the
// component and the benchmark.
#pragma once

#include <vacgrasp/gripper_sim/commanded_gripper.hpp>
#include <vacgrasp/messages.hpp>

namespace vacgrasp::gripper_sim {

vg::GripperState to_message(GripperState state);
// Everything but the header (the caller stamps it).
void to_message(const GripperStatus& status, vg::VacuumStatus& out);
GripperAction from_message(const vg::GripperCommand& command);

}  // namespace vacgrasp::gripper_sim
