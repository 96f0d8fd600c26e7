// grasp_solver_ipopt: the two-cup grasp as one nonlinear programme in Ipopt.
#include "grasp_solver_component.hpp"

namespace {
class GraspSolverIpopt : public vacgrasp::grasp_planner::GraspSolverComponent {
 public:
  explicit GraspSolverIpopt(vacgrasp::Context& ctx) : GraspSolverComponent(ctx, "ipopt") {}
};
}  // namespace

VACGRASP_PLUGIN(GraspSolverIpopt, "grasp_solver_ipopt",
                "Two-cup vacuum grasp per object (full NLP in Ipopt, multi-start): ObjectEstimate -> GraspCommand")
