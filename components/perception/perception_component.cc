// perception: one depth frame in, every object's estimate out (MODEL.md 1-2).
//
// Input ports:
//   cloud   (vg::PointCloud)      CCS, metres; organized clouds take the fast path
// Output ports:
//   objects (vg::ObjectEstimate)  table plane + one EstimatedObject per cluster, poses in CCS and RCS
// Parameters (every name documented in libs/perception/include/vacgrasp/perception/perception.hpp):
//   segmenter:        {method: organized | pcl_classic, crop_min_m, crop_max_m, leaf_size_m,
//                      ransac_distance_m, ..., cluster_tolerance_m, split_touching, ...}
//   object_estimator: {footprint_method: min_area_rect | pca, fill_samples, fill_seed, ...,
//                      material, materials_file, materials, known_mass_kg, cell_file}
//   threads:          threads per frame, the component's own thread included (1..64, default 1).
//                     With n > 1 a pool of n - 1 workers (owned by the component, started with it)
//                     runs the per-cluster merge analysis and the per-object estimation; the
//                     output is the same as with 1, bit for bit and in the same order. Default 1:
//                     in a cell the planner's workers, the DDS threads and the next frame's
//                     perception already compete for the cores, and 1 is exactly the
//                     behaviour (and the CPU accounting) of before the option existed.
//
// Why one component and not a segmenter plus an estimator: clusters have no
// topic type (the IDL has PointCloud, ObjectEstimate, GraspCommand,
// VacuumStatus), and a concatenated PointCloud would lose the cluster ids and
// cost a serialisation of every point. The two stages stay swappable as
// algorithm choices (segmenter.method, object_estimator.footprint_method).
#include <chrono>

#include <vacgrasp/component.hpp>

#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/to_message.hpp"
#include "vacgrasp/perception/worker_pool.hpp"

namespace {

namespace vp = vacgrasp::perception;

class Perception : public vacgrasp::Component {
 public:
  explicit Perception(vacgrasp::Context& ctx)
      : ctx_(ctx),
        // threads first: `vacgrasp plugins --describe` lists it even where the
        // configuration below stops early on a placeholder
        pool_(static_cast<int>(ctx.params().get_int("threads", 1, vacgrasp::Bounds::between(1, 64)))),
        config_(vp::config_from_params(ctx.params())),
        out_(ctx.output<vg::ObjectEstimate>("objects")) {
    ctx.input<vg::PointCloud>("cloud", [this](const vg::PointCloud& cloud) { on_cloud(cloud); });
  }

  void start() override {
    ctx_.log().info("segmenter " + config_.segmenter.method + ", footprint " + config_.estimator.footprint_method +
                    ", " + std::to_string(pool_.threads()) + " thread(s), publishing on " + out_.topic());
  }

 private:
  void on_cloud(const vg::PointCloud& cloud) {
    const auto t0 = std::chrono::steady_clock::now();
    vp::CloudView view;
    const std::size_t n = static_cast<std::size_t>(cloud.width()) * cloud.height();
    std::string problem;
    if (cloud.xyz().size() != 3 * n)
      problem = "malformed cloud: " + std::to_string(cloud.xyz().size()) + " floats for " + std::to_string(cloud.width()) +
                " x " + std::to_string(cloud.height()) + " points";
    else
      view = {cloud.xyz().data(), cloud.width(), cloud.height(),
              {cloud.intrinsics().fx(), cloud.intrinsics().fy(), cloud.intrinsics().cx(), cloud.intrinsics().cy()},
              // colour only when it covers every point (3 bytes each); else depth alone
              cloud.rgb().size() == 3 * n && n > 0 ? cloud.rgb().data() : nullptr};
    const vp::SceneEstimate scene = problem.empty() ? vp::perceive(view, config_, &pool_, &workspace_) : vp::SceneEstimate{};

    auto& h = msg_.header();
    h.stamp(ctx_.now());
    h.source_stamp(cloud.header().stamp());
    h.frame_id("ccs");
    h.seq(seq_++);
    vp::to_message(scene, msg_);
    std::string status = msg_.status();
    if (!problem.empty()) {
      status = problem;
      msg_.status(status);
    }
    msg_.perception_ms(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    out_.publish(msg_);
    if (!status.empty() && status != last_status_) ctx_.log().warn(status);
    last_status_ = status;
  }

  vacgrasp::Context& ctx_;
  vp::WorkerPool pool_;  // threads - 1 workers; joined when the component is destroyed
  vp::PerceptionConfig config_;
  // Kept across frames: the filling-rate points are made once for the
  // configuration, not per frame (the same every frame).
  vp::PerceptionWorkspace workspace_;
  vacgrasp::Output<vg::ObjectEstimate>& out_;
  vg::ObjectEstimate msg_;
  std::uint64_t seq_ = 0;
  std::string last_status_;
};

}  // namespace

VACGRASP_PLUGIN(Perception, "perception", "Table plane, object clusters, pose, top surface, MVOBB and mass from one depth frame")
