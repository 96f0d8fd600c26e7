#include "vacgrasp/perception/to_message.hpp"

namespace vacgrasp::perception {
namespace {

void set_vec(vg::Vector3& out, const Eigen::Vector3d& v) {
  out.x(v.x());
  out.y(v.y());
  out.z(v.z());
}

void set_pose(vg::Pose& out, const Pose& p) {
  set_vec(out.position(), p.position);
  const Eigen::Quaterniond q = p.quaternion().normalized();
  out.orientation().x(q.x());
  out.orientation().y(q.y());
  out.orientation().z(q.z());
  out.orientation().w(q.w());
}

vg::MassSource to_msg(MassSource s) {
  switch (s) {
    case MassSource::kHollowWall: return vg::MASS_HOLLOW_WALL;
    case MassSource::kGiven: return vg::MASS_GIVEN;
    default: return vg::MASS_SOLID_FILL_RATE;
  }
}

}  // namespace

void to_message(const SceneEstimate& scene, vg::ObjectEstimate& msg) {
  msg.table_found(scene.table_found);
  set_vec(msg.table_ccs().normal(), scene.table.normal);
  msg.table_ccs().d(scene.table.d);
  msg.objects().clear();
  for (const ObjectEstimate& o : scene.objects) {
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
    msg.objects().push_back(std::move(e));
  }
  std::string status = scene.status;
  for (const std::string& w : scene.warnings) status += (status.empty() ? "" : "; ") + w;
  msg.status(status);
}

}  // namespace vacgrasp::perception
