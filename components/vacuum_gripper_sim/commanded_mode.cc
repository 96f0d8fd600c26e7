// vacuum_gripper_sim, commanded mode: see commanded_mode.hpp.
#include "commanded_mode.hpp"

#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/gripper_sim/commanded_gripper.hpp>
#include <vacgrasp/gripper_sim/messages.hpp>
#include <vacgrasp/synthetic/synthetic_camera.hpp>

#include <optional>

namespace vacgrasp::gripper_sim {
namespace {

vg::Time to_time(std::int64_t ns) { return Context::to_time(ns); }

class CommandedMode : public Component {
 public:
  CommandedMode(Context& ctx, const GripperParameters& pressure, double rate_hz)
      : ctx_(ctx), out_(ctx.output<vg::VacuumStatus>("status")), placed_out_(ctx.output<vg::GripperCommand>("placed")) {
    const Params& p = ctx.params();
    grasp::GripperConfig gripper;
    try {
      gripper = grasp::parse_gripper_file(p.require_path("gripper_file"));
    } catch (const std::exception& e) {
      p.fail("gripper_file", e.what());
    }
    JudgeParameters judge;
    judge.cup_radius_m = gripper.gripper.cup_radius_m;
    judge.cup_distance_m = gripper.gripper.cup_distance_m;
    judge.min_contact_force_n = gripper.gripper.min_contact_force_n;
    judge.contact_model = p.get_string("contact_model", "ring", {"point", "ring"}) == "point" ? grasp::ContactModel::point
                                                                                            : grasp::ContactModel::ring;
    judge.height_tolerance_m = p.get_double("height_tolerance_m", judge.height_tolerance_m, Bounds::positive());
    judge.lip_compliance_m = p.get_double("lip_compliance_m", judge.lip_compliance_m, Bounds::non_negative());
    judge.max_seal_tilt_deg = p.get_double("max_seal_tilt_deg", judge.max_seal_tilt_deg, Bounds::between(0, 60));
    friction_ = p.get_double("friction", gripper.gripper.friction, Bounds::positive());
    const double unsealed = p.get_double("unsealed_leak_per_s", 50.0, Bounds::non_negative());
    const bool truth_port = !ctx.bound_topics("truth").empty();
    std::vector<TrueObject> world;
    if (p.has("scene_file")) {
      if (truth_port) p.fail("scene_file", "give scene_file or bind the truth input, not both");
      const std::string cell_file = p.get_path("cell_file", "");
      Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
      try {
        if (!cell_file.empty()) T = synthetic::load_cell_extrinsic(cell_file);
      } catch (const synthetic::SceneError& e) {
        p.fail("cell_file", e.what());
      }
      try {
        world = world_from_scene(synthetic::load_scene(p.require_path("scene_file")), T, friction_);
      } catch (const synthetic::SceneError& e) {
        p.fail("scene_file", e.what());
      }
      scene_objects_ = world.size();
    } else if (!truth_port) {
      p.fail("", "commanded mode needs the true objects: give scene_file, or bind the truth input");
    } else if (p.has("cell_file")) {
      p.fail("cell_file", "only with scene_file (the truth message carries RCS poses)");
    }
    gripper_.emplace(pressure, judge, gripper.gripper.vacuum_levels, std::move(world), unsealed);
    ctx.input<vg::GripperCommand>("command", [this](const vg::GripperCommand& c) { on_command(c); });
    if (truth_port)
      ctx.input<vg::ObjectEstimate>("truth", [this](const vg::ObjectEstimate& t) {
        gripper_->set_world(world_from_truth(t, friction_));
      });
    ctx.every(1.0 / rate_hz, [this] { tick(); });
  }

  void start() override {
    ctx_.log().info("simulated gripper, commanded on its command input; the truth from " +
                    (scene_objects_ ? std::to_string(scene_objects_) + " scene object(s)" : std::string("the truth topic")) +
                    ", status on " + out_.topic());
  }

 private:
  void advance() {
    const std::int64_t now = ctx_.now_ns();
    if (last_ns_) gripper_->step(std::max<std::int64_t>(0, now - *last_ns_) * 1e-9);
    last_ns_ = now;
  }

  void on_command(const vg::GripperCommand& c) {
    advance();
    const GripperAction a = from_message(c);
    gripper_->command(a);
    const GraspOutcome& o = gripper_->last_outcome();
    if (a.kind == GripperAction::kGrip && !o.seal.sealed)
      ctx_.log().info("job " + std::to_string(c.job_id()) + " attempt " + std::to_string(c.attempt()) +
                      ": no seal: " + o.seal.reason);
    if (a.kind == GripperAction::kLift && o.hold && !o.hold->holds)
      ctx_.log().info("job " + std::to_string(c.job_id()) + " attempt " + std::to_string(c.attempt()) +
                      ": dropped: " + o.hold->reason);
    for (int index : gripper_->take_placed()) {
      (void)index;
      placed_out_.publish(c);
    }
    publish();
  }

  void tick() {
    advance();
    gripper_->take_changed();
    publish();
  }

  void publish() {
    const GripperStatus s = gripper_->status();
    auto& m = message_;
    m.header().stamp(to_time(*last_ns_));
    m.header().source_stamp(to_time(s.source_stamp_ns));
    m.header().frame_id("gripper");
    m.header().seq(seq_++);
    to_message(s, m);
    out_.publish(m);
  }

  Context& ctx_;
  Output<vg::VacuumStatus>& out_;
  Output<vg::GripperCommand>& placed_out_;
  std::optional<CommandedGripper> gripper_;
  double friction_ = 0.5;
  std::size_t scene_objects_ = 0;
  std::optional<std::int64_t> last_ns_;
  std::uint64_t seq_ = 0;
  vg::VacuumStatus message_;
};

}  // namespace

std::unique_ptr<Component> make_commanded_mode(Context& ctx, const GripperParameters& pressure, double rate_hz) {
  return std::make_unique<CommandedMode>(ctx, pressure, rate_hz);
}

}  // namespace vacgrasp::gripper_sim
