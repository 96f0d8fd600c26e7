#include <vacgrasp/grasp/seal_check.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "format.hpp"

namespace vacgrasp::grasp {

SurfaceSampling estimate_sampling(const std::vector<float>& xyz, double area_m2) {
  SurfaceSampling out;
  const std::size_t n = xyz.size() / 3;
  if (n < 2) return out;
  double sum_z2 = 0.0;
  for (std::size_t i = 0; i < n; ++i) sum_z2 += static_cast<double>(xyz[3 * i + 2]) * xyz[3 * i + 2];
  out.noise_sigma_m = std::sqrt(sum_z2 / static_cast<double>(n));
  // Median nearest-neighbour distance of up to 64 evenly chosen points.
  const std::size_t samples = std::min<std::size_t>(64, n);
  std::vector<double> nearest;
  for (std::size_t k = 0; k < samples; ++k) {
    const std::size_t i = k * n / samples;
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j) {
      if (j == i) continue;
      const double d = std::hypot(xyz[3 * i] - xyz[3 * j], xyz[3 * i + 1] - xyz[3 * j + 1]);
      if (d > 0) best = std::min(best, d);
    }
    if (std::isfinite(best)) nearest.push_back(best);
  }
  if (nearest.empty()) return out;
  std::nth_element(nearest.begin(), nearest.begin() + nearest.size() / 2, nearest.end());
  const double nn = nearest[nearest.size() / 2];
  // Area per point divided by the fine spacing gives the coarse one.
  const double coarse = area_m2 > 0 ? area_m2 / (static_cast<double>(n) * nn) : nn;
  out.point_spacing_m = std::max(nn, coarse);
  return out;
}

SealCheckResult check_seal(const std::vector<float>& xyz, Vec2 centre, double radius, const SealCheckParams& prm) {
  SealCheckResult out;
  std::vector<double> xs, ys, zs, angles;
  const double band = std::max(prm.ring_band_m, prm.point_spacing_m);
  const double max_gap_deg =
      std::max(prm.max_gap_deg, 2.0 * prm.point_spacing_m / std::max(radius, 1e-6) * 180.0 / M_PI);
  const double flatness_limit_m = std::max(prm.flatness_tolerance_m, 2.0 * prm.noise_sigma_m);
  const double inner = std::max(0.0, radius - 0.5 * band), outer = radius + 0.5 * band;
  for (std::size_t i = 0; i + 2 < xyz.size(); i += 3) {
    const double dx = xyz[i] - centre.x, dy = xyz[i + 1] - centre.y;
    const double rr = std::hypot(dx, dy);
    if (!std::isfinite(rr) || !std::isfinite(xyz[i + 2]) || rr < inner || rr > outer) continue;
    angles.push_back(std::atan2(dy, dx) * 180.0 / M_PI);
    xs.push_back(xyz[i]);
    ys.push_back(xyz[i + 1]);
    zs.push_back(xyz[i + 2]);
  }
  out.points_under_lip = static_cast<int>(xs.size());
  std::ostringstream why;
  if (out.points_under_lip < 3) {
    why << "no measured surface under the lip (" << out.points_under_lip << " points within " << fmt(inner) << "-"
        << fmt(outer) << " m of the cup centre): the cup would sit on a hole or beside the object";
    out.reason = why.str();
    return out;
  }
  std::sort(angles.begin(), angles.end());
  out.largest_gap_deg = angles.front() + 360.0 - angles.back();
  for (std::size_t i = 1; i < angles.size(); ++i) out.largest_gap_deg = std::max(out.largest_gap_deg, angles[i] - angles[i - 1]);
  if (out.largest_gap_deg > max_gap_deg) {
    why << "the lip ring has a gap: no measured point over " << fmt(out.largest_gap_deg) << " deg of it (limit "
        << fmt(max_gap_deg) << " deg): an edge or a hole under the lip";
    out.reason = why.str();
    return out;
  }
  // Least-squares plane z = a x + b y + c through the lip points (centred for conditioning).
  const double n = static_cast<double>(xs.size());
  double mx = 0, my = 0, mz = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) { mx += xs[i]; my += ys[i]; mz += zs[i]; }
  mx /= n; my /= n; mz /= n;
  double sxx = 0, sxy = 0, syy = 0, sxz = 0, syz = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double x = xs[i] - mx, y = ys[i] - my, z = zs[i] - mz;
    sxx += x * x; sxy += x * y; syy += y * y; sxz += x * z; syz += y * z;
  }
  const double det = sxx * syy - sxy * sxy;
  double a = 0, b = 0;
  if (std::abs(det) > 1e-30) {
    a = (sxz * syy - syz * sxy) / det;
    b = (syz * sxx - sxz * sxy) / det;
  }
  std::vector<double> deviation;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double fit = mz + a * (xs[i] - mx) + b * (ys[i] - my);
    // distance to the plane, not the vertical residual
    deviation.push_back(std::abs(zs[i] - fit) / std::sqrt(1 + a * a + b * b));
  }
  // The 90th percentile: one noisy pixel is not an edge.
  const std::size_t p90 = std::min(deviation.size() - 1, (deviation.size() * 9) / 10);
  std::nth_element(deviation.begin(), deviation.begin() + static_cast<std::ptrdiff_t>(p90), deviation.end());
  out.max_deviation_m = deviation[p90];
  out.tilt_deg = std::atan(std::hypot(a, b)) * 180.0 / M_PI;
  if (out.max_deviation_m > flatness_limit_m) {
    why << "the surface under the lip is not flat: 10% of the lip points are more than " << fmt(out.max_deviation_m)
        << " m off the lip plane (limit " << fmt(flatness_limit_m)
        << " m): an edge, a step or a curvature too tight for the lip";
    out.reason = why.str();
    return out;
  }
  if (out.tilt_deg > prm.max_tilt_deg) {
    why << "the surface under the lip is tilted " << fmt(out.tilt_deg) << " deg from the top surface (limit "
        << fmt(prm.max_tilt_deg) << " deg)";
    out.reason = why.str();
    return out;
  }
  out.ok = true;
  return out;
}

std::string seal_reason(const std::vector<float>& xyz, const SurfacePose& pose, const Gripper& gripper,
                        const SealCheckParams& params) {
  const auto cups = cup_centers(pose, gripper.cup_distance_m);
  std::string why;
  for (int i = 0; i < 2; ++i) {
    const SealCheckResult r = check_seal(xyz, cups[static_cast<std::size_t>(i)], gripper.cup_radius_m, params);
    if (!r.ok) {
      why += (why.empty() ? "" : "; ") + std::string("cup ") + std::to_string(i + 1) + " at (" + fmt(cups[i].x) +
             ", " + fmt(cups[i].y) + ") m: " + r.reason;
    }
  }
  return why;
}

}  // namespace vacgrasp::grasp
