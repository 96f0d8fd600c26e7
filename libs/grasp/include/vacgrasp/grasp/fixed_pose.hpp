// F_v,min for one fixed gripper pose: the linear programme of MODEL.md
// section 3 (force and moment balance per load case, N >= N_min, the friction
// pyramid in SCS axes, ring bounds; one F_v shared by every case).
//
// Because raising F_v by some amount and every N_i by the same amount leaves
// every cup force unchanged and only loosens the friction and ring bounds, the
// feasible F_v of a case form a half-line [F_k, inf); the shared F_v,min is
// max_k F_k. That is why the answer can name the case that needs most.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp {

// Same bits as GraspCommand.idl's REJECT_* constants.
enum RejectFlag : std::uint32_t {
  kRejectOffSurface = 1,
  kRejectNoSeal = 2,
  kRejectForce = 4,
  kRejectMoment = 8,
  kRejectNoSurface = 16,
};

struct CaseForce {
  bool feasible = false;
  double force_min_n = 0.0;   // F_v,min of this case alone, per cup
  std::string limited_by;     // what sets it (feasible) e.g. "lip contact of cup 2 (N >= N_min)"
  std::string reason;         // why no F_v works (infeasible)
  std::uint32_t reject_flags = 0;
};

struct FixedPoseForce {
  bool feasible = false;             // the LP has a solution
  double vacuum_force_min_n = 0.0;   // max over the cases (valid when feasible)
  int binding_case = -1;             // index of the case that needs the most
  std::vector<CaseForce> cases;
  std::string reason;                // when infeasible: the first failing case, with numbers
  std::uint32_t reject_flags = 0;
};

enum class LpBackend {
  clp,          // the LP solved by Clp (COIN-OR)
  glpk,         // the LP solved by GLPK
  // Exact reduction (docs/model.md): per case, the point model's LP is a
  // list of affine bounds on F_v (closed form); the ring model's is a
  // two-variable LP in (F_v, N_1 - N_2), solved exactly on its envelope.
  closed_form,
  automatic,    // closed_form
};

// Does not check that the cups lie on the surface (see geometry.hpp).
// `explain` false skips working out what limits the binding case (one LP
// fewer with Clp); `limited_by` then stays empty.
FixedPoseForce min_vacuum_force(const GraspProblem& problem, const SurfacePose& pose,
                                LpBackend backend = LpBackend::automatic, bool explain = true);

// Human label of case k: "load case 2 (tilt_x_deg 30)".
std::string case_label(const GraspProblem& problem, int k);

}  // namespace vacgrasp::grasp
