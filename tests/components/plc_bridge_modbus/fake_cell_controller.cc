// fake_cell_controller (test plugin): plays the cell_controller's side of the
// contract (idl/CellTrigger.idl, idl/CellStatus.idl, issue 10) in vision mode,
// so the PLC bridge is tested before the real controller exists, and with the
// faults a real one would rarely show on demand.
//
// In:  trigger (vg::CellTrigger)
// Out: status (vg::CellStatus), grasps (vg::GraspCommand), objects (vg::ObjectEstimate),
//      gripper (vg::VacuumStatus)
// A trigger when idle starts job N+1: WAIT_FRAME at once; WAIT_PLAN after frame_delay_s
// (frame_stamp = header.source_stamp = then); after plan_delay_s more the ObjectEstimate
// and the GraspCommand of that frame, then PLANNED (code, object_count, grasp_seq).
// A trigger while busy: a status with CELL_CODE_TRIGGER_REJECTED and the rejected
// request_id. A reset aborts the job (IDLE, CELL_CODE_ABORTED). The current status is
// republished every 1 s with a fresh stamp (the contract's keep-alive).
// Parameters:
//   frame_delay_s, plan_delay_s      [0.05, 0.1]
//   code, object_count, grasp_count  the PLANNED result [0, 3, 3]
//   silent_request_ids               request ids whose job stops after WAIT_PLAN (the bridge times out)
//   stale_request_ids                request ids whose GraspCommand carries another frame's stamp
//   late_grasp_request_ids           request ids whose GraspCommand comes after PLANNED
//   old_frame_request_ids            request ids whose frame_stamp predates the trigger
//   failed_request_ids               request ids whose job ends CELL_FAILED, CELL_CODE_CAMERA_SILENT
//   reject_request_ids               request ids the controller rejects as if busy
#include <vacgrasp/component.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace {

using vacgrasp::Bounds;

std::vector<std::uint32_t> ids(const vacgrasp::Params& p, const std::string& name) {
  std::vector<std::uint32_t> out;
  for (double v : p.get_doubles(name, {})) out.push_back(static_cast<std::uint32_t>(v));
  return out;
}
bool has(const std::vector<std::uint32_t>& v, std::uint32_t id) { return std::find(v.begin(), v.end(), id) != v.end(); }

class FakeCellController : public vacgrasp::Component {
 public:
  explicit FakeCellController(vacgrasp::Context& ctx)
      : ctx_(ctx),
        frame_delay_ns_(static_cast<std::int64_t>(ctx.params().get_double("frame_delay_s", 0.05, Bounds::non_negative()) * 1e9)),
        plan_delay_ns_(static_cast<std::int64_t>(ctx.params().get_double("plan_delay_s", 0.1, Bounds::non_negative()) * 1e9)),
        code_(static_cast<std::int32_t>(ctx.params().get_int("code", 0))),
        object_count_(static_cast<std::uint32_t>(ctx.params().get_int("object_count", 3, Bounds::non_negative()))),
        grasp_count_(static_cast<std::uint32_t>(ctx.params().get_int("grasp_count", 3, Bounds::non_negative()))),
        silent_(ids(ctx.params(), "silent_request_ids")),
        stale_(ids(ctx.params(), "stale_request_ids")),
        late_grasp_(ids(ctx.params(), "late_grasp_request_ids")),
        old_frame_(ids(ctx.params(), "old_frame_request_ids")),
        failed_(ids(ctx.params(), "failed_request_ids")),
        reject_(ids(ctx.params(), "reject_request_ids")),
        status_out_(ctx.output<vg::CellStatus>("status")),
        grasps_out_(ctx.output<vg::GraspCommand>("grasps")),
        objects_out_(ctx.output<vg::ObjectEstimate>("objects")),
        gripper_out_(ctx.output<vg::VacuumStatus>("gripper")) {
    ctx.input<vg::CellTrigger>("trigger", [this](const vg::CellTrigger& t) { on_trigger(t); });
    ctx.every(0.005, [this] { step(); });
    ctx.every(1.0, [this] { publish_status(); });
  }

  void start() override {
    current_.state(vg::CELL_IDLE);
    publish_status();
    vg::VacuumStatus v;
    v.header().stamp(ctx_.now());
    v.header().frame_id("gripper");
    v.state(vg::GRIPPER_HOLDING);
    v.commanded_level("II");
    v.commanded_pressure_bar(0.8);
    v.cup_pressure_bar({0.781, 0.792});
    v.seal_ok({true, true});
    v.part_present(true);
    v.fault_code(0x10004);  // the low 16 bits reach the PLC
    gripper_out_.publish(v);
  }

 private:
  enum class Phase { kIdle, kWaitFrame, kWaitPlan, kSilent };

  void on_trigger(const vg::CellTrigger& t) {
    if (t.command() == vg::CELL_CMD_RESET) {
      phase_ = Phase::kIdle;
      current_.state(vg::CELL_IDLE);
      current_.code(vg::CELL_CODE_ABORTED);
      publish_status();
      return;
    }
    if (phase_ != Phase::kIdle || has(reject_, t.request_id())) {
      vg::CellStatus rejected = current_;
      rejected.request_id(t.request_id());
      rejected.code(vg::CELL_CODE_TRIGGER_REJECTED);
      rejected.text("trigger rejected: busy");
      publish(rejected);
      return;
    }
    current_ = vg::CellStatus();
    current_.job_id(++job_id_);
    current_.request_id(t.request_id());
    current_.state(vg::CELL_WAIT_FRAME);
    trigger_ns_ = ctx_.now_ns();
    phase_ = Phase::kWaitFrame;
    publish_status();
  }

  void step() {
    const std::int64_t now = ctx_.now_ns();
    if (phase_ == Phase::kWaitFrame && now - trigger_ns_ >= frame_delay_ns_) {
      frame_ns_ = has(old_frame_, current_.request_id()) ? trigger_ns_ - 200000000 : now;
      current_.state(vg::CELL_WAIT_PLAN);
      current_.frame_stamp(vacgrasp::Context::to_time(frame_ns_));
      phase_ = has(silent_, current_.request_id()) ? Phase::kSilent : Phase::kWaitPlan;
      publish_status();
    } else if (phase_ == Phase::kWaitPlan && now - trigger_ns_ >= frame_delay_ns_ + plan_delay_ns_) {
      phase_ = Phase::kIdle;
      if (has(failed_, current_.request_id())) {
        current_.state(vg::CELL_FAILED);
        current_.code(vg::CELL_CODE_CAMERA_SILENT);
        publish_status();
        return;
      }
      const bool late = has(late_grasp_, current_.request_id());
      publish_objects();
      if (!late) publish_grasps();
      current_.state(vg::CELL_PLANNED);
      current_.code(code_);
      current_.object_count(object_count_);
      current_.grasp_seq(grasp_seq_ - (late ? 0 : 1));
      publish_status();
      if (late) publish_grasps();
    }
  }

  void publish_objects() {
    vg::ObjectEstimate e;
    e.header().stamp(ctx_.now());
    e.header().frame_id("ccs");
    e.header().source_stamp(vacgrasp::Context::to_time(frame_ns_));
    e.table_found(true);
    for (std::uint32_t i = 0; i < object_count_; ++i) {
      vg::EstimatedObject o;
      o.id(i);
      o.mass_kg(0.544 + 0.1 * i);
      o.quality_flags(i == 1 ? (vg::QUALITY_MERGED_SUSPECTED | vg::QUALITY_FEW_POINTS) : 0);
      e.objects().push_back(o);
    }
    objects_out_.publish(e);
  }

  void publish_grasps() {
    vg::GraspCommand c;
    c.header().stamp(ctx_.now());
    c.header().frame_id("rcs");
    c.header().seq(grasp_seq_++);
    const bool stale = has(stale_, current_.request_id());
    c.header().source_stamp(vacgrasp::Context::to_time(stale ? frame_ns_ - 1000000 : frame_ns_));
    c.pick_order("highest_first");
    for (std::uint32_t i = 0; i < grasp_count_; ++i) {
      vg::Grasp g;
      g.object_id(i);
      g.rank(i);
      g.feasible(i != 2);
      if (i == 2) {
        g.reason("no vacuum level is strong enough");
        g.reject_flags(vg::REJECT_FORCE);
      }
      g.tcp_in_rcs().position().x(0.5 + 0.1 * i);
      g.tcp_in_rcs().position().y(-0.25);
      g.tcp_in_rcs().position().z(0.0123456);
      // 90 degrees about z: A = 90, B = 0, C = 0 ... then flipped about x for the tool (C = 180).
      const double h = std::sqrt(0.5);
      g.tcp_in_rcs().orientation().x(h);
      g.tcp_in_rcs().orientation().y(h);
      g.tcp_in_rcs().orientation().z(0);
      g.tcp_in_rcs().orientation().w(0);
      g.vacuum_force_min_n(5.2);
      g.has_vacuum_level(i != 2);
      if (i != 2) {
        g.vacuum_level().name("II");
        g.vacuum_level().pressure_bar(0.8);
        g.vacuum_level().force_n(8.0);
      }
      c.grasps().push_back(g);
    }
    grasps_out_.publish(c);
  }

  void publish_status() {
    vg::CellStatus s = current_;
    publish(s);
  }
  void publish(vg::CellStatus& s) {
    s.header().stamp(ctx_.now());
    s.header().frame_id("cell");
    s.header().seq(status_seq_++);
    s.header().source_stamp(s.frame_stamp());
    status_out_.publish(s);
  }

  vacgrasp::Context& ctx_;
  std::int64_t frame_delay_ns_, plan_delay_ns_;
  std::int32_t code_;
  std::uint32_t object_count_, grasp_count_;
  std::vector<std::uint32_t> silent_, stale_, late_grasp_, old_frame_, failed_, reject_;
  vacgrasp::Output<vg::CellStatus>& status_out_;
  vacgrasp::Output<vg::GraspCommand>& grasps_out_;
  vacgrasp::Output<vg::ObjectEstimate>& objects_out_;
  vacgrasp::Output<vg::VacuumStatus>& gripper_out_;
  vg::CellStatus current_;
  Phase phase_ = Phase::kIdle;
  std::uint32_t job_id_ = 0;
  std::int64_t trigger_ns_ = 0, frame_ns_ = 0;
  std::uint64_t grasp_seq_ = 100, status_seq_ = 0;
};

}  // namespace

VACGRASP_PLUGIN(FakeCellController, "fake_cell_controller",
                "Test plugin: the cell controller's side of /cell/trigger and /cell/status, in vision mode")
