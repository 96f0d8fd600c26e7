// vacuum_gripper_sim in commanded mode (its `command` input bound): a cell
// controller commands GRIP / LIFT / RELEASE (vg::GripperCommand) and the
// simulator judges each grasp on the TRUE objects (libs/gripper_sim
// commanded_gripper.hpp, true_physics.hpp): the seal (both cup disks on the
// true top), the hold at the commanded level under the lift's acceleration and
// tilt, the drop and why. Levels come from the command only; the truth gives
// mass, COM, surface and (parameter) friction.
//
//   command (vg::GripperCommand) --> +--------------------+ --> status (vg::VacuumStatus)
//   truth (vg::ObjectEstimate)   --> | vacuum_gripper_sim | --> placed (vg::GripperCommand, optional)
//                                    +--------------------+
// Input ports:
//   command (vg::GripperCommand)  GRIP: move to the cups, vacuum on at level_name/pressure_bar;
//                                 LIFT: the load case (lift_acceleration_mps2, tilt_rad); RELEASE: vent
//   truth (vg::ObjectEstimate)    optional, the synthetic sensor's `truth` (poses in RCS); the world is
//                                 its latest message. Without it, scene_file gives the world.
// Output ports:
//   status (vg::VacuumStatus)     at rate_hz and at once after each command and each change of state
//                                 (header.stamp = now, source_stamp = the command's); fault_code 4:
//                                 no seal (the text says which cup and why), 5: dropped during the
//                                 lift (text "force: ..." or "moment: ..."), 6: LIFT without a part,
//                                 2: unknown level
//   placed (vg::GripperCommand)   optional: the RELEASE of each part that was lifted and released
//                                 (carried away); the synthetic sensor's `placed` input removes it
// Parameters (commanded mode):
//   gripper_file        config/grippers/*.yaml: cup radius and distance, levels (name -> force), friction
//   scene_file          config/scenes/*.yaml: the true objects (unless `truth` is bound)
//   cell_file           config/cells/*.yaml: T_rcs_ccs for scene_file (default identity)
//   friction            true cup-object friction [the gripper file's]
//   contact_model       point | ring: the true lip [ring]
//   height_tolerance_m  bellows stroke: how far from the true surface the cups still seal, m [0.005]
//   lip_compliance_m    bulge of a curved top under the lip that still seals, m [0.002]
//   max_seal_tilt_deg   how far a cup tilts to rest on a curved top, deg [15]
//   unsealed_leak_per_s leak of a cup that is not on the true surface, 1/s [50]
//   rate_hz, evacuation_time_constant_s, release_time_constant_s, holding_tolerance_bar,
//   evacuation_timeout_s, leak_rate_per_s: as in the grasps mode (hold_time_s, on_fault, publish unused)
#pragma once

#include <memory>

#include <vacgrasp/component.hpp>

namespace vacgrasp::gripper_sim {
struct GripperParameters;
std::unique_ptr<Component> make_commanded_mode(Context& ctx, const GripperParameters& pressure, double rate_hz);
}  // namespace vacgrasp::gripper_sim
