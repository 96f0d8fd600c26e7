// Rigid transforms over the message types' Pose, for drawing: camera
// projection of CCS points and the robot-to-camera transform that an
// object's two poses imply. Header-only, no Eigen: a dozen lines of algebra.
#pragma once

#include <cmath>
#include <optional>

#include <vacgrasp/messages.hpp>

namespace vacgrasp {
namespace hmi {

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
struct Quat {
  double x = 0, y = 0, z = 0, w = 1;
};
// p_parent = R(q) p_child + t
struct Transform {
  Quat q;
  Vec3 t;
};

inline Vec3 to_vec(const vg::Vector3& v) { return {v.x(), v.y(), v.z()}; }
inline Transform to_transform(const vg::Pose& p) {
  return {{p.orientation().x(), p.orientation().y(), p.orientation().z(), p.orientation().w()}, to_vec(p.position())};
}

inline Quat normalized(Quat q) {
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!(n > 0)) return {};
  return {q.x / n, q.y / n, q.z / n, q.w / n};
}
inline Quat multiply(const Quat& a, const Quat& b) {
  return {a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y, a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w, a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z};
}
inline Vec3 rotate(const Quat& q, const Vec3& v) {
  // v' = v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
  const Vec3 u{q.x, q.y, q.z};
  const Vec3 c{u.y * v.z - u.z * v.y, u.z * v.x - u.x * v.z, u.x * v.y - u.y * v.x};
  const Vec3 cc{u.y * c.z - u.z * c.y, u.z * c.x - u.x * c.z, u.x * c.y - u.y * c.x};
  return {v.x + 2 * (q.w * c.x + cc.x), v.y + 2 * (q.w * c.y + cc.y), v.z + 2 * (q.w * c.z + cc.z)};
}
inline Vec3 apply(const Transform& T, const Vec3& v) {
  const Vec3 r = rotate(normalized(T.q), v);
  return {r.x + T.t.x, r.y + T.t.y, r.z + T.t.z};
}
inline Transform inverse(const Transform& T) {
  const Quat qi = normalized({-T.q.x, -T.q.y, -T.q.z, T.q.w});
  const Vec3 t = rotate(qi, T.t);
  return {qi, {-t.x, -t.y, -t.z}};
}
inline Transform compose(const Transform& a, const Transform& b) {  // a * b
  return {normalized(multiply(normalized(a.q), normalized(b.q))), apply(a, b.t)};
}

// T_ccs_rcs from one object's pose in both frames: T_ccs_ocs * T_rcs_ocs^-1.
inline Transform ccs_from_rcs(const vg::EstimatedObject& o) {
  return compose(to_transform(o.ocs_in_ccs()), inverse(to_transform(o.ocs_in_rcs())));
}

struct Pixel {
  double u = 0, v = 0;
};
// Pinhole projection of a CCS point; nothing when the intrinsics are unknown
// (fx == 0) or the point is not in front of the camera.
inline std::optional<Pixel> project(const vg::CameraIntrinsics& k, const Vec3& p) {
  if (!(k.fx() > 0) || !(k.fy() > 0) || !(p.z > 1e-6)) return std::nullopt;
  return Pixel{k.fx() * p.x / p.z + k.cx(), k.fy() * p.y / p.z + k.cy()};
}

}  // namespace hmi
}  // namespace vacgrasp
