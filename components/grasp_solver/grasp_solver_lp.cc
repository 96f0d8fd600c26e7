// grasp_solver_lp: the two-cup grasp with exact LPs in a structured yaw search.
#include "grasp_solver_component.hpp"

namespace {
class GraspSolverLp : public vacgrasp::grasp_planner::GraspSolverComponent {
 public:
  explicit GraspSolverLp(vacgrasp::Context& ctx) : GraspSolverComponent(ctx, "lp") {}
};
}  // namespace

VACGRASP_PLUGIN(GraspSolverLp, "grasp_solver_lp",
                "Two-cup vacuum grasp per object (exact LP in a structured pose search): ObjectEstimate -> GraspCommand")
