// cell_controller: the pick cycle of a vacuum-gripper cell (libs/cell
// PickCycle; the cycle, states, codes and timing: docs/cell.md). Thin glue:
// every decision is the state machine's, fed with this component's inputs and
// the graph's clock (Context::now()).
//
//   trigger        (vg::CellTrigger,    /cell/trigger)     --> +-----------------+ --> status         (vg::CellStatus,     /cell/status)
//   cloud          (vg::PointCloud,     /camera/cloud)     --> |                 | --> gripper_command (vg::GripperCommand, /gripper/command)
//   objects        (vg::ObjectEstimate, /vacgrasp/objects) --> | cell_controller | --> camera_trigger (vg::CellTrigger,    /camera/trigger)
//   grasps         (vg::GraspCommand,   /vacgrasp/grasps)  --> |                 |
//   gripper_status (vg::VacuumStatus,   /gripper/status)   --> +-----------------+
//
// Input ports:
//   trigger         CELL_CMD_TRIGGER starts a job (a trigger while busy is answered with
//                   CELL_CODE_TRIGGER_REJECTED), CELL_CMD_RESET aborts it (CELL_CODE_ABORTED)
//   cloud           only its header.stamp is used: the job takes the first frame stamped after the trigger
//   objects         the estimate of the job's frame (matched by header.source_stamp)
//   grasps          the GraspCommand of that estimate (matched by header.source_stamp)
//   gripper_status  seal, part present, faults of the commanded gripper
// Output ports:
//   status          one CellStatus per transition and per attempt outcome, and the current one every
//                   status_period_s; header.source_stamp = the job's frame stamp once taken
//   gripper_command GRIP (grasp pose, cups, level), LIFT (lift acceleration, tilt), RELEASE
//   camera_trigger  one CellTrigger per job, for a triggered camera (file_sensor / synthetic_sensor `trigger`)
// Parameters (defaults in brackets):
//   mode                  pick | vision: vision ends the job at CELL_PLANNED (a PLC-run cell) [pick]
//   max_attempts          attempts per job: next feasible grasp, then one level stronger, ... [3]
//   frame_timeout_s       trigger -> a frame after it, else CAMERA_SILENT [3]
//   plan_timeout_s        frame -> its estimate and grasps, else PERCEPTION_ERROR [10]
//   seal_timeout_s        GRIP -> both cups sealed, else the attempt fails NO_SEAL [1.5]
//   gripper_timeout_s     a command -> the first VacuumStatus after it, else GRIPPER_SILENT [1]
//   lift_time_s           the simulated lift and transfer, the part watched meanwhile [0.3]
//   place_timeout_s       RELEASE -> part released [1]
//   job_timeout_s         trigger -> the job's end, else JOB_TIMEOUT [30]
//   status_period_s       republish the current status; 0 off [1]
//   lift_acceleration_mps2  GRIPPER_LIFT load case [2]
//   tilt_deg              GRIPPER_LIFT tilt about the cup line during transfer [0]
//   gripper_file          config/grippers/*.yaml: its levels, for the retry one level stronger [none:
//                         retries go through the feasible grasps only]
//   trigger_period_s      > 0: trigger a job itself every this many seconds when idle (a demo, a soak
//                         test); 0: only the trigger input [0]
//   max_jobs              > 0: stop the process after this many jobs ended (with trigger_period_s) [0]
//   tick_period_s         how often timeouts are checked, s [0.02]
// Log: one line per job outcome (object, grasp, level, seal, held or dropped and why).
#include <vacgrasp/cell/pick_cycle.hpp>
#include <vacgrasp/component.hpp>

#include <cmath>
#include <cstdio>
#include <optional>

namespace {

namespace vc = vacgrasp::cell;
using vacgrasp::Bounds;

vc::CycleConfig read_config(const vacgrasp::Params& p) {
  vc::CycleConfig c;
  c.mode = p.get_string("mode", "pick", {"pick", "vision"}) == "vision" ? vc::Mode::kVision : vc::Mode::kPick;
  c.max_attempts = static_cast<int>(p.get_int("max_attempts", c.max_attempts, Bounds::between(1, 100)));
  c.frame_timeout_s = p.get_double("frame_timeout_s", c.frame_timeout_s, Bounds::positive());
  c.plan_timeout_s = p.get_double("plan_timeout_s", c.plan_timeout_s, Bounds::positive());
  c.seal_timeout_s = p.get_double("seal_timeout_s", c.seal_timeout_s, Bounds::positive());
  c.gripper_timeout_s = p.get_double("gripper_timeout_s", c.gripper_timeout_s, Bounds::positive());
  c.lift_time_s = p.get_double("lift_time_s", c.lift_time_s, Bounds::non_negative());
  c.place_timeout_s = p.get_double("place_timeout_s", c.place_timeout_s, Bounds::positive());
  c.job_timeout_s = p.get_double("job_timeout_s", c.job_timeout_s, Bounds::positive());
  c.status_period_s = p.get_double("status_period_s", c.status_period_s, Bounds::non_negative());
  c.lift_acceleration_mps2 = p.get_double("lift_acceleration_mps2", c.lift_acceleration_mps2, Bounds::non_negative());
  c.tilt_rad = p.get_double("tilt_deg", 0.0, Bounds::between(-90, 90)) * 3.14159265358979323846 / 180.0;
  const std::string gripper_file = p.get_path("gripper_file", "");
  if (!gripper_file.empty()) {
    // Only the levels: the gripper file's other keys are the planner's.
    const vacgrasp::Params g = vacgrasp::Params::from_yaml_file(gripper_file, "gripper_file");
    for (const vacgrasp::Params& l : g.children("vacuum_levels")) {
      vg::VacuumLevel v;
      v.name(l.require_string("name"));
      v.pressure_bar(l.require_double("pressure_bar", Bounds::positive()));
      v.force_n(l.require_double("force_n", Bounds::positive()));
      c.vacuum_levels.push_back(v);
    }
  }
  try {
    vc::validate(c);
  } catch (const std::invalid_argument& e) {
    p.fail("", e.what());
  }
  return c;
}

std::int64_t to_ns(const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); }

class CellController : public vacgrasp::Component {
 public:
  explicit CellController(vacgrasp::Context& ctx)
      : ctx_(ctx),
        cycle_(read_config(ctx.params())),
        trigger_period_s_(ctx.params().get_double("trigger_period_s", 0.0, Bounds::non_negative())),
        max_jobs_(static_cast<std::uint32_t>(ctx.params().get_int("max_jobs", 0, Bounds::non_negative()))),
        status_out_(ctx.output<vg::CellStatus>("status")),
        gripper_out_(ctx.output<vg::GripperCommand>("gripper_command")),
        camera_out_(ctx.output<vg::CellTrigger>("camera_trigger")) {
    const double tick_s = ctx.params().get_double("tick_period_s", 0.02, Bounds{0.0, 1.0, true, false});
    ctx.input<vg::CellTrigger>("trigger", [this](const vg::CellTrigger& t) { act(cycle_.on_trigger(t, now())); });
    ctx.input<vg::PointCloud>("cloud", [this](const vg::PointCloud& c) {
      act(cycle_.on_frame(to_ns(c.header().stamp()), now()));
    });
    ctx.input<vg::ObjectEstimate>("objects", [this](const vg::ObjectEstimate& e) {
      act(cycle_.on_estimate(e, now()));
    });
    ctx.input<vg::GraspCommand>("grasps", [this](const vg::GraspCommand& g) {
      if (cycle_.busy()) last_grasps_ = g;
      act(cycle_.on_grasps(g, now()));
    });
    ctx.input<vg::VacuumStatus>("gripper_status", [this](const vg::VacuumStatus& s) { act(cycle_.on_gripper(s, now())); });
    ctx.every(tick_s, [this] { act(cycle_.tick(now())); });
    if (trigger_period_s_ > 0) ctx.every(trigger_period_s_, [this] { self_trigger(); });
  }

  void start() override {
    const auto& c = cycle_.config();
    ctx_.log().info(std::string("cell controller, mode ") + (c.mode == vc::Mode::kVision ? "vision" : "pick") +
                    ", up to " + std::to_string(c.max_attempts) + " attempt(s) per job, " +
                    std::to_string(c.vacuum_levels.size()) + " vacuum level(s) for retries" +
                    (trigger_period_s_ > 0 ? ", a trigger every " + std::to_string(trigger_period_s_) + " s" : "") +
                    "; status on " + status_out_.topic());
    act(cycle_.tick(now()));  // the first status: the controller is there
  }

 private:
  std::int64_t now() const { return ctx_.now_ns(); }

  void self_trigger() {
    if (cycle_.busy() || (max_jobs_ > 0 && jobs_started_ >= max_jobs_)) return;
    vg::CellTrigger t;
    t.header().stamp(ctx_.now());
    t.header().frame_id("cell");
    t.command(vg::CELL_CMD_TRIGGER);
    t.request_id(++jobs_started_);
    act(cycle_.on_trigger(t, now()));
  }

  void act(const vc::Actions& a) {
    for (const auto& g : a.gripper) gripper_out_.publish(g);
    for (const auto& c : a.camera) camera_out_.publish(c);
    for (const auto& s : a.status) {
      status_out_.publish(s);
      if (s.code() == vg::CELL_CODE_TRIGGER_REJECTED) ctx_.log().warn(s.text());
      // Once per job: the periodic republish of an ended job is not another end.
      if ((s.state() == vg::CELL_DONE || s.state() == vg::CELL_FAILED) && s.job_id() != last_ended_job_) {
        last_ended_job_ = s.job_id();
        job_ended(s);
      }
    }
  }

  // One line per job outcome.
  void job_ended(const vg::CellStatus& s) {
    std::string line = "job " + std::to_string(s.job_id()) + " (request " + std::to_string(s.request_id()) + "): ";
    const auto attempts = cycle_.take_attempts();
    if (attempts.empty()) {
      line += std::string(s.state() == vg::CELL_DONE ? "DONE" : "FAILED") + " " + vc::code_name(s.code()) + ": " + s.text();
    } else {
      for (std::size_t i = 0; i < attempts.size(); ++i) {
        const auto& at = attempts[i];
        line += (i ? " | " : "") + std::string("object ") + std::to_string(at.object_id) + " " + grasp_text(at.object_id) +
                " level " + at.level_name + ": " +
                (at.code == vg::CELL_CODE_OK ? "sealed, held, placed" : std::string(vc::code_name(at.code)) + " (" + at.text + ")");
      }
      if (s.state() == vg::CELL_FAILED) line += " -> FAILED " + std::string(vc::code_name(s.code()));
    }
    if (s.state() == vg::CELL_DONE)
      ctx_.log().info(line);
    else
      ctx_.log().warn(line);
    ++jobs_ended_;
    if (max_jobs_ > 0 && jobs_ended_ >= max_jobs_)
      ctx_.request_shutdown(std::to_string(jobs_ended_) + " job(s) done (max_jobs): " + std::to_string(s.picks_ok()) +
                            " placed, " + std::to_string(s.picks_failed()) + " failed");
  }

  std::string grasp_text(std::uint32_t object_id) const {
    if (!last_grasps_) return "";
    for (const auto& g : last_grasps_->grasps()) {
      if (g.object_id() != object_id) continue;
      char buf[96];
      std::snprintf(buf, sizeof buf, "at (%.3f, %.3f, %.3f) m", g.tcp_in_rcs().position().x(), g.tcp_in_rcs().position().y(),
                    g.tcp_in_rcs().position().z());
      return buf;
    }
    return "";
  }

  vacgrasp::Context& ctx_;
  vc::PickCycle cycle_;
  double trigger_period_s_;
  std::uint32_t max_jobs_;
  std::uint32_t jobs_started_ = 0;
  std::uint32_t jobs_ended_ = 0;
  std::uint32_t last_ended_job_ = 0;
  vacgrasp::Output<vg::CellStatus>& status_out_;
  vacgrasp::Output<vg::GripperCommand>& gripper_out_;
  vacgrasp::Output<vg::CellTrigger>& camera_out_;
  std::optional<vg::GraspCommand> last_grasps_;
};

}  // namespace

VACGRASP_PLUGIN(CellController, "cell_controller",
                "The pick cycle: trigger -> frame after it -> plan -> grip, seal, lift, release, retries; CellStatus per transition")
