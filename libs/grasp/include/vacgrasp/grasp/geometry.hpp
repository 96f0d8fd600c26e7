// Planar geometry of the cups on a convex surface polygon (SCS x-y plane).
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp {

// One edge of a convex CCW polygon as a half-plane: inside is normal . p <= offset.
struct HalfPlane {
  Vec2 normal;      // outward unit normal
  double offset = 0.0;
};

// Throws std::invalid_argument ("surface_polygon_m: ...") unless the polygon has
// at least 3 vertices, no repeated vertex, and is convex and counter-clockwise.
void check_convex_ccw(const std::vector<Vec2>& polygon);

std::vector<HalfPlane> edge_half_planes(const std::vector<Vec2>& polygon);

// A disk of radius r lies in a convex polygon iff its centre is at distance
// >= r inside every edge. Returns the smallest signed clearance
// (distance inside minus r) over the edges, and the edge index in `edge`.
double disk_clearance_m(const std::vector<HalfPlane>& edges, Vec2 centre, double radius_m,
                        int* edge = nullptr);

// The convex region of cup midpoints P for which both cup disks of a gripper
// at this yaw lie in the polygon: every edge moved inwards by
// r + (d/2)|n . u|. Empty when the cups do not fit at this yaw.
std::vector<Vec2> midpoint_region(const std::vector<HalfPlane>& edges, double cup_radius_m,
                                  double cup_distance_m, double yaw_rad);

// Clips a convex polygon by a half-plane (Sutherland-Hodgman, one plane).
std::vector<Vec2> clip(const std::vector<Vec2>& polygon, const HalfPlane& plane);

double polygon_area(const std::vector<Vec2>& polygon);
Vec2 polygon_centroid(const std::vector<Vec2>& polygon);
// The point of a convex polygon nearest to q (q itself when inside).
Vec2 nearest_point(const std::vector<Vec2>& polygon, Vec2 q);

// "" when both cups of `pose` lie on the surface; else which cup leaves it,
// over which edge and by how much.
std::string cups_off_surface_reason(const std::vector<Vec2>& polygon, const SurfacePose& pose,
                                    const Gripper& gripper);

}  // namespace vacgrasp::grasp
