// A small scene for the hmi tests: a camera 1 m above the table looking down
// (CCS z down into the table), one box whose frames are known in CCS and RCS.
#pragma once

#include <cmath>

#include <vacgrasp/messages.hpp>

namespace hmi_test {

inline vg::Pose pose(double x, double y, double z, double qx = 0, double qy = 0, double qz = 0, double qw = 1) {
  vg::Pose p;
  p.position().x(x);
  p.position().y(y);
  p.position().z(z);
  p.orientation().x(qx);
  p.orientation().y(qy);
  p.orientation().z(qz);
  p.orientation().w(qw);
  return p;
}

inline vg::Time stamp(int sec, unsigned nsec = 0) {
  vg::Time t;
  t.sec(sec);
  t.nanosec(nsec);
  return t;
}

inline vg::PointCloud cloud(int sec) {
  vg::PointCloud c;
  c.header().stamp(stamp(sec));
  c.width(4);
  c.height(2);
  c.xyz(std::vector<float>(24, 1.0f));
  c.xyz()[2] = NAN;
  c.intrinsics().fx(500);
  c.intrinsics().fy(500);
  c.intrinsics().cx(320);
  c.intrinsics().cy(240);
  return c;
}

// RCS = CCS shifted by (1, 0, 0): T_rcs_ccs is a pure translation, so a point
// at CCS (x, y, z) is at RCS (x + 1, y, z).
inline vg::ObjectEstimate estimate(int sec, std::uint32_t quality_flags = 0) {
  vg::ObjectEstimate e;
  e.header().stamp(stamp(sec, 100));
  e.header().source_stamp(stamp(sec));
  vg::EstimatedObject o;
  o.id(7);
  o.ocs_in_ccs(pose(0.1, 0.0, 1.0));
  o.ocs_in_rcs(pose(1.1, 0.0, 1.0));
  o.scs_in_ccs(pose(0.1, 0.0, 0.95));
  o.scs_in_rcs(pose(1.1, 0.0, 0.95));
  for (auto [x, y] : {std::pair{-0.05, -0.05}, {0.05, -0.05}, {0.05, 0.05}, {-0.05, 0.05}}) {
    vg::Point2 p;
    p.x(x);
    p.y(y);
    o.top_surface_polygon_scs().push_back(p);
  }
  o.dimensions_m().x(0.1);
  o.dimensions_m().y(0.1);
  o.dimensions_m().z(0.1);
  o.mass_kg(0.25);
  o.mass_source(vg::MASS_SOLID_FILL_RATE);
  o.material("wood");
  o.quality_flags(quality_flags);
  e.objects().push_back(o);
  return e;
}

inline vg::GraspCommand command(int sec, bool feasible = true) {
  vg::GraspCommand g;
  g.header().stamp(stamp(sec, 200));
  g.header().source_stamp(stamp(sec));
  vg::Grasp a;
  a.object_id(7);
  a.feasible(feasible);
  a.reason(feasible ? "" : "no vacuum level is strong enough");
  a.tcp_in_rcs(pose(1.1, 0.0, 0.95));
  a.cup_centers_rcs()[0].x(1.08);
  a.cup_centers_rcs()[0].z(0.95);
  a.cup_centers_rcs()[1].x(1.12);
  a.cup_centers_rcs()[1].z(0.95);
  a.vacuum_force_min_n(2.5);
  a.has_vacuum_level(feasible);
  a.vacuum_level().name("I");
  a.vacuum_level().pressure_bar(0.6);
  a.solve_ms(3);
  g.grasps().push_back(a);
  return g;
}

}  // namespace hmi_test
