// The component class both grasp solver plugins instantiate; they differ only
// by the solver name (grasp_solver_lp.cc, grasp_solver_ipopt.cc).
//
// Input ports:  objects (vg::ObjectEstimate)
// Output ports: grasps  (vg::GraspCommand), one Grasp per object, ranked, frame "rcs"
// Parameters: see vacgrasp/grasp_planner/grasp_planner.hpp (read_config).
#pragma once

#include <memory>
#include <string>

#include <vacgrasp/component.hpp>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>

namespace vacgrasp::grasp_planner {

class GraspSolverComponent : public Component {
 public:
  GraspSolverComponent(Context& ctx, const std::string& solver_name)
      : ctx_(ctx),
        config_(read_config(ctx.params())),
        solver_(grasp::make_solver(solver_name)),
        out_(ctx.output<vg::GraspCommand>("grasps")) {
    ctx.input<vg::ObjectEstimate>("objects", [this](const vg::ObjectEstimate& in) { on_objects(in); });
  }

  void start() override {
    ctx_.log().info("solver " + solver_->name() + ", gripper '" + config_.gripper.description + "', pick order " +
                    config_.pick_order);
  }

 private:
  void on_objects(const vg::ObjectEstimate& in) {
    std::vector<std::string> notes;
    vg::GraspCommand cmd = plan_grasps(in, config_, *solver_, &notes);
    for (const std::string& note : notes) ctx_.log().info(note);
    cmd.header().stamp(ctx_.now());
    cmd.header().seq(seq_++);
    out_.publish(cmd);
  }

  Context& ctx_;
  PlannerConfig config_;
  std::unique_ptr<grasp::GraspSolver> solver_;
  Output<vg::GraspCommand>& out_;
  std::uint64_t seq_ = 0;
};

}  // namespace vacgrasp::grasp_planner
