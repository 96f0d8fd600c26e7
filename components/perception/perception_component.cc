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
//
// Why one component and not a segmenter plus an estimator: clusters have no
// topic type (the IDL has PointCloud, ObjectEstimate, GraspCommand,
// VacuumStatus), and a concatenated PointCloud would lose the cluster ids and
// cost a serialisation of every point. The two stages stay swappable as
// algorithm choices (segmenter.method, object_estimator.footprint_method).
#include <chrono>

#include <vacgrasp/component.hpp>

#include "vacgrasp/perception/perception.hpp"

namespace {

namespace vp = vacgrasp::perception;

void set_vec(vg::Vector3& out, const Eigen::Vector3d& v) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}

void set_pose(vg::Pose& out, const vp::Pose& p) {
  set_vec(out.position(), p.position);
  const Eigen::Quaterniond q = p.quaternion().normalized();
  out.orientation().x(q.x());
  out.orientation().y(q.y());
  out.orientation().z(q.z());
  out.orientation().w(q.w());
}

vg::MassSource to_msg(vp::MassSource s) {
  switch (s) {
    case vp::MassSource::kHollowWall: return vg::MASS_HOLLOW_WALL;
    case vp::MassSource::kGiven: return vg::MASS_GIVEN;
    default: return vg::MASS_SOLID_FILL_RATE;
  }
}

class Perception : public vacgrasp::Component {
 public:
  explicit Perception(vacgrasp::Context& ctx)
      : ctx_(ctx), config_(vp::config_from_params(ctx.params())), out_(ctx.output<vg::ObjectEstimate>("objects")) {
    ctx.input<vg::PointCloud>("cloud", [this](const vg::PointCloud& cloud) { on_cloud(cloud); });
  }

  void start() override {
    ctx_.log().info("segmenter " + config_.segmenter.method + ", footprint " + config_.estimator.footprint_method +
                    ", publishing on " + out_.topic());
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
              {cloud.intrinsics().fx(), cloud.intrinsics().fy(), cloud.intrinsics().cx(), cloud.intrinsics().cy()}};
    const vp::SceneEstimate scene = problem.empty() ? vp::perceive(view, config_) : vp::SceneEstimate{};

    auto& h = msg_.header();
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
    h.stamp().sec(static_cast<std::int32_t>(ns / 1000000000));
    h.stamp().nanosec(static_cast<std::uint32_t>(ns % 1000000000));
    h.source_stamp(cloud.header().stamp());
    h.frame_id("ccs");
    h.seq(seq_++);
    msg_.table_found(scene.table_found);
    set_vec(msg_.table_ccs().normal(), scene.table.normal);
    msg_.table_ccs().d(scene.table.d);
    msg_.objects().clear();
    for (const vp::ObjectEstimate& o : scene.objects) {
      vg::EstimatedObject e;
      e.id(o.id);
      set_pose(e.ocs_in_ccs(), o.ocs_in_ccs);
      set_pose(e.scs_in_ccs(), o.scs_in_ccs);
      set_pose(e.ocs_in_rcs(), o.ocs_in_rcs);
      set_pose(e.scs_in_rcs(), o.scs_in_rcs);
      for (const auto& p : o.top_surface_polygon_scs) {
        vg::Point2 q;
        q.x(p.x());
        q.y(p.y());
        e.top_surface_polygon_scs().push_back(q);
      }
      auto& pts = e.top_surface_points_scs();
      pts.reserve(3 * o.top_surface_points_scs.size());
      for (const auto& p : o.top_surface_points_scs) {
        pts.push_back(p.x());
        pts.push_back(p.y());
        pts.push_back(p.z());
      }
      set_vec(e.dimensions_m(), o.dimensions_m);
      e.volume_m3(o.volume_m3);
      e.mass_kg(o.mass_kg);
      e.fill_rate(o.fill_rate);
      e.mass_source(to_msg(o.mass_source));
      e.material(o.material);
      set_vec(e.com_scs_m(), o.com_scs_m);
      e.point_count(o.point_count);
      e.quality_flags(o.quality_flags);
      msg_.objects().push_back(std::move(e));
    }
    std::string status = problem.empty() ? scene.status : problem;
    for (const std::string& w : scene.warnings) status += (status.empty() ? "" : "; ") + w;
    msg_.status(status);
    msg_.perception_ms(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    out_.publish(msg_);
    if (!status.empty() && status != last_status_) ctx_.log().warn(status);
    last_status_ = status;
  }

  vacgrasp::Context& ctx_;
  vp::PerceptionConfig config_;
  vacgrasp::Output<vg::ObjectEstimate>& out_;
  vg::ObjectEstimate msg_;
  std::uint64_t seq_ = 0;
  std::string last_status_;
};

}  // namespace

VACGRASP_PLUGIN(Perception, "perception", "Table plane, object clusters, pose, top surface, MVOBB and mass from one depth frame")
