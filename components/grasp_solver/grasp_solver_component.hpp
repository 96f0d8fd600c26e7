// The component class both grasp solver plugins instantiate; they differ only
// by the solver name (grasp_solver_lp.cc, grasp_solver_ipopt.cc).
//
// Input ports:  objects (vg::ObjectEstimate)
// Output ports: grasps  (vg::GraspCommand), one Grasp per object, ranked, frame "rcs"
// Parameters: see vacgrasp/grasp_planner/grasp_planner.hpp (read_config), and
//   workers   threads that plan the objects of one estimate in parallel (default:
//             the machine's cores; 1 = one after the other on the executor thread).
//             The grasps are the same for any value (grasp_planner::ParallelPlanner).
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
        planner_(solver_name, static_cast<int>(ctx.params().get_int("workers", default_workers(),
                                                                     Bounds::between(1, 256)))),
        out_(ctx.output<vg::GraspCommand>("grasps")) {
    ctx.input<vg::ObjectEstimate>("objects", [this](const vg::ObjectEstimate& in) { on_objects(in); });
  }

  void start() override {
    ctx_.log().info("solver " + planner_.solver().name() + " on " + std::to_string(planner_.workers()) +
                    " worker(s), gripper '" + config_.gripper.description + "', pick order " + config_.pick_order);
  }

 private:
  void on_objects(const vg::ObjectEstimate& in) {
    std::vector<std::string> notes;
    vg::GraspCommand cmd = planner_.plan(in, config_, &notes);
    for (const std::string& note : notes) ctx_.log().info(note);
    cmd.header().stamp(ctx_.now());
    cmd.header().seq(seq_++);
    out_.publish(cmd);
  }

  Context& ctx_;
  PlannerConfig config_;
  ParallelPlanner planner_;
  Output<vg::GraspCommand>& out_;
  std::uint64_t seq_ = 0;
};

}  // namespace vacgrasp::grasp_planner
