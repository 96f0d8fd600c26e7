// The simulated world a commanded gripper acts on: the TRUE objects (from a
// scene file or the synthetic sensor's `truth`), and the judgement of a grasp
// on them (MODEL.md section 3 on the true mass, COM, surface and friction):
//   - seal: both cup disks on the true top surface of one object, the cups at
//     its height (within the bellows' stroke), and on a curved top (a lying
//     cylinder or pipe) the surface under the lip within the lip's compliance;
//   - hold: at the force the cups really pull (the commanded level's force,
//     scaled by the vacuum reached), every load case of the lift (static,
//     lift acceleration, tilt about the cup line) has a solution of the
//     contact LP (grasp::min_vacuum_force), safety factor 1.
// Nothing here reads a plan: the levels come from the command, the physics
// from the truth, so a grasp planned on a wrong mass, COM or outline fails.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::synthetic {
struct Scene;
}
namespace vg {
class ObjectEstimate;
}

namespace vacgrasp::gripper_sim {

struct TrueObject {
  enum class Top {
    kFlat,      // a flat top: polygon_scs (box, standing cylinder)
    kCylinder,  // the top line of a lying cylinder or pipe: along SCS x, length_m long, radius_m
  };
  std::uint32_t index = 0;           // in the scene (or the truth message)
  std::string name;
  Top top = Top::kFlat;
  Eigen::Isometry3d T_rcs_scs = Eigen::Isometry3d::Identity();  // true surface frame in the robot frame
  std::vector<grasp::Vec2> polygon_scs;  // kFlat: the true top outline, convex, CCW
  double length_m = 0.0;             // kCylinder
  double radius_m = 0.0;             // kCylinder
  double mass_kg = 0.0;
  grasp::Vec3 com_scs_m;             // true centre of mass in SCS
  double friction = 0.5;             // cup-object friction
  bool removed = false;              // carried away (placed): no longer on the table
};

struct JudgeParameters {
  double cup_radius_m = 0.008;
  double cup_distance_m = 0.0392;
  // How far the cups may stop above or press below the true surface, along
  // its normal, and still seal: the bellows' stroke. Typical 3-8 mm.
  double height_tolerance_m = 0.005;
  // The largest bulge of a curved top under the lip that the lip bridges,
  // from the chord the (tilting) cup rests on: R - sqrt(R^2 - r^2) for a cup
  // centred on a cylinder of radius R (1.3 mm at R = 25 mm, r = 8 mm).
  // Typical 1-3 mm for a soft lip.
  double lip_compliance_m = 0.002;
  // How far a bellows cup tilts to rest on a curved top. Typical 10-20 deg.
  double max_seal_tilt_deg = 15.0;
  // The lip carries moments (a real lip); `point` is the paper's model.
  grasp::ContactModel contact_model = grasp::ContactModel::ring;
  double min_contact_force_n = 0.0;
};

// The objects of a scene (synthetic::compute_truth), in the robot frame.
std::vector<TrueObject> world_from_scene(const synthetic::Scene& scene, const Eigen::Isometry3d& T_rcs_ccs,
                                         double friction);
// The objects of the synthetic sensor's `truth` message (poses already in
// RCS). A zero-width top outline is the top line of a lying cylinder of
// radius dimensions_m.z / 2.
std::vector<TrueObject> world_from_truth(const vg::ObjectEstimate& truth, double friction);

struct SealJudgement {
  bool sealed = false;
  int object = -1;                   // index into the world of the object under the cups, -1 none
  std::array<bool, 2> cup_on_surface{false, false};
  grasp::SurfacePose pose;           // the cups' pose in that object's SCS
  std::string reason;                // why not sealed, with the numbers; "" when sealed
};
SealJudgement judge_seal(const std::vector<TrueObject>& world, const std::array<Eigen::Vector3d, 2>& cups_rcs,
                         const JudgeParameters& params);

struct HoldJudgement {
  bool holds = false;
  std::string cause;                 // "" | "force" (too weak) | "moment" (no contact forces resist it)
  double required_force_n = 0.0;     // F_v,min per cup on the truth (when the LP has a solution)
  double available_force_n = 0.0;
  std::string reason;                // why it drops, with the numbers
};
// tilt_rad: about the cup line (the worst axis for two cups).
HoldJudgement judge_hold(const TrueObject& object, const grasp::SurfacePose& pose, double force_per_cup_n,
                         double lift_acceleration_mps2, double tilt_rad, const JudgeParameters& params);

}  // namespace vacgrasp::gripper_sim
