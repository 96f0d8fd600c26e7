// The pick cycle of a vacuum-gripper cell as a pure state machine (docs/cell.md).
//
// Fed by events (a trigger or reset, a frame stamp seen on the camera topic,
// the ObjectEstimate and GraspCommand of that frame, the gripper's
// VacuumStatus, the passing of time) and answering with actions (CellStatus to
// publish, GripperCommand to send, CellTrigger for a triggered camera). No
// middleware and no clock: the caller passes the graph's time (now_ns) with
// every event, so a test drives it by hand and a benchmark runs it without DDS.
//
// The cycle (states of idl/CellStatus.idl):
//   IDLE/DONE/FAILED --trigger--> WAIT_FRAME     camera trigger sent; a frame stamped after the trigger is awaited
//   WAIT_FRAME --frame after the trigger--> WAIT_PLAN   (frame_stamp set)
//   WAIT_PLAN --estimate + grasps of that frame--> PLANNED (code 0 / 1 no object / 2 no feasible grasp / 3 no table)
//   PLANNED (vision mode) --> DONE (code 0) | FAILED (the code)
//   PLANNED (pick mode, code 0) --> GRASPING     GRIP sent with the attempt's grasp and level
//   GRASPING --both cups sealed, part present--> LIFTING   LIFT sent (lift acceleration, tilt)
//   LIFTING --part still present after lift_time_s--> PLACING   RELEASE sent
//   PLACING --part released--> DONE (code 0)
//   GRASPING/LIFTING --no seal, drop, gripper fault--> ATTEMPT_FAILED (RELEASE sent) --> GRASPING (next
//       candidate) | FAILED (RETRIES_EXHAUSTED; the attempt's code when max_attempts is 1)
// Ends of a job other than these: JOB_TIMEOUT (job_timeout_s from the trigger), CAMERA_SILENT (no frame
// after the trigger within frame_timeout_s), PERCEPTION_ERROR (no estimate or grasps within
// plan_timeout_s, or an estimate with a status), GRIPPER_SILENT (no VacuumStatus within
// gripper_timeout_s of a command), ABORTED (a reset). A trigger while a job runs is answered with
// TRIGGER_REJECTED (the rejected request_id, the state unchanged, no job).
// Candidates for the attempts: every feasible grasp of the job's GraspCommand in rank order at its
// planned level, then the same grasps one vacuum level stronger (from the configured levels), and
// so on, up to max_attempts. A job planned on a solver's early command (plan_first_n) takes the
// complete command of the same frame when it arrives during the attempts: the attempts after that
// have every object's grasp (the ones tried are not tried again).
#pragma once

#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <vacgrasp/messages.hpp>

namespace vacgrasp::cell {

enum class Mode { kPick, kVision };

struct CycleConfig {
  Mode mode = Mode::kPick;
  int max_attempts = 3;              // >= 1
  double frame_timeout_s = 3.0;      // trigger -> a frame stamped after it
  double plan_timeout_s = 10.0;      // frame taken -> its estimate and grasps
  double seal_timeout_s = 1.5;       // GRIP -> both cups sealed
  double gripper_timeout_s = 1.0;    // a command -> the first VacuumStatus after it
  double lift_time_s = 0.3;          // LIFT -> PLACING (the simulated motion; part watched meanwhile)
  double place_timeout_s = 1.0;      // RELEASE -> part released
  double job_timeout_s = 30.0;       // trigger -> the job's end
  double status_period_s = 1.0;      // republish the current status; 0 off
  double lift_acceleration_mps2 = 2.0;  // GRIPPER_LIFT load case
  double tilt_rad = 0.0;                // GRIPPER_LIFT tilt during transfer
  // The gripper's levels, for the retry one level stronger (any order; sorted by force).
  std::vector<vg::VacuumLevel> vacuum_levels;
};

// Throws std::invalid_argument naming the field: "max_attempts: expected >= 1, got 0".
void validate(const CycleConfig& config);

// What the caller must do after an event, in this order.
struct Actions {
  std::vector<vg::CellStatus> status;          // publish on /cell/status
  std::vector<vg::GripperCommand> gripper;     // publish on /gripper/command
  std::vector<vg::CellTrigger> camera;         // publish on /camera/trigger
  bool empty() const { return status.empty() && gripper.empty() && camera.empty(); }
  void append(Actions other);
};

const char* state_name(vg::CellState state);  // "IDLE", "WAIT_FRAME", ...
const char* code_name(std::int32_t code);     // "OK", "NO_SEAL", ...

// One attempt's outcome, for logs and benchmarks (the CellStatus text says the same in words).
struct AttemptRecord {
  std::uint32_t job_id = 0;
  std::uint32_t attempt = 0;
  std::uint32_t object_id = 0;
  std::string level_name;
  std::int32_t code = 0;        // CELL_CODE_OK when the part was placed
  std::string text;
};

class PickCycle {
 public:
  explicit PickCycle(CycleConfig config);  // validate()s

  Actions on_trigger(const vg::CellTrigger& trigger, std::int64_t now_ns);
  // A frame seen on the camera topic, by its header.stamp.
  Actions on_frame(std::int64_t frame_stamp_ns, std::int64_t now_ns);
  Actions on_estimate(const vg::ObjectEstimate& estimate, std::int64_t now_ns);
  Actions on_grasps(const vg::GraspCommand& grasps, std::int64_t now_ns);
  Actions on_gripper(const vg::VacuumStatus& status, std::int64_t now_ns);
  // Timeouts and the periodic status. Call at least every few tens of ms.
  Actions tick(std::int64_t now_ns);

  vg::CellState state() const { return status_.state(); }
  const vg::CellStatus& status() const { return status_; }
  bool busy() const;
  // Attempts finished since the last call (benchmarks, logs).
  std::vector<AttemptRecord> take_attempts();
  const CycleConfig& config() const { return config_; }

 private:
  struct Candidate {
    vg::Grasp grasp;  // a copy: the job's GraspCommand may be replaced by the frame's complete one
    vg::VacuumLevel level;
  };
  Actions transition(vg::CellState state, std::int32_t code, const std::string& text, std::int64_t now_ns);
  Actions end_job(bool ok, std::int32_t code, const std::string& text, std::int64_t now_ns);
  Actions try_plan(std::int64_t now_ns);
  Actions match_and_plan(std::int64_t now_ns);
  template <typename Message>
  static void hold(std::deque<Message>& pending, const Message& message);
  Actions start_attempt(std::int64_t now_ns);
  Actions attempt_failed(std::int32_t code, const std::string& text, std::int64_t now_ns);
  vg::GripperCommand gripper_command(vg::GripperAction action, std::int64_t now_ns) const;
  void build_candidates();
  void adopt_complete_command(const vg::GraspCommand& grasps);
  double since_s(std::int64_t from_ns, std::int64_t now_ns) const { return (now_ns - from_ns) * 1e-9; }

  CycleConfig config_;
  vg::CellStatus status_;
  std::uint64_t seq_ = 0;
  std::int64_t last_publish_ns_ = 0;
  // The running job.
  std::int64_t trigger_ns_ = 0;        // when the job's trigger was received
  std::int64_t state_entered_ns_ = 0;
  std::optional<std::int64_t> frame_ns_;
  // The job's frame once planned: the first estimate and GraspCommand after the trigger with the
  // same source_stamp; until then every candidate of each is held.
  std::optional<vg::ObjectEstimate> estimate_;
  std::optional<vg::GraspCommand> grasps_;
  std::deque<vg::ObjectEstimate> pending_estimates_;
  std::deque<vg::GraspCommand> pending_grasps_;
  std::vector<Candidate> candidates_;
  std::size_t next_candidate_ = 0;
  std::optional<Candidate> current_;
  std::int64_t command_ns_ = 0;        // when the last gripper command was sent
  bool gripper_answered_ = false;      // a VacuumStatus arrived since command_ns_
  bool gripper_engaged_ = false;       // a GRIP was sent and not yet followed by a RELEASE
  bool part_seen_ = false;             // LIFTING: part present in a status after the LIFT
  std::int32_t last_attempt_code_ = 0;
  std::string last_attempt_text_;
  std::vector<AttemptRecord> attempts_;
};

}  // namespace vacgrasp::cell
