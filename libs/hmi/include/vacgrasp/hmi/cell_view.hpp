// The operator page's view of a cell: turns the topics' samples into the JSON
// events the page draws (libs/hmi/web/hmi.js) and the camera frame as an image.
// Plain C++ over the message types: no server, no SDK, no clock of its own
// (every call is given the graph's time, now_ns), so it is tested directly.
//
// Events (name -> JSON object), each the whole state of its panel:
//   frame   {seq, width, height, colour, stamp_s}: a new image at /frame.bmp
//   scene   the objects of the latest estimate projected into the latest frame:
//           outline, label position, unsure reasons; the cups of each grasp
//   grasps  the ranked grasps: object, feasible or reason, level, F_v,min, mass and source
//   vacuum  one VacuumStatus: t_s, both cup pressures, seal and part lamps, fault
//   cell    the cycle state, the last N outcomes with codes, the success count
//   health  topic rates, perception / planning / latency p50 and p99 over the
//           window, per-component figures and drops of every process, the PLC link
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <vacgrasp/hmi/estimate_history.hpp>
#include <vacgrasp/messages.hpp>

namespace vacgrasp {
namespace hmi {

struct ViewOptions {
  double cup_radius_m = 0.008;     // drawn cup radius (the gripper file's cup_radius_m)
  double planned_hold_s = 1.0;     // after a planned frame, new estimates wait this long for their grasps
  double stats_window_s = 60;      // p50/p99 of perception and planning over this window
  double rate_window_s = 5;        // topic rates over this window
  std::size_t outcomes_kept = 10;  // last N pick outcomes shown
};

// An image of the frame, 8-bit RGB rows top to bottom.
struct FrameImage {
  std::uint32_t width = 0, height = 0;
  bool colour = false;  // from the cloud's rgb; else a depth rendering
  std::vector<std::uint8_t> rgb;
};

// The colour of the cloud when it has one, else depth as a colour ramp (near:
// warm, far: cool, invalid: black). An unorganized cloud (height 1) gives no image.
FrameImage render_frame(const vg::PointCloud& cloud);
// A 24-bit BMP file of the image (browsers show BMP natively: no codec needed).
std::string encode_bmp(const FrameImage& image);

// Words for the bits the operator must see ("cut by border", "merged?", ...).
std::vector<std::string> unsure_reasons(std::uint32_t quality_flags);
std::string mass_source_name(vg::MassSource s);
std::string gripper_state_name(vg::GripperState s);
std::string cell_state_name(vg::CellState s);
// "NO_SEAL" for CELL_CODE_NO_SEAL; the number as text when unknown.
std::string cell_code_name(std::int32_t code);

double to_seconds(const vg::Time& t);

class CellView {
 public:
  explicit CellView(ViewOptions options = {});

  // Each returns the event(s) to push: {name, json}.
  using Event = std::pair<std::string, nlohmann::json>;
  // The frame event; `image` receives the image to serve.
  Event on_cloud(const vg::PointCloud& cloud, std::int64_t now_ns, FrameImage& image);
  std::vector<Event> on_objects(const vg::ObjectEstimate& estimate, std::int64_t now_ns);
  std::vector<Event> on_grasps(const vg::GraspCommand& command, std::int64_t now_ns);
  Event on_vacuum(const vg::VacuumStatus& status, std::int64_t now_ns);
  Event on_cell(const vg::CellStatus& status, std::int64_t now_ns);
  Event on_health(const vg::ProcessHealth& health, std::int64_t now_ns);
  // Counts a sample of a topic for its rate (every input calls it).
  void count(const std::string& topic, std::int64_t now_ns);
  // The health event from what is known now (rates age even without reports).
  Event health(std::int64_t now_ns);

  nlohmann::json scene_json() const;  // exposed for tests
  nlohmann::json grasps_json() const;

 private:
  ViewOptions options_;
  bool have_cloud_ = false;
  vg::CameraIntrinsics intrinsics_;
  std::uint32_t width_ = 0, height_ = 0;
  std::uint64_t frame_seq_ = 0;
  bool have_objects_ = false, have_grasps_ = false;
  // The scene shows the objects of the latest planned frame once grasps come
  // (their cups belong to it); estimates alone only while no grasps arrive.
  EstimateHistory history_;
  std::int64_t last_planned_ns_ = 0;
  bool grasps_match_objects() const;
  vg::ObjectEstimate objects_;
  vg::GraspCommand grasps_;
  std::deque<nlohmann::json> outcomes_;
  // stamps (ns) of recent samples per topic, and timed figures (ns, ms)
  std::map<std::string, std::deque<std::int64_t>> arrivals_;
  std::deque<std::pair<std::int64_t, double>> perception_ms_, planning_ms_, latency_ms_;
  std::map<std::string, std::pair<std::int64_t, vg::ProcessHealth>> processes_;  // by "host:pid"
};

// Nearest-rank percentile of the values (0 when empty), q in [0, 1].
double percentile(std::vector<double> values, double q);

}  // namespace hmi
}  // namespace vacgrasp
