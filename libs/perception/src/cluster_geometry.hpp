// Geometry inside one cluster's estimation (estimate.cc): the lying cylinder's
// section and the robust width of a footprint. Kept apart from estimate.cc so
// each piece has its own tests (tests/libs/perception/cluster_geometry_test.cc).
#pragma once

#include <vector>

#include <Eigen/Core>

namespace vacgrasp::perception::detail {

// A circle resting on the table in a lying cylinder's end view: centre (c, r),
// radius r, so the crest is at height 2 r.
struct TableCircle {
  bool ok = false;
  double c = 0;    // centre across the axis (end-view u), m
  double r = 0;    // radius = centre height, m
  double rms = 0;  // rms radial residual over the points of the final fit, m
  int used = 0;    // points in the final fit
};

// Fits a circle tangent to the table (h = 0) to end-view points (u, h) by
// Gauss-Newton on (c, r) from (c0, r0); refits on the upper half (h >= r); then
// on the cap whose normals are within 45 deg of up (h >= 1.71 r) when the cap's
// centre differs from the half's by more than 3 standard errors of their
// difference and more than 1 mm, and the cap spans >= 4 samples across. Why:
// the lower flank is where a time-of-flight camera's light, reflected by the
// table into the concave corner under the cylinder, comes back late (multipath:
// ranges 5-10 mm long on a 5 cm cylinder); a surface tilted by t from up sees
// the table under the view factor (1 - cos t) / 2 (15 % on the cap, 50 % on the
// flank). The table tangency plus an upper arc determine c and r on their own.
// spacing_m: the points' sample spacing across the axis (the cap is used only
// when it spans at least 4 samples).
TableCircle fit_circle_on_table(const std::vector<Eigen::Vector2d>& pts, double c0, double r0, double spacing_m);

// ---- The visible top of a partly visible object (issue 13: occluded and
// border-cut tops, container rims).

// One point of a cluster's top band (within the estimator's top tolerance of
// the top level): its flat region of the top-view raster (-1 when its cell is
// not flat), its raster cell and its position in the top plane.
struct TopBandPoint {
  int region = -1;
  int cell = -1;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();
};

struct VisibleTop {
  std::vector<char> region_in_top;  // per flat region: 1 when it is a piece of the top
  int pieces = 0;                   // regions in the top (the largest included)
  bool rim = false;                 // the flat pieces hold less than half the band: the top is the whole band
  std::size_t cells = 0;            // raster cells of the visible top
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // area centroid of the visible top (top plane)
};

// The top of one cluster as the camera sees it. Its pieces: the largest flat
// region of the top band and every other flat region of the band that spans at
// least min_region_cells cells (flat and at the top level is what the
// estimator calls top: an object cut by a nearer one, the occlusion join's
// clusters, shows its one top as several such pieces). With join_pieces false
// (a cluster that may hold several objects) the top is the largest region
// alone. When the pieces hold less than half of the band's points the top is
// not a plate but a rim (a container's, with the inner and outer walls' upper
// millimetres in the band): the top is then the whole band (rim = true). The
// centroid is the mean of the per-cell means of the top's points: every
// visible cell weighs the same, so it is the visible area's centroid, not the
// point density's (walls seen edge-on pile points up on the rim) nor a guessed
// extent's (the convex hull of the pieces spans what an occluder hides).
VisibleTop visible_top(const std::vector<TopBandPoint>& band, int regions, int largest_region,
                       std::size_t min_region_cells, bool join_pieces);

}  // namespace vacgrasp::perception::detail
