// The pick cycle state machine: see pick_cycle.hpp and docs/cell.md.
#include <vacgrasp/cell/pick_cycle.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace vacgrasp::cell {
namespace {

vg::Time to_time(std::int64_t ns) {
  vg::Time t;
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return t;
}

std::int64_t to_ns(const vg::Time& t) { return static_cast<std::int64_t>(t.sec()) * 1000000000 + t.nanosec(); }

std::string fixed(double v, int digits = 2) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void require(bool ok, const std::string& field, const std::string& expected, double got) {
  if (!ok) throw std::invalid_argument(field + ": expected " + expected + ", got " + fixed(got, 3));
}

bool is_end(vg::CellState s) { return s == vg::CELL_IDLE || s == vg::CELL_DONE || s == vg::CELL_FAILED; }

}  // namespace

void validate(const CycleConfig& c) {
  require(c.max_attempts >= 1, "max_attempts", ">= 1", c.max_attempts);
  const std::pair<const char*, double> positive[] = {
      {"frame_timeout_s", c.frame_timeout_s},     {"plan_timeout_s", c.plan_timeout_s},
      {"seal_timeout_s", c.seal_timeout_s},       {"gripper_timeout_s", c.gripper_timeout_s},
      {"place_timeout_s", c.place_timeout_s},     {"job_timeout_s", c.job_timeout_s}};
  for (const auto& [name, v] : positive) require(std::isfinite(v) && v > 0, name, "> 0", v);
  require(std::isfinite(c.lift_time_s) && c.lift_time_s >= 0, "lift_time_s", ">= 0", c.lift_time_s);
  require(std::isfinite(c.status_period_s) && c.status_period_s >= 0, "status_period_s", ">= 0 (0 = off)",
          c.status_period_s);
  require(std::isfinite(c.lift_acceleration_mps2) && c.lift_acceleration_mps2 >= 0, "lift_acceleration_mps2", ">= 0",
          c.lift_acceleration_mps2);
  require(std::isfinite(c.tilt_rad) && std::abs(c.tilt_rad) <= 1.5707963267948966, "tilt_rad", "within [-pi/2, pi/2]",
          c.tilt_rad);
}

void Actions::append(Actions other) {
  for (auto& s : other.status) status.push_back(std::move(s));
  for (auto& g : other.gripper) gripper.push_back(std::move(g));
  for (auto& c : other.camera) camera.push_back(std::move(c));
}

const char* state_name(vg::CellState state) {
  switch (state) {
    case vg::CELL_IDLE: return "IDLE";
    case vg::CELL_WAIT_FRAME: return "WAIT_FRAME";
    case vg::CELL_WAIT_PLAN: return "WAIT_PLAN";
    case vg::CELL_PLANNED: return "PLANNED";
    case vg::CELL_GRASPING: return "GRASPING";
    case vg::CELL_LIFTING: return "LIFTING";
    case vg::CELL_PLACING: return "PLACING";
    case vg::CELL_ATTEMPT_FAILED: return "ATTEMPT_FAILED";
    case vg::CELL_DONE: return "DONE";
    case vg::CELL_FAILED: return "FAILED";
  }
  return "?";
}

const char* code_name(std::int32_t code) {
  switch (code) {
    case vg::CELL_CODE_OK: return "OK";
    case vg::CELL_CODE_NO_OBJECT: return "NO_OBJECT";
    case vg::CELL_CODE_NO_FEASIBLE_GRASP: return "NO_FEASIBLE_GRASP";
    case vg::CELL_CODE_NO_TABLE: return "NO_TABLE";
    case vg::CELL_CODE_TRIGGER_REJECTED: return "TRIGGER_REJECTED";
    case vg::CELL_CODE_NO_SEAL: return "NO_SEAL";
    case vg::CELL_CODE_DROPPED: return "DROPPED";
    case vg::CELL_CODE_GRIPPER_FAULT: return "GRIPPER_FAULT";
    case vg::CELL_CODE_RETRIES_EXHAUSTED: return "RETRIES_EXHAUSTED";
    case vg::CELL_CODE_JOB_TIMEOUT: return "JOB_TIMEOUT";
    case vg::CELL_CODE_CAMERA_SILENT: return "CAMERA_SILENT";
    case vg::CELL_CODE_INTERNAL: return "INTERNAL";
    case vg::CELL_CODE_GRIPPER_SILENT: return "GRIPPER_SILENT";
    case vg::CELL_CODE_PERCEPTION_ERROR: return "PERCEPTION_ERROR";
    case vg::CELL_CODE_ABORTED: return "ABORTED";
  }
  return "UNKNOWN";
}

PickCycle::PickCycle(CycleConfig config) : config_(std::move(config)) {
  validate(config_);
  std::sort(config_.vacuum_levels.begin(), config_.vacuum_levels.end(),
            [](const vg::VacuumLevel& a, const vg::VacuumLevel& b) { return a.force_n() < b.force_n(); });
  status_.header().frame_id("cell");
  status_.state(vg::CELL_IDLE);
  status_.text("ready");
}

bool PickCycle::busy() const { return !is_end(status_.state()); }

std::vector<AttemptRecord> PickCycle::take_attempts() {
  std::vector<AttemptRecord> out;
  out.swap(attempts_);
  return out;
}

Actions PickCycle::transition(vg::CellState state, std::int32_t code, const std::string& text, std::int64_t now_ns) {
  status_.state(state);
  status_.code(code);
  status_.text(text);
  status_.header().stamp(to_time(now_ns));
  status_.header().seq(seq_++);
  status_.header().source_stamp(frame_ns_ ? to_time(*frame_ns_) : vg::Time{});
  status_.frame_stamp(frame_ns_ ? to_time(*frame_ns_) : vg::Time{});
  state_entered_ns_ = now_ns;
  last_publish_ns_ = now_ns;
  Actions a;
  a.status.push_back(status_);
  return a;
}

vg::GripperCommand PickCycle::gripper_command(vg::GripperAction action, std::int64_t now_ns) const {
  vg::GripperCommand c;
  c.header().stamp(to_time(now_ns));
  c.header().frame_id("rcs");
  c.header().source_stamp(frame_ns_ ? to_time(*frame_ns_) : vg::Time{});
  c.action(action);
  c.job_id(status_.job_id());
  c.attempt(status_.attempt());
  if (current_) {
    c.object_id(current_->grasp.object_id());
    c.tcp_in_rcs(current_->grasp.tcp_in_rcs());
    c.cup_centers_rcs(current_->grasp.cup_centers_rcs());
    c.level_name(current_->level.name());
    c.pressure_bar(current_->level.pressure_bar());
  }
  if (action == vg::GRIPPER_LIFT) {
    c.lift_acceleration_mps2(config_.lift_acceleration_mps2);
    c.tilt_rad(config_.tilt_rad);
  }
  return c;
}

Actions PickCycle::end_job(bool ok, std::int32_t code, const std::string& text, std::int64_t now_ns) {
  Actions a;
  if (gripper_engaged_) {  // never leave a part hanging or the vacuum on
    a.gripper.push_back(gripper_command(vg::GRIPPER_RELEASE, now_ns));
    gripper_engaged_ = false;
  }
  if (ok)
    status_.picks_ok(status_.picks_ok() + 1);
  else
    status_.picks_failed(status_.picks_failed() + 1);
  a.append(transition(ok ? vg::CELL_DONE : vg::CELL_FAILED, code, text, now_ns));
  return a;
}

Actions PickCycle::on_trigger(const vg::CellTrigger& trigger, std::int64_t now_ns) {
  if (trigger.command() == vg::CELL_CMD_RESET) {
    if (busy())
      return end_job(false, vg::CELL_CODE_ABORTED,
                     "job " + std::to_string(status_.job_id()) + " aborted by a reset (request " +
                         std::to_string(trigger.request_id()) + ") in " + state_name(status_.state()),
                     now_ns);
    frame_ns_.reset();
    return transition(vg::CELL_IDLE, vg::CELL_CODE_OK, "reset: ready", now_ns);
  }
  if (busy()) {
    // The running job goes on; this answer is not a transition of it.
    vg::CellStatus rejected = status_;
    rejected.request_id(trigger.request_id());
    rejected.code(vg::CELL_CODE_TRIGGER_REJECTED);
    rejected.text("trigger " + std::to_string(trigger.request_id()) + " rejected: job " +
                  std::to_string(status_.job_id()) + " (request " + std::to_string(status_.request_id()) +
                  ") is in " + state_name(status_.state()));
    rejected.header().stamp(to_time(now_ns));
    rejected.header().seq(seq_++);
    Actions a;
    a.status.push_back(std::move(rejected));
    return a;
  }
  status_.job_id(status_.job_id() + 1);
  status_.request_id(trigger.request_id());
  status_.attempt(0);
  status_.object_id(0);
  status_.object_count(0);
  status_.grasp_seq(0);
  trigger_ns_ = now_ns;
  frame_ns_.reset();
  estimate_.reset();
  grasps_.reset();
  pending_estimates_.clear();
  pending_grasps_.clear();
  candidates_.clear();
  next_candidate_ = 0;
  current_.reset();
  gripper_engaged_ = false;
  last_attempt_code_ = vg::CELL_CODE_OK;
  last_attempt_text_.clear();
  Actions a = transition(vg::CELL_WAIT_FRAME, vg::CELL_CODE_OK,
                         "job " + std::to_string(status_.job_id()) + ": waiting for a frame after the trigger", now_ns);
  vg::CellTrigger camera;
  camera.header().stamp(to_time(now_ns));
  camera.header().frame_id("cell");
  camera.header().seq(status_.job_id());
  camera.command(vg::CELL_CMD_TRIGGER);
  camera.request_id(trigger.request_id());
  a.camera.push_back(camera);
  return a;
}

Actions PickCycle::on_frame(std::int64_t frame_stamp_ns, std::int64_t now_ns) {
  if (status_.state() != vg::CELL_WAIT_FRAME || frame_stamp_ns <= trigger_ns_) return {};
  frame_ns_ = frame_stamp_ns;
  return transition(vg::CELL_WAIT_PLAN, vg::CELL_CODE_OK, "frame taken; waiting for its estimate and grasps", now_ns);
}

Actions PickCycle::on_estimate(const vg::ObjectEstimate& estimate, std::int64_t now_ns) {
  const std::int64_t src = to_ns(estimate.header().source_stamp());
  const vg::CellState s = status_.state();
  if ((s != vg::CELL_WAIT_FRAME && s != vg::CELL_WAIT_PLAN) || src <= trigger_ns_ || grasps_) return {};
  Actions a;
  if (s == vg::CELL_WAIT_FRAME) {
    a = on_frame(src, now_ns);  // the camera topic was not seen first: the estimate names the frame
  } else if (src < *frame_ns_) {
    return {};  // an estimate of an older frame (still after the trigger): not this job's
  }
  // Held, not taken as the job's: perception may skip the job's frame (it drops what it cannot keep
  // up with) and the solver may skip or supersede an estimate (supersede, queue `latest`), so the job
  // plans on the first frame after the trigger for which both an estimate and its grasps arrive.
  // Replacing one held estimate by the newest instead would never match a solver slower than the
  // camera: each GraspCommand would arrive for an estimate already replaced.
  hold(pending_estimates_, estimate);
  a.append(match_and_plan(now_ns));
  return a;
}

Actions PickCycle::on_grasps(const vg::GraspCommand& grasps, std::int64_t now_ns) {
  const vg::CellState s = status_.state();
  const std::int64_t src = to_ns(grasps.header().source_stamp());
  if (grasps_ && (s == vg::CELL_GRASPING || s == vg::CELL_LIFTING || s == vg::CELL_PLACING)) {
    adopt_complete_command(grasps);
    return {};
  }
  if ((s != vg::CELL_WAIT_FRAME && s != vg::CELL_WAIT_PLAN) || src <= trigger_ns_ || grasps_) return {};
  if (frame_ns_ && src < *frame_ns_) return {};
  hold(pending_grasps_, grasps);
  return match_and_plan(now_ns);
}

template <typename Message>
void PickCycle::hold(std::deque<Message>& pending, const Message& message) {
  // Bounded: a job waits at most plan_timeout_s, and a frame's estimate and grasps arrive within a
  // few frames of each other; beyond that the oldest is the least likely to be answered.
  constexpr std::size_t kMaxHeldPerTopic = 16;
  if (pending.size() == kMaxHeldPerTopic) pending.pop_front();
  pending.push_back(message);
}

Actions PickCycle::match_and_plan(std::int64_t now_ns) {
  for (const vg::GraspCommand& g : pending_grasps_) {
    const auto e = std::find_if(pending_estimates_.begin(), pending_estimates_.end(), [&](const vg::ObjectEstimate& x) {
      return to_ns(x.header().source_stamp()) == to_ns(g.header().source_stamp());
    });
    if (e == pending_estimates_.end()) continue;
    estimate_ = *e;
    grasps_ = g;
    frame_ns_ = to_ns(g.header().source_stamp());
    pending_estimates_.clear();
    pending_grasps_.clear();
    return try_plan(now_ns);
  }
  return {};
}

void PickCycle::adopt_complete_command(const vg::GraspCommand& grasps) {
  // A solver with plan_first_n publishes an early command of the next N picks, then the complete one
  // of the same frame (same source_stamp, more grasps; the first N exactly as in the early one). The
  // job started on the early one; the complete one gives its retries the other objects too, instead
  // of only the early N at stronger levels.
  if (to_ns(grasps.header().source_stamp()) != *frame_ns_ || grasps.grasps().size() <= grasps_->grasps().size())
    return;
  std::vector<std::pair<std::uint32_t, std::string>> tried;
  for (std::size_t i = 0; i < next_candidate_; ++i)
    tried.emplace_back(candidates_[i].grasp.object_id(), candidates_[i].level.name());
  grasps_ = grasps;
  status_.grasp_seq(grasps_->header().seq());
  build_candidates();
  // The candidates already tried go first, in the order they were tried, and next_candidate_ counts
  // them, so that none is tried twice.
  const auto is_tried = [&](const Candidate& c) {
    return std::find(tried.begin(), tried.end(), std::make_pair(c.grasp.object_id(), c.level.name())) != tried.end();
  };
  std::vector<Candidate> ordered;
  for (const auto& [object_id, level_name] : tried) {
    const auto it = std::find_if(candidates_.begin(), candidates_.end(), [&](const Candidate& c) {
      return c.grasp.object_id() == object_id && c.level.name() == level_name;
    });
    if (it != candidates_.end()) ordered.push_back(*it);
  }
  next_candidate_ = ordered.size();
  for (const Candidate& c : candidates_)
    if (!is_tried(c)) ordered.push_back(c);
  candidates_ = std::move(ordered);
}

void PickCycle::build_candidates() {
  candidates_.clear();
  next_candidate_ = 0;
  std::vector<const vg::Grasp*> feasible;
  for (const auto& g : grasps_->grasps())
    if (g.feasible() && g.has_vacuum_level()) feasible.push_back(&g);
  std::stable_sort(feasible.begin(), feasible.end(),
                   [](const vg::Grasp* a, const vg::Grasp* b) { return a->rank() < b->rank(); });
  const auto& levels = config_.vacuum_levels;
  for (std::size_t step = 0; step <= levels.size(); ++step) {
    for (const vg::Grasp* g : feasible) {
      if (step == 0) {
        candidates_.push_back({*g, g->vacuum_level()});
        continue;
      }
      // One level stronger per round: the configured level `step` above the planned one.
      const auto it = std::find_if(levels.begin(), levels.end(), [&](const vg::VacuumLevel& l) {
        return l.name() == g->vacuum_level().name();
      });
      if (it == levels.end()) continue;
      const std::size_t k = static_cast<std::size_t>(it - levels.begin()) + step;
      if (k < levels.size()) candidates_.push_back({*g, levels[k]});
    }
  }
}

Actions PickCycle::try_plan(std::int64_t now_ns) {
  if (!estimate_ || !grasps_) return {};
  const vg::ObjectEstimate& e = *estimate_;
  status_.object_count(static_cast<std::uint32_t>(e.objects().size()));
  status_.grasp_seq(grasps_->header().seq());
  if (!e.table_found() && e.status().rfind("malformed", 0) == 0)
    return end_job(false, vg::CELL_CODE_PERCEPTION_ERROR, "perception: " + e.status(), now_ns);
  std::int32_t code = vg::CELL_CODE_OK;
  std::string text;
  build_candidates();
  if (!e.table_found()) {
    code = vg::CELL_CODE_NO_TABLE;
    text = "no table: " + (e.status().empty() ? std::string("no plane found") : e.status());
  } else if (e.objects().empty()) {
    code = vg::CELL_CODE_NO_OBJECT;
    text = "no object on the table";
  } else if (candidates_.empty()) {
    code = vg::CELL_CODE_NO_FEASIBLE_GRASP;
    text = "no feasible grasp among " + std::to_string(e.objects().size()) + " object(s)";
    // Every object's reason, in rank order: an operator must see why each one was refused, not only
    // the first (a plannable-looking part beside a refused heavy one is the usual question).
    std::vector<const vg::Grasp*> refused;
    for (const auto& g : grasps_->grasps()) refused.push_back(&g);
    std::stable_sort(refused.begin(), refused.end(),
                     [](const vg::Grasp* a, const vg::Grasp* b) { return a->rank() < b->rank(); });
    constexpr std::size_t kMaxReasonsInText = 5;  // bounded: the text travels in every CellStatus
    for (std::size_t i = 0; i < refused.size() && i < kMaxReasonsInText; ++i) {
      text += (i == 0 ? ": object " : "; object ") + std::to_string(refused[i]->object_id()) + ": " +
              (refused[i]->reason().empty() ? std::string("no reason given") : refused[i]->reason());
    }
    if (refused.size() > kMaxReasonsInText)
      text += "; and " + std::to_string(refused.size() - kMaxReasonsInText) + " more";
  } else {
    text = std::to_string(e.objects().size()) + " object(s), " + std::to_string(candidates_.size()) +
           " candidate(s); first: object " + std::to_string(candidates_.front().grasp.object_id()) + " at level " +
           candidates_.front().level.name();
  }
  Actions a = transition(vg::CELL_PLANNED, code, text, now_ns);
  if (config_.mode == Mode::kVision || code != vg::CELL_CODE_OK) {
    a.append(end_job(code == vg::CELL_CODE_OK, code, text, now_ns));
    return a;
  }
  a.append(start_attempt(now_ns));
  return a;
}

Actions PickCycle::start_attempt(std::int64_t now_ns) {
  current_ = candidates_[next_candidate_++];
  status_.attempt(status_.attempt() + 1);
  status_.object_id(current_->grasp.object_id());
  Actions a = transition(vg::CELL_GRASPING, vg::CELL_CODE_OK,
                         "attempt " + std::to_string(status_.attempt()) + ": object " +
                             std::to_string(current_->grasp.object_id()) + " at level " + current_->level.name() +
                             " (" + fixed(current_->level.pressure_bar()) + " bar)",
                         now_ns);
  a.gripper.push_back(gripper_command(vg::GRIPPER_GRIP, now_ns));
  command_ns_ = now_ns;
  gripper_answered_ = false;
  gripper_engaged_ = true;
  return a;
}

Actions PickCycle::attempt_failed(std::int32_t code, const std::string& text, std::int64_t now_ns) {
  last_attempt_code_ = code;
  last_attempt_text_ = text;
  attempts_.push_back({status_.job_id(), status_.attempt(), status_.object_id(), current_->level.name(), code, text});
  Actions a = transition(vg::CELL_ATTEMPT_FAILED, code, "attempt " + std::to_string(status_.attempt()) + ": " + text,
                         now_ns);
  a.gripper.push_back(gripper_command(vg::GRIPPER_RELEASE, now_ns));  // vent before the next try
  gripper_engaged_ = false;
  const bool more = static_cast<int>(status_.attempt()) < config_.max_attempts && next_candidate_ < candidates_.size();
  if (more) {
    a.append(start_attempt(now_ns));
    return a;
  }
  if (config_.max_attempts == 1) {
    a.append(end_job(false, code, text, now_ns));
  } else {
    a.append(end_job(false, vg::CELL_CODE_RETRIES_EXHAUSTED,
                     std::to_string(status_.attempt()) + " attempt(s) failed, the last: " + text, now_ns));
  }
  return a;
}

Actions PickCycle::on_gripper(const vg::VacuumStatus& g, std::int64_t now_ns) {
  const vg::CellState s = status_.state();
  if (s != vg::CELL_GRASPING && s != vg::CELL_LIFTING && s != vg::CELL_PLACING) return {};
  if (to_ns(g.header().stamp()) < command_ns_) return {};  // published before our last command
  gripper_answered_ = true;
  const bool sealed = g.state() == vg::GRIPPER_HOLDING && g.part_present() && g.seal_ok()[0] && g.seal_ok()[1];
  if (s == vg::CELL_GRASPING) {
    if (g.state() == vg::GRIPPER_FAULT) {
      // The simulator's evacuation timeout (fault 4) is a cup that did not seal.
      const bool no_seal = g.fault_code() == 4;
      return attempt_failed(no_seal ? vg::CELL_CODE_NO_SEAL : vg::CELL_CODE_GRIPPER_FAULT,
                            (no_seal ? "no seal: " : "gripper fault " + std::to_string(g.fault_code()) + ": ") +
                                g.fault_text(),
                            now_ns);
    }
    if (!sealed) return {};
    Actions a = transition(vg::CELL_LIFTING, vg::CELL_CODE_OK,
                           "sealed at " + fixed(g.cup_pressure_bar()[0]) + "/" + fixed(g.cup_pressure_bar()[1]) +
                               " bar; lifting at " + fixed(config_.lift_acceleration_mps2, 1) + " m/s^2",
                           now_ns);
    a.gripper.push_back(gripper_command(vg::GRIPPER_LIFT, now_ns));
    command_ns_ = now_ns;
    gripper_answered_ = false;
    part_seen_ = false;
    return a;
  }
  if (s == vg::CELL_LIFTING) {
    if (!g.part_present() || g.state() == vg::GRIPPER_FAULT) {
      std::string why = g.fault_text().empty() ? std::string("part lost during the lift") : g.fault_text();
      return attempt_failed(vg::CELL_CODE_DROPPED, "dropped: " + why, now_ns);
    }
    part_seen_ = true;
    return tick(now_ns);
  }
  // PLACING
  if (!g.part_present() && (g.state() == vg::GRIPPER_RELEASED || g.state() == vg::GRIPPER_IDLE)) {
    attempts_.push_back({status_.job_id(), status_.attempt(), status_.object_id(), current_->level.name(),
                         vg::CELL_CODE_OK, "placed"});
    gripper_engaged_ = false;
    return end_job(true, vg::CELL_CODE_OK,
                   "placed object " + std::to_string(status_.object_id()) + " at attempt " +
                       std::to_string(status_.attempt()) + " (level " + current_->level.name() + ")",
                   now_ns);
  }
  return {};
}

Actions PickCycle::tick(std::int64_t now_ns) {
  const vg::CellState s = status_.state();
  const double in_state_s = since_s(state_entered_ns_, now_ns);
  if (busy() && since_s(trigger_ns_, now_ns) >= config_.job_timeout_s)
    return end_job(false, vg::CELL_CODE_JOB_TIMEOUT,
                   "job timeout: " + fixed(config_.job_timeout_s, 1) + " s passed in " + state_name(s), now_ns);
  switch (s) {
    case vg::CELL_WAIT_FRAME:
      if (in_state_s >= config_.frame_timeout_s)
        return end_job(false, vg::CELL_CODE_CAMERA_SILENT,
                       "camera silent: no frame after the trigger within " + fixed(config_.frame_timeout_s, 1) + " s",
                       now_ns);
      break;
    case vg::CELL_WAIT_PLAN:
      if (in_state_s >= config_.plan_timeout_s)
        return end_job(false, vg::CELL_CODE_PERCEPTION_ERROR,
                       (pending_estimates_.empty()
                            ? std::string("perception: no ObjectEstimate")
                            : "perception: no GraspCommand for any of the " +
                                  std::to_string(pending_estimates_.size()) + " frame(s) estimated") +
                           " after the trigger within " + fixed(config_.plan_timeout_s, 1) + " s",
                       now_ns);
      break;
    case vg::CELL_GRASPING:
    case vg::CELL_LIFTING:
    case vg::CELL_PLACING:
      if (!gripper_answered_ && since_s(command_ns_, now_ns) >= config_.gripper_timeout_s)
        return end_job(false, vg::CELL_CODE_GRIPPER_SILENT,
                       "gripper silent: no VacuumStatus within " + fixed(config_.gripper_timeout_s, 1) +
                           " s of the command in " + state_name(s),
                       now_ns);
      if (s == vg::CELL_GRASPING && in_state_s >= config_.seal_timeout_s)
        return attempt_failed(vg::CELL_CODE_NO_SEAL,
                              "no seal within " + fixed(config_.seal_timeout_s, 1) + " s", now_ns);
      if (s == vg::CELL_LIFTING && part_seen_ && in_state_s >= config_.lift_time_s) {
        Actions a = transition(vg::CELL_PLACING, vg::CELL_CODE_OK, "lifted and moved; releasing", now_ns);
        a.gripper.push_back(gripper_command(vg::GRIPPER_RELEASE, now_ns));
        command_ns_ = now_ns;
        gripper_answered_ = false;
        return a;
      }
      if (s == vg::CELL_PLACING && in_state_s >= config_.place_timeout_s)
        return end_job(false, vg::CELL_CODE_GRIPPER_FAULT,
                       "release not confirmed within " + fixed(config_.place_timeout_s, 1) + " s", now_ns);
      break;
    default:
      break;
  }
  if (config_.status_period_s > 0 && since_s(last_publish_ns_, now_ns) >= config_.status_period_s) {
    last_publish_ns_ = now_ns;
    vg::CellStatus again = status_;
    again.header().stamp(to_time(now_ns));
    again.header().seq(seq_++);
    Actions a;
    a.status.push_back(std::move(again));
    return a;
  }
  return {};
}

}  // namespace vacgrasp::cell
