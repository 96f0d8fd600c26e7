// The true-object judge of the commanded gripper: see true_physics.hpp.
#include <vacgrasp/gripper_sim/true_physics.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <vacgrasp/grasp/fixed_pose.hpp>
#include <vacgrasp/grasp/geometry.hpp>
#include <vacgrasp/messages.hpp>
#include <vacgrasp/synthetic/synthetic_camera.hpp>

namespace vacgrasp::gripper_sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

std::string mm(double m) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f mm", m * 1000.0);
  return buf;
}
std::string newton(double n) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f N", n);
  return buf;
}

Eigen::Isometry3d from_pose(const vg::Pose& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p.orientation().w(), p.orientation().x(), p.orientation().y(), p.orientation().z())
                   .normalized()
                   .toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position().x(), p.position().y(), p.position().z());
  return T;
}

std::vector<grasp::Vec2> disc(double radius_m) {
  std::vector<grasp::Vec2> poly;
  const int n = 32;
  for (int i = 0; i < n; ++i) poly.push_back({radius_m * std::cos(2 * kPi * i / n), radius_m * std::sin(2 * kPi * i / n)});
  return poly;
}

std::vector<grasp::Vec2> rectangle(double length_m, double width_m) {
  const double hx = 0.5 * length_m, hy = 0.5 * width_m;
  return {{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}};
}

// Smallest signed clearance of a cup disk on a cylinder's top line: along
// the axis to the ends, and across it the slack of the lip. A bellows cup tilts
// onto the surface: the lip rests on the chord between the two points of the
// section under it (lateral offsets y0 - r and y0 + r); it seals while the arc
// bulges less than the lip's compliance from that chord and the chord is
// tilted at most max_seal_tilt_deg. Negative: outside. `why` says which limit.
double cylinder_clearance(const TrueObject& o, const grasp::Vec2& c, const JudgeParameters& p, std::string* why) {
  const double r = p.cup_radius_m;
  const double along = 0.5 * o.length_m - (std::abs(c.x) + r);
  const double R = o.radius_m;
  const double y0 = std::abs(c.y);
  double across = -1.0;
  if (y0 + r < R) {
    const auto z = [R](double y) { return std::sqrt(R * R - y * y); };
    const double ya = y0 - r, yb = y0 + r;
    const double slope = (z(yb) - z(ya)) / (yb - ya);
    double bulge = 0.0;
    for (int i = 1; i < 32; ++i) {
      const double y = ya + (yb - ya) * i / 32.0;
      bulge = std::max(bulge, z(y) - (z(ya) + slope * (y - ya)));
    }
    const double tilt_deg = std::atan(std::abs(slope)) * 180.0 / kPi;
    across = p.lip_compliance_m - bulge;
    if (tilt_deg > p.max_seal_tilt_deg) {
      across = std::min(across, -1e-6);
      if (why) *why = "the lip would tilt " + std::to_string(tilt_deg).substr(0, 4) + " deg on the curved top (limit " +
                      std::to_string(p.max_seal_tilt_deg).substr(0, 4) + " deg)";
    } else if (why && across < 0) {
      *why = "the top curves by " + mm(bulge) + " under the lip (compliance " + mm(p.lip_compliance_m) + ")";
    }
  } else if (why) {
    *why = "the lip reaches past the cylinder's side (offset " + mm(y0) + ")";
  }
  if (why && along < 0 && along <= across) *why = "over the end by " + mm(-along);
  return std::min(along, across);
}

}  // namespace

std::vector<TrueObject> world_from_scene(const synthetic::Scene& scene, const Eigen::Isometry3d& T_rcs_ccs,
                                         double friction) {
  const synthetic::SceneTruth truth = synthetic::compute_truth(scene);
  std::vector<TrueObject> world;
  for (std::size_t i = 0; i < truth.objects.size(); ++i) {
    const synthetic::ObjectTruth& t = truth.objects[i];
    TrueObject o;
    o.index = static_cast<std::uint32_t>(i);
    o.name = t.name;
    o.T_rcs_scs = T_rcs_ccs * t.T_ccs_scs;
    o.mass_kg = t.mass_kg;
    const Eigen::Vector3d com = t.T_ccs_scs.inverse() * t.centroid_ccs;
    o.com_scs_m = {com.x(), com.y(), com.z()};
    o.friction = friction;
    switch (t.type) {
      case synthetic::ObjectType::kBox:
        o.polygon_scs = rectangle(t.top_length_m, t.top_width_m);
        break;
      case synthetic::ObjectType::kStandingCylinder:
        o.polygon_scs = disc(0.5 * t.top_length_m);
        break;
      case synthetic::ObjectType::kLyingCylinder:
      case synthetic::ObjectType::kHollowPipe:
        o.top = TrueObject::Top::kCylinder;
        o.length_m = t.top_length_m;
        o.radius_m = 0.5 * t.dimensions_m.z();
        break;
    }
    world.push_back(std::move(o));
  }
  return world;
}

std::vector<TrueObject> world_from_truth(const vg::ObjectEstimate& truth, double friction) {
  std::vector<TrueObject> world;
  for (const auto& e : truth.objects()) {
    TrueObject o;
    o.index = e.id();
    o.name = "object " + std::to_string(e.id());
    o.T_rcs_scs = from_pose(e.scs_in_rcs());
    o.mass_kg = e.mass_kg();
    o.com_scs_m = {e.com_scs_m().x(), e.com_scs_m().y(), e.com_scs_m().z()};
    o.friction = friction;
    double ymin = std::numeric_limits<double>::max(), ymax = -ymin, xmin = ymin, xmax = -ymin;
    for (const auto& p : e.top_surface_polygon_scs()) {
      o.polygon_scs.push_back({p.x(), p.y()});
      xmin = std::min(xmin, p.x());
      xmax = std::max(xmax, p.x());
      ymin = std::min(ymin, p.y());
      ymax = std::max(ymax, p.y());
    }
    if (!o.polygon_scs.empty() && ymax - ymin < 1e-6) {
      o.top = TrueObject::Top::kCylinder;
      o.length_m = xmax - xmin;
      o.radius_m = 0.5 * e.dimensions_m().z();
      o.polygon_scs.clear();
    }
    world.push_back(std::move(o));
  }
  return world;
}

SealJudgement judge_seal(const std::vector<TrueObject>& world, const std::array<Eigen::Vector3d, 2>& cups_rcs,
                         const JudgeParameters& params) {
  SealJudgement out;
  const double r = params.cup_radius_m;
  // The object under the cups: both cup centres at its surface height and
  // over its top (centre inside, not yet the whole disk); the nearest one.
  double best = std::numeric_limits<double>::max();
  std::array<Eigen::Vector3d, 2> best_scs;
  for (std::size_t k = 0; k < world.size(); ++k) {
    const TrueObject& o = world[k];
    if (o.removed) continue;
    std::array<Eigen::Vector3d, 2> c;
    double worst_z = 0.0;
    bool over = true;
    for (int i = 0; i < 2; ++i) {
      c[i] = o.T_rcs_scs.inverse() * cups_rcs[i];
      worst_z = std::max(worst_z, std::abs(c[i].z()));
      if (o.top == TrueObject::Top::kFlat) {
        const auto edges = grasp::edge_half_planes(o.polygon_scs);
        over = over && grasp::disk_clearance_m(edges, {c[i].x(), c[i].y()}, 0.0) > -r;
      } else {
        over = over && std::abs(c[i].x()) < 0.5 * o.length_m + r && std::abs(c[i].y()) < o.radius_m;
      }
    }
    if (!over || worst_z > 3 * params.height_tolerance_m + 0.02) continue;
    if (worst_z < best) {
      best = worst_z;
      out.object = static_cast<int>(k);
      best_scs = c;
    }
  }
  if (out.object < 0) {
    out.reason = "no object under the cups";
    return out;
  }
  const TrueObject& o = world[static_cast<std::size_t>(out.object)];
  const Eigen::Vector3d mid = 0.5 * (best_scs[0] + best_scs[1]);
  const Eigen::Vector3d line = best_scs[1] - best_scs[0];
  out.pose = {mid.x(), mid.y(), std::atan2(line.y(), line.x())};
  std::string reasons;
  for (int i = 0; i < 2; ++i) {
    const grasp::Vec2 c{best_scs[i].x(), best_scs[i].y()};
    std::string why;
    double clearance;
    if (o.top == TrueObject::Top::kFlat) {
      int edge = -1;
      clearance = grasp::disk_clearance_m(grasp::edge_half_planes(o.polygon_scs), c, r, &edge);
      if (clearance < 0) why = "off the edge by " + mm(-clearance);
    } else {
      clearance = cylinder_clearance(o, c, params, &why);
    }
    const double dz = best_scs[i].z();
    if (clearance >= 0 && std::abs(dz) > params.height_tolerance_m)
      why = std::string(dz > 0 ? "stops " : "presses ") + mm(std::abs(dz)) + (dz > 0 ? " above" : " into") +
            " the surface (stroke " + mm(params.height_tolerance_m) + ")";
    out.cup_on_surface[i] = why.empty();
    if (!why.empty()) reasons += (reasons.empty() ? "" : "; ") + std::string("cup ") + std::to_string(i + 1) + " " + why;
  }
  out.sealed = out.cup_on_surface[0] && out.cup_on_surface[1];
  if (!out.sealed) out.reason = "'" + o.name + "': " + reasons;
  return out;
}

HoldJudgement judge_hold(const TrueObject& object, const grasp::SurfacePose& pose, double force_per_cup_n,
                         double lift_acceleration_mps2, double tilt_rad, const JudgeParameters& params) {
  grasp::GraspProblem p;
  p.mass_kg = object.mass_kg;
  p.com_scs_m = object.com_scs_m;
  p.surface_polygon_m = object.top == TrueObject::Top::kFlat ? object.polygon_scs : rectangle(object.length_m, 0.002);
  p.gripper.cup_radius_m = params.cup_radius_m;
  p.gripper.cup_distance_m = params.cup_distance_m;
  p.gripper.friction = object.friction;
  p.gripper.min_contact_force_n = params.min_contact_force_n;
  p.gripper.contact_model = params.contact_model;
  p.safety_factor = 1.0;
  const double g = grasp::kStandardGravityMps2;
  p.load_cases.push_back(grasp::LoadCase::gravity({0, 0, -g}));
  p.load_cases.back().label = "static";
  if (lift_acceleration_mps2 > 0) {
    p.load_cases.push_back(grasp::LoadCase::gravity({0, 0, -g}, {0, 0, lift_acceleration_mps2}));
    p.load_cases.back().label = "lift";
  }
  if (tilt_rad != 0) {
    // Gravity turned by the tilt about the cup line u = (cos yaw, sin yaw, 0).
    const double s = std::sin(tilt_rad), c = std::cos(tilt_rad);
    p.load_cases.push_back(grasp::LoadCase::gravity({-g * s * std::sin(pose.yaw_rad), g * s * std::cos(pose.yaw_rad), -g * c}));
    p.load_cases.back().label = "tilt";
  }
  HoldJudgement out;
  out.available_force_n = force_per_cup_n;
  const grasp::FixedPoseForce f = grasp::min_vacuum_force(p, pose, grasp::LpBackend::automatic, false);
  if (!f.feasible) {
    out.cause = "moment";
    out.reason = "moment: no contact forces hold the true object (" + std::to_string(object.mass_kg).substr(0, 5) +
                 " kg) at this pose: " + f.reason;
    return out;
  }
  out.required_force_n = f.vacuum_force_min_n;
  if (force_per_cup_n + 1e-9 < f.vacuum_force_min_n) {
    out.cause = "force";
    const std::string which = f.binding_case >= 0 ? p.load_cases[static_cast<std::size_t>(f.binding_case)].label : "";
    out.reason = "force: the true object needs " + newton(f.vacuum_force_min_n) + " per cup (" + which + "), the cups pull " +
                 newton(force_per_cup_n);
    return out;
  }
  out.holds = true;
  return out;
}

}  // namespace vacgrasp::gripper_sim
