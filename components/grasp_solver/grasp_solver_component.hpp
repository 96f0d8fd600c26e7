// The component class both grasp solver plugins instantiate; they differ only
// by the solver name (grasp_solver_lp.cc, grasp_solver_ipopt.cc).
//
// Input ports:  objects (vg::ObjectEstimate)
// Output ports: grasps  (vg::GraspCommand), one Grasp per object, ranked, frame "rcs"
// Parameters: see vacgrasp/grasp_planner/grasp_planner.hpp (read_config), and
//   workers       threads that plan the objects of one estimate in parallel (default:
//                 the machine's cores; 1 = one after the other on the executor thread,
//                 or on "plan-w0" with supersede).
//                 The grasps are the same for any value (grasp_planner::ParallelPlanner).
//   plan_first_n  0 (default): one GraspCommand per estimate, every object planned.
//                 N > 0: the next picks first: as soon as the pick order's first N
//                 grasps are certain, a GraspCommand of just those N (ranks 0..N-1,
//                 each exactly as in the complete command) is published, then the
//                 complete one (same header.source_stamp, next header.seq). A command
//                 with fewer grasps than its estimate has objects is such an early one
//                 (docs/components.md, "grasp_solver_lp / grasp_solver_ipopt").
//   supersede     true (default): with plan_first_n, a newer estimate supersedes the
//                 frame being planned once that frame's early command is out: the rest of
//                 it is given up (the planner's threads take no further object of it) and
//                 its complete command is never published; the new frame's early command
//                 is planned next. Planning then runs on a thread of the component
//                 ("plan-w0"), so the executor takes every estimate as it comes; an
//                 estimate still waiting when a newer one comes is skipped. A frame
//                 before its first command is never given up (every planned frame gets
//                 one, so nothing starves at any rate). Counted in the health report:
//                 superseded_frames, skipped_frames. false: every estimate planned to its
//                 end on the executor thread, as before. Why true: at camera rate the
//                 rest of a frame is stale once the next frame's estimate exists, and
//                 the robot acts on the early command (cell_controller plans on the first
//                 command of its frame; its retries take the complete one when it comes); planning it anyway costs the CPU the next frame
//                 needs. A frame planned before the next comes is never superseded, so
//                 below camera rate nothing changes.
//   rest_nice     10 (default; 0..19): with plan_first_n, the objects left once the early
//                 command is out are planned by a second pool of `workers` threads
//                 ("plan-r1"..) at this nice value, so the next frame's perception and early
//                 command (normal priority) come first and the rest takes the CPU they
//                 leave; 0: the rest on the same threads at normal priority. The grasps are
//                 the same. Why 10: CFS then gives the rest ~10 % of a core against one
//                 busy normal-priority thread, enough to finish a frame between two
//                 frames when perception leaves the CPU idle, not enough to delay it.
//   notes_log_period_s  the planner's notes (better poses the seal check rejected,
//                 suspected merged clusters: about one per object and frame) are
//                 logged as one summary line per period (default 10 s), not one
//                 line each; 0 logs every note.
#pragma once

#include <pthread.h>

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <vacgrasp/component.hpp>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>

namespace vacgrasp::grasp_planner {

class GraspSolverComponent : public Component {
 public:
  GraspSolverComponent(Context& ctx, const std::string& solver_name)
      : ctx_(ctx),
        config_(read_config(ctx.params())),
        planner_(solver_name,
                 static_cast<int>(ctx.params().get_int("workers", default_workers(), Bounds::between(1, 256))),
                 rest_nice_of(ctx.params())),
        first_n_(static_cast<std::size_t>(ctx.params().get_int("plan_first_n", 0, Bounds::between(0, 1000)))),
        notes_period_ns_(static_cast<std::int64_t>(
            ctx.params().get_double("notes_log_period_s", 10.0, Bounds::between(0.0, 86400.0)) * 1e9)),
        // Only where there is a rest to give up: without plan_first_n every frame is planned whole.
        supersede_(ctx.params().get_bool("supersede", true) && first_n_ > 0),
        out_(ctx.output<vg::GraspCommand>("grasps")) {
    ctx.input<vg::ObjectEstimate>("objects", [this](const vg::ObjectEstimate& in) { on_objects(in); });
  }

  ~GraspSolverComponent() override { end_planning_thread(); }

  void start() override {
    ctx_.log().info("solver " + planner_.solver().name() + " on " + std::to_string(planner_.workers()) +
                    " worker(s), gripper '" + config_.gripper.description + "', pick order " + config_.pick_order +
                    (first_n_ > 0 ? ", the first " + std::to_string(first_n_) + " grasp(s) published first" : "") +
                    (supersede_ ? ", a newer estimate supersedes the rest of a frame" : ""));
    if (!supersede_) return;
    ctx_.report_health("superseded_frames", 0);
    ctx_.report_health("skipped_frames", 0);
    planning_ = std::thread([this] { planning_loop(); });
  }

  void stop() override { end_planning_thread(); }

 private:
  // rest_nice, when there is a rest (plan_first_n > 0): else no second pool is started.
  static int rest_nice_of(Params& p) {
    const int nice = static_cast<int>(p.get_int("rest_nice", 10, Bounds::between(0, 19)));
    return p.get_int("plan_first_n", 0, Bounds::between(0, 1000)) > 0 ? nice : 0;
  }

  void on_objects(const vg::ObjectEstimate& in) {
    if (!supersede_) {
      plan_to_the_end(in);
      return;
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (waiting_) ctx_.report_health("skipped_frames", static_cast<double>(++skipped_));
      waiting_ = in;
      // The frame being planned (if any) is stale now; the planner honours
      // this only once that frame's first command is out.
      superseded_ = true;
    }
    wake_.notify_one();
  }

  void plan_to_the_end(const vg::ObjectEstimate& in) {
    std::vector<std::string> notes;
    vg::GraspCommand cmd = planner_.plan(in, config_, &notes, first_n_,
                                         [this](const vg::GraspCommand& first, std::size_t) { publish(first); });
    publish(cmd);
    log_notes(notes);
  }

  // supersede: the newest estimate, planned early command first; the rest
  // given up when a newer one comes meanwhile.
  void planning_loop() {
    // With the pool's "plan-w1".. (top -H; bench/e2e counts it as the solver's CPU).
    pthread_setname_np(pthread_self(), "plan-w0");
    for (;;) {
      vg::ObjectEstimate estimate;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stopping_ || waiting_; });
        if (stopping_) return;
        estimate = std::move(*waiting_);
        waiting_.reset();
        superseded_ = false;
      }
      try {
        std::vector<std::string> notes;
        const std::optional<vg::GraspCommand> cmd = planner_.plan_unless_superseded(
            estimate, config_, &notes, first_n_, [this](const vg::GraspCommand& first, std::size_t) { publish(first); },
            superseded_);
        if (cmd) {
          publish(*cmd);
          log_notes(notes);
        } else {
          ctx_.report_health("superseded_frames", static_cast<double>(++superseded_frames_));
        }
      } catch (const std::exception& e) {
        // As the executor contains a callback's exception: reported, and the next estimate is planned.
        ctx_.log().error("planning the estimate of source_stamp " + std::to_string(estimate.header().source_stamp().sec()) +
                         "." + std::to_string(estimate.header().source_stamp().nanosec()) + " failed: " + e.what());
      }
    }
  }

  void end_planning_thread() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      superseded_ = true;  // no rest of a frame keeps stop() waiting
    }
    wake_.notify_one();
    if (planning_.joinable()) planning_.join();
  }

  void publish(vg::GraspCommand cmd) {
    cmd.header().stamp(ctx_.now());
    cmd.header().seq(seq_++);
    out_.publish(cmd);
  }

  // One line per note would be ~600 lines/s at 30 fps with 20 objects: count
  // them and say, once per period, how many there were and the latest.
  void log_notes(const std::vector<std::string>& notes) {
    if (notes_period_ns_ <= 0) {
      for (const std::string& note : notes) ctx_.log().info(note);
      return;
    }
    ++estimates_;
    notes_ += notes.size();
    if (!notes.empty()) latest_note_ = notes.back();
    const std::int64_t now = ctx_.now_ns();
    if (window_start_ns_ < 0) window_start_ns_ = now;
    // The first estimate with notes is logged at once; then one summary per period.
    if (notes_ == 0 || (logged_once_ && now - window_start_ns_ < notes_period_ns_)) return;
    ctx_.log().info(std::to_string(notes_) + " planner note(s) over " + std::to_string(estimates_) +
                    " estimate(s) in the last " + std::to_string((now - window_start_ns_) / 1000000000) +
                    " s (better poses the seal check rejected, suspected merged clusters); latest: " + latest_note_);
    logged_once_ = true;
    window_start_ns_ = now;
    estimates_ = 0;
    notes_ = 0;
  }

  Context& ctx_;
  PlannerConfig config_;
  ParallelPlanner planner_;
  std::size_t first_n_ = 0;
  std::int64_t notes_period_ns_ = 0;
  bool supersede_ = true;
  Output<vg::GraspCommand>& out_;
  std::uint64_t seq_ = 0;
  std::int64_t window_start_ns_ = -1;
  std::size_t estimates_ = 0, notes_ = 0;
  bool logged_once_ = false;
  std::string latest_note_;
  // supersede: the estimate waiting for the planning thread, and its state.
  std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<vg::ObjectEstimate> waiting_;  // under mutex_
  bool stopping_ = false;                      // under mutex_
  std::atomic<bool> superseded_{false};        // a newer estimate came while this one was planned
  std::uint64_t superseded_frames_ = 0;        // planning thread
  std::uint64_t skipped_ = 0;                  // under mutex_
  std::thread planning_;
};

}  // namespace vacgrasp::grasp_planner
