// file_sensor: publishes PointCloud frames read from files.
//
// Input ports (optional):
//   trigger (vg::CellTrigger)  when bound: triggered camera. One frame per CELL_CMD_TRIGGER (resets
//                           are ignored), stamped after the trigger, instead of free-running at rate_hz
// Output ports:
//   cloud (vg::PointCloud)  one frame per tick (or per trigger), CCS, metres
// Parameters:
//   path            file, folder or glob of .pcd / .ply / 16-bit depth .png (relative: to the graph file);
//                   a depth frame_000.png takes its colour from frame_000.color.png beside it, when there is one
//   rate_hz         frames per second (default 1)
//   loop            start over after the last file (default false)
//   intrinsics      [fx, fy, cx, cy] for depth PNGs and for PCD/PLY consumers (default none)
//   intrinsics_file YAML with fx fy cx cy (alternative to `intrinsics`)
//   depth_scale_m   metres per depth-PNG unit (default 0.001)
//   frame_id        header frame id (default "ccs")
//   wait_for_readers_s  before the first frame, wait up to this long for a reader (default 2):
//                   a reliable volatile topic gives nothing to a reader that matches later
//   preload         read every file at start (default true when at most 64 files)
//   max_input_points  a file declaring more points (PCD/PLY) or pixels (PNG) is refused
//                   before anything is allocated (default 16777216)
#include <vacgrasp/cloud_io/cloud_io.hpp>
#include <vacgrasp/component.hpp>

#include <algorithm>
#include <chrono>
#include <thread>

namespace {

using vacgrasp::Bounds;
using vacgrasp::cloud_io::CloudFrame;

class FileSensor : public vacgrasp::Component {
 public:
  explicit FileSensor(vacgrasp::Context& ctx) : ctx_(ctx), out_(ctx.output<vg::PointCloud>("cloud")) {
    const auto& p = ctx.params();
    const std::string pattern = p.require_path("path");
    rate_hz_ = p.get_double("rate_hz", 1.0, Bounds{0.0, 1000.0, true, false});
    loop_ = p.get_bool("loop", false);
    frame_id_ = p.get_string("frame_id", "ccs");
    wait_for_readers_s_ = p.get_double("wait_for_readers_s", 2.0, Bounds::non_negative());
    depth_.depth_scale_m = p.get_double("depth_scale_m", 0.001, Bounds::positive());
    if (p.has("intrinsics") && p.has("intrinsics_file")) {
      p.fail("intrinsics_file", "give either intrinsics or intrinsics_file, not both");
    }
    if (p.has("intrinsics")) {
      const auto k = p.get_doubles("intrinsics", {}, 4);
      depth_.intrinsics = {k[0], k[1], k[2], k[3]};
      if (!depth_.intrinsics.valid()) p.fail("intrinsics", "fx and fy must be > 0");
    }
    depth_.max_points = static_cast<std::uint64_t>(p.get_int(
        "max_input_points", static_cast<std::int64_t>(vacgrasp::cloud_io::kDefaultMaxInputPoints), Bounds::at_least(1)));
    // Each error is reported against the parameter it comes from.
    const std::string intrinsics_file = p.get_path("intrinsics_file", "");
    try {
      if (!intrinsics_file.empty()) depth_.intrinsics = vacgrasp::cloud_io::load_intrinsics_file(intrinsics_file);
    } catch (const vacgrasp::cloud_io::CloudFileError& e) {
      p.fail("intrinsics_file", e.what());
    }
    try {
      files_ = vacgrasp::cloud_io::expand_cloud_paths(pattern);
    } catch (const vacgrasp::cloud_io::CloudFileError& e) {
      p.fail("path", e.what());
    }
    const bool preload = p.get_bool("preload", files_.size() <= 64);
    if (preload) {
      // Read (and so check) every file before the graph starts.
      for (const auto& f : files_) {
        try {
          frames_.push_back(vacgrasp::cloud_io::load_cloud_file(f, depth_));
        } catch (const vacgrasp::cloud_io::CloudFileError& e) {
          p.fail("path", e.what());
        }
      }
    }
    // A bound `trigger` makes this a triggered camera (the port exists only then).
    triggered_ = !ctx.bound_topics("trigger").empty();
    if (triggered_) {
      ctx.input<vg::CellTrigger>("trigger", [this](const vg::CellTrigger& t) { on_trigger(t); });
    } else {
      ctx.every(1.0 / rate_hz_, [this] { tick(); });
    }
  }

  void start() override {
    ctx_.log().info("publishing " + std::to_string(files_.size()) + " file(s) " +
                    (triggered_ ? std::string("one per trigger") : "at " + std::to_string(rate_hz_) + " Hz") +
                    " on " + out_.topic() + (loop_ ? ", looping" : ""));
  }

 private:
  void on_trigger(const vg::CellTrigger& trigger) {
    if (trigger.command() != vg::CELL_CMD_TRIGGER) return;
    // Never stamped at or before the trigger: the controller takes only frames after it.
    const std::int64_t trigger_ns =
        static_cast<std::int64_t>(trigger.header().stamp().sec()) * 1000000000 + trigger.header().stamp().nanosec();
    not_before_ns_ = trigger_ns + 1;
    waited_ = true;  // a trigger comes from a reader that is there
    tick();
  }

  void tick() {
    if (done_) return;
    if (!waited_) {
      waited_ = true;
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_for_readers_s_);
      while (out_.matched_readers() == 0 && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    if (next_ >= files_.size()) {
      if (!loop_) {
        done_ = true;
        ctx_.log().info("all " + std::to_string(files_.size()) + " file(s) published");
        return;
      }
      next_ = 0;
    }
    const std::size_t index = next_++;
    CloudFrame loaded;
    if (frames_.empty()) {
      // Not preloaded: a file that turned up broken is skipped with its error,
      // the other components and the next files go on.
      try {
        loaded = vacgrasp::cloud_io::load_cloud_file(files_[index], depth_);
      } catch (const vacgrasp::cloud_io::CloudFileError& e) {
        ctx_.log().error(std::string("skipped: ") + e.what());
        return;
      }
    }
    const CloudFrame& frame = frames_.empty() ? loaded : frames_[index];
    fill(frame);
    out_.publish(message_);
  }

  void fill(const CloudFrame& frame) {
    auto& h = message_.header();
    h.stamp(vacgrasp::Context::to_time(std::max(ctx_.now_ns(), not_before_ns_)));
    h.source_stamp(h.stamp());
    h.frame_id(frame_id_);
    h.seq(seq_++);
    message_.width(frame.width);
    message_.height(frame.height);
    message_.is_dense(frame.is_dense());
    message_.xyz(frame.xyz);
    message_.rgb(frame.rgb);
    const auto k = frame.intrinsics.valid() ? frame.intrinsics : depth_.intrinsics;
    message_.intrinsics().fx(k.fx);
    message_.intrinsics().fy(k.fy);
    message_.intrinsics().cx(k.cx);
    message_.intrinsics().cy(k.cy);
  }

  vacgrasp::Context& ctx_;
  vacgrasp::Output<vg::PointCloud>& out_;
  double rate_hz_ = 1.0;
  bool loop_ = false;
  std::string frame_id_;
  double wait_for_readers_s_ = 2.0;
  vacgrasp::cloud_io::DepthImageOptions depth_;
  std::vector<std::string> files_;
  std::vector<CloudFrame> frames_;
  std::size_t next_ = 0;
  std::uint64_t seq_ = 0;
  bool waited_ = false;
  bool done_ = false;
  bool triggered_ = false;
  std::int64_t not_before_ns_ = 0;
  vg::PointCloud message_;  // reused: no per-frame allocation once sized
};

}  // namespace

VACGRASP_PLUGIN(FileSensor, "file_sensor", "Publishes PointCloud frames from .pcd, .ply or depth .png files")
