// A tiny analytic ray-caster for perception tests and benchmarks: a table (and
// optionally a floor below it), boxes, lying and standing cylinders, seen by a
// pinhole camera, with optional Gaussian depth noise growing with z^2.
// World frame: Z up, table top z = 0.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vacgrasp/perception/perception.hpp"

namespace vg_test {

struct Shape {
  enum Kind { kBox, kLyingCylinder, kStandingCylinder } kind = kBox;
  Eigen::Vector3d size{0.1, 0.07, 0.12};  // box: l w h; lying cylinder: length, 2r, 2r; standing: 2r, 2r, h
  Eigen::Vector2d center_xy{0, 0};
  double yaw_rad = 0;
  double base_z = 0;                      // stacked objects: the height of what it stands on
  std::optional<Eigen::Vector3i> rgb;     // colour (0-255) when the scene is rendered with colour
  double radius() const { return 0.5 * size.y(); }
  Eigen::Vector3d centroid_world() const { return {center_xy.x(), center_xy.y(), base_z + 0.5 * size.z()}; }
  Eigen::Vector3d top_center_world() const { return {center_xy.x(), center_xy.y(), base_z + size.z()}; }
  double volume() const {
    if (kind == kBox) return size.prod();
    if (kind == kLyingCylinder) return M_PI * radius() * radius() * size.x();
    return M_PI * 0.25 * size.x() * size.x() * size.z();
  }
};

struct Scene {
  int width = 640, height = 480;
  double fx = 525, fy = 525, cx = 319.5, cy = 239.5;
  double cam_distance_m = 0.9, cam_elevation_deg = 50;  // camera looks at the world origin
  double cam_azimuth_deg = 0;
  Eigen::Vector2d table_half_m{0.6, 0.45};
  std::optional<double> floor_z;                         // a floor plane at this z, everywhere
  std::vector<Shape> shapes;
  double noise_sigma_at_1m = 0.0;                        // axial sigma = k z^2
  unsigned seed = 1;

  // Camera to world.
  Eigen::Isometry3d T_world_ccs() const {
    const double el = cam_elevation_deg * M_PI / 180, az = cam_azimuth_deg * M_PI / 180;
    const Eigen::Vector3d eye(cam_distance_m * std::cos(el) * std::sin(az), -cam_distance_m * std::cos(el) * std::cos(az),
                              cam_distance_m * std::sin(el));
    const Eigen::Vector3d zc = (-eye).normalized();
    Eigen::Vector3d xc = zc.cross(Eigen::Vector3d::UnitZ()).normalized();
    const Eigen::Vector3d yc = zc.cross(xc);
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear().col(0) = xc;
    T.linear().col(1) = yc;
    T.linear().col(2) = zc;
    T.translation() = eye;
    return T;
  }
  Eigen::Vector3d to_ccs(const Eigen::Vector3d& w) const { return T_world_ccs().inverse() * w; }
  Eigen::Vector3d dir_to_ccs(const Eigen::Vector3d& w) const { return T_world_ccs().linear().transpose() * w; }
  // The true table top (world z = 0) in CCS, its normal up (towards the camera).
  vacgrasp::perception::Plane table_ccs() const {
    const Eigen::Vector3d n = dir_to_ccs(Eigen::Vector3d::UnitZ());
    return {n, -n.dot(to_ccs(Eigen::Vector3d::Zero()))};
  }
};

inline double hit_box(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  // Into the box frame.
  const double c = std::cos(-s.yaw_rad), sn = std::sin(-s.yaw_rad);
  auto rot = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(c * v.x() - sn * v.y(), sn * v.x() + c * v.y(), v.z()); };
  const Eigen::Vector3d ol = rot(o - Eigen::Vector3d(s.center_xy.x(), s.center_xy.y(), s.base_z));
  const Eigen::Vector3d dl = rot(d);
  const Eigen::Vector3d lo(-0.5 * s.size.x(), -0.5 * s.size.y(), 0), hi(0.5 * s.size.x(), 0.5 * s.size.y(), s.size.z());
  double t0 = 0, t1 = 1e9;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(dl[a]) < 1e-12) {
      if (ol[a] < lo[a] || ol[a] > hi[a]) return -1;
      continue;
    }
    double ta = (lo[a] - ol[a]) / dl[a], tb = (hi[a] - ol[a]) / dl[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return -1;
  }
  return t0;
}

inline double hit_cylinder(const Shape& s, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  const double c = std::cos(-s.yaw_rad), sn = std::sin(-s.yaw_rad);
  auto rot = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(c * v.x() - sn * v.y(), sn * v.x() + c * v.y(), v.z()); };
  Eigen::Vector3d ol = rot(o - Eigen::Vector3d(s.center_xy.x(), s.center_xy.y(), s.base_z));
  Eigen::Vector3d dl = rot(d);
  double r, half_len;
  // Map to a canonical cylinder with axis along local "a", cross-section coords (p, q).
  int ax;
  Eigen::Vector2d cc;
  if (s.kind == Shape::kLyingCylinder) {
    r = s.radius(); half_len = 0.5 * s.size.x(); ax = 0; cc = {0.0, r};
  } else {
    r = 0.5 * s.size.x(); half_len = 0.5 * s.size.z(); ax = 2; cc = {0.0, 0.0};
    ol.z() -= half_len;
  }
  const int p = ax == 0 ? 1 : 0, q = ax == 0 ? 2 : 1;
  const double op = ol[p] - cc.x(), oq = ol[q] - cc.y();
  const double A = dl[p] * dl[p] + dl[q] * dl[q], B = 2 * (op * dl[p] + oq * dl[q]), C = op * op + oq * oq - r * r;
  double best = -1;
  if (A > 1e-14) {
    const double disc = B * B - 4 * A * C;
    if (disc >= 0) {
      const double t = (-B - std::sqrt(disc)) / (2 * A);
      if (t > 0 && std::abs(ol[ax] + t * dl[ax]) <= half_len) best = t;
    }
  }
  for (double cap : {-half_len, half_len}) {
    if (std::abs(dl[ax]) < 1e-12) continue;
    const double t = (cap - ol[ax]) / dl[ax];
    if (t <= 0) continue;
    const double pp = op + t * dl[p], qq = oq + t * dl[q];
    if (pp * pp + qq * qq <= r * r && (best < 0 || t < best)) best = t;
  }
  return best;
}

inline vacgrasp::perception::Cloud render(const Scene& sc) {
  vacgrasp::perception::Cloud cloud;
  cloud.width = sc.width;
  cloud.height = sc.height;
  cloud.intrinsics = {sc.fx, sc.fy, sc.cx, sc.cy};
  cloud.xyz.assign(3 * static_cast<std::size_t>(sc.width) * sc.height, std::numeric_limits<float>::quiet_NaN());
  // Colour (plain, per shape; the table grey) when any shape has one.
  bool colour = false;
  for (const Shape& s : sc.shapes) colour = colour || s.rgb.has_value();
  if (colour) cloud.rgb.assign(3 * static_cast<std::size_t>(sc.width) * sc.height, 0);
  const Eigen::Isometry3d T = sc.T_world_ccs();
  const Eigen::Vector3d o = T.translation();
  std::mt19937 rng(sc.seed);
  std::normal_distribution<double> gauss(0, 1);
  for (int v = 0; v < sc.height; ++v)
    for (int u = 0; u < sc.width; ++u) {
      const Eigen::Vector3d ray_c((u - sc.cx) / sc.fx, (v - sc.cy) / sc.fy, 1.0);
      const Eigen::Vector3d d = T.linear() * ray_c;  // t = depth z
      double best = -1;
      auto take = [&](double t) { if (t > 0 && (best < 0 || t < best)) best = t; };
      if (d.z() < 0) {
        const double t = -o.z() / d.z();
        const Eigen::Vector3d p = o + t * d;
        if (std::abs(p.x()) <= sc.table_half_m.x() && std::abs(p.y()) <= sc.table_half_m.y()) take(t);
        if (sc.floor_z) take((*sc.floor_z - o.z()) / d.z());
      }
      int hit = -1;  // shape seen at this pixel, -1 table or floor
      for (std::size_t k = 0; k < sc.shapes.size(); ++k) {
        const Shape& s = sc.shapes[k];
        const double before = best;
        take(s.kind == Shape::kBox ? hit_box(s, o, d) : hit_cylinder(s, o, d));
        if (best != before) hit = static_cast<int>(k);
      }
      if (best <= 0) continue;
      if (colour) {
        const Eigen::Vector3i c = hit >= 0 && sc.shapes[hit].rgb ? *sc.shapes[hit].rgb : Eigen::Vector3i(150, 140, 130);
        const std::size_t i = static_cast<std::size_t>(v) * sc.width + u;
        for (int ch = 0; ch < 3; ++ch) cloud.rgb[3 * i + ch] = static_cast<std::uint8_t>(c[ch]);
      }
      double z = best;
      if (sc.noise_sigma_at_1m > 0) z += sc.noise_sigma_at_1m * z * z * gauss(rng);
      const std::size_t i = static_cast<std::size_t>(v) * sc.width + u;
      cloud.xyz[3 * i] = static_cast<float>(ray_c.x() * z);
      cloud.xyz[3 * i + 1] = static_cast<float>(ray_c.y() * z);
      cloud.xyz[3 * i + 2] = static_cast<float>(z);
    }
  return cloud;
}

// Three objects (box, lying cylinder, standing cylinder) on a table, 0.9 m away.
inline Scene three_object_scene(double noise = 0.0015) {
  Scene sc;
  Shape box;
  box.size = {0.10, 0.07, 0.12};
  box.center_xy = {-0.19, 0.03};
  box.yaw_rad = 0.4;
  Shape pin;
  pin.kind = Shape::kLyingCylinder;
  pin.size = {0.30, 0.05, 0.05};
  pin.center_xy = {0.05, -0.05};
  pin.yaw_rad = -0.2;
  Shape bottle;
  bottle.kind = Shape::kStandingCylinder;
  bottle.size = {0.07, 0.07, 0.20};
  bottle.center_xy = {0.18, 0.12};
  sc.shapes = {box, pin, bottle};
  sc.noise_sigma_at_1m = noise;
  return sc;
}

// A flat top seen straight down on the GridScene below: the pixels
// [u0, u1) x [v0, v1) at height_m above the table, cluster `label` (-1: points
// the clustering left in no cluster).
struct FlatTop {
  int u0, u1, v0, v1;
  double height_m;
  int label;
};

// The join tests' layout on the GridScene: one flat top seen in two pieces with
// something between them, cluster 0 over columns [left_u0, left_u1) and
// cluster 1 over [right_u0, right_u1), both on rows [v0, v1), at height_m (the
// right piece at right_height_m when given: two objects of two heights).
struct SplitTop {
  int left_u0, left_u1, right_u0, right_u1, v0, v1;
  double height_m;
  std::optional<double> right_height_m = std::nullopt;
  FlatTop left() const { return {left_u0, left_u1, v0, v1, height_m, 0}; }
  FlatTop right() const { return {right_u0, right_u1, v0, v1, right_height_m.value_or(height_m), 1}; }
};

// The organized working grid of the passes over clusters (side walls, surface
// fragments): a camera looking straight down at a table 1 m below it, so
// height = 1 - z; W x H pixels, 5 mm apart, filled by the test with labelled
// tops and walls (label = cluster per pixel, -1 none).
struct GridScene {
  static constexpr int W = 60, H = 60;
  std::vector<Eigen::Vector3f> pts = std::vector<Eigen::Vector3f>(W * H, Eigen::Vector3f::Constant(NAN));
  std::vector<std::int32_t> label = std::vector<std::int32_t>(W * H, -1);
  std::vector<std::uint8_t> rgb;  // empty: no colour
  vacgrasp::perception::Plane table;
  GridScene() {
    table.normal = Eigen::Vector3d(0, 0, -1);
    table.d = 1.0;
  }
  void set(int u, int v, const Eigen::Vector3f& p, int l) {
    pts[static_cast<std::size_t>(v) * W + u] = p;
    label[static_cast<std::size_t>(v) * W + u] = l;
  }
  // A flat top at `height_m` over pixels [u0, u1) x [v0, v1).
  void top(int u0, int u1, int v0, int v1, double height_m, int l) {
    for (int v = v0; v < v1; ++v)
      for (int u = u0; u < u1; ++u) set(u, v, {0.005f * (u - 30), 0.005f * (v - 30), static_cast<float>(1.0 - height_m)}, l);
  }
  void stamp(const FlatTop& t) { top(t.u0, t.u1, t.v0, t.v1, t.height_m, t.label); }
  void stamp(std::initializer_list<FlatTop> tops) {
    for (const FlatTop& t : tops) stamp(t);
  }
  void stamp(const SplitTop& pieces) { stamp({pieces.left(), pieces.right()}); }
  // The table (height 0, no cluster) on every pixel not set yet: stamp it last.
  void table_around() {
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (!std::isfinite(pts[static_cast<std::size_t>(v) * W + u].x())) top(u, u + 1, v, v + 1, 0.0, -1);
  }
  // A vertical wall in the plane y = y_m, from height top_m down in rows v0.., 5 mm per row.
  void wall(int u0, int u1, int v0, int rows, double y_m, double top_m, int l) {
    for (int r = 0; r < rows; ++r)
      for (int u = u0; u < u1; ++u)
        set(u, v0 + r, {0.005f * (u - 30), static_cast<float>(y_m), static_cast<float>(1.0 - (top_m - 0.005 * r))}, l);
  }
  // Colour per cluster label: a base colour plus a deterministic +-20 pattern
  // (a printed surface's spread).
  void paint(const std::map<int, Eigen::Vector3i>& colour_of) {
    rgb.assign(3 * pts.size(), 0);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      if (label[k] < 0) continue;
      const Eigen::Vector3i c = colour_of.at(label[k]);
      const int wobble = static_cast<int>((k * 7919) % 41) - 20;
      for (int a = 0; a < 3; ++a) rgb[3 * k + a] = static_cast<std::uint8_t>(std::clamp(c[a] + wobble, 0, 255));
    }
  }
};

}  // namespace vg_test
