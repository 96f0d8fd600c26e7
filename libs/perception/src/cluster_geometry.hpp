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

// ---- A square section: a lying batten, not a cylinder.

// An end view (u, h) fitted as a rectangle's top face (h = top) and its one
// visible side wall (u = wall): each point goes to the nearer of the two lines,
// each line takes the median of its points, five times from (top0, the median
// u of the points more than band_m below top0). far: the top face's far edge
// (its points' extreme u on the side away from the wall), from the points
// within 2.5 robust sigmas (MAD, at least 1 mm) of the face's height only:
// mixed pixels past the far edge lie between the face and the table behind
// it, below the face yet nearer its line than the wall's. rms: of the points'
// distances to the nearer line.
struct SquareSection {
  bool ok = false;
  double top = 0, wall = 0, far = 0, rms = 0;
};
SquareSection fit_square_section(const std::vector<Eigen::Vector2d>& pts, double top0, double band_m);

// A square section and the circle fitted to the same points describe one
// object: a square's points give a circle of about its side as diameter (1.0-1.1
// x on the batten), so its width and height are within a quarter of 2 r. A
// round section whose lower flank a ToF camera bends (a 4 cm stick) can fit
// two lines better than a circle on its upper half, with a width 60 % of 2 r.
bool square_matches_circle(const SquareSection& sq, double r);

// rms distance of end-view points to the circle centred at (c, r) of radius r.
double table_circle_rms(const std::vector<Eigen::Vector2d>& pts, double c, double r);

// A square section rather than a round one: its two-line fit explains the end
// view with less than kSquareOverRoundRms of the circle's rms (the same points).
// On a 2 x 2 cm batten the circle passes its gate (rms < 2.5 mm: the corner is
// within the noise of a circle) but the lines fit better, 0.60-0.74 of its rms
// (Kinect, 0.6-1.0 m); a round section gives 0.9-1.1 on a 2 cm stick and 1.5-2.2
// on the 4-5 cm cylinders. Between the two: 0.8.
constexpr double kSquareOverRoundRms = 0.8;

// ---- A top's tilt from the table: resolved or noise.

// The tilt of a top's plane from the table, with its standard error from the
// top's own points: h = a + b x + c y fitted by least squares to points (x, y,
// h) in the table frame (h up), the tilt the slope vector (b, c); its standard
// error by a delete-one-block jackknife over a kTiltBlocks x kTiltBlocks grid
// of the points' extent (blocks holding no point are skipped). Why blocks and
// not the points' own scatter: depth noise is correlated over the sensor's
// matching or filtering window (an active stereo camera's disparity is one
// value per correlation window, a ToF camera's per lens footprint), so a top
// of 200 points at 1 m may hold 20 independent samples, and the usual
// standard error from 200 residuals is too small by sqrt(10). A block larger
// than that window carries its whole error; the jackknife's spread over the
// blocks is then the tilt's true uncertainty, whatever the window's size up to
// a block. resolved: the tilt exceeds kTiltSigmas standard errors and at least
// kTiltBlocksMin blocks held points; otherwise the top is parallel to the
// table within what its points can tell (then the table's normal, fitted to
// thousands of points, is the better estimate of its direction).
struct TopTilt {
  bool ok = false;        // enough points and blocks to judge
  Eigen::Vector2d slope = Eigen::Vector2d::Zero();  // (dh/dx, dh/dy)
  double tilt_rad = 0;    // atan |slope|
  double se_rad = 0;      // jackknife standard error of the slope along its direction, as an angle
  int blocks = 0;         // non-empty blocks
  bool resolved = false;  // tilt_rad > kTiltSigmas * se_rad
};
constexpr int kTiltBlocks = 3;
constexpr int kTiltBlocksMin = 4;
constexpr double kTiltSigmas = 3.0;
TopTilt top_tilt(const std::vector<Eigen::Vector3d>& xyh);

// ---- The fill test's points (eq. 3).

// The i-th point (i >= 1) of the Halton sequence in base `base` (2, 3, 5 for
// x, y, z), shifted by shift_unit in [0, 1) modulo 1 (Cranley-Patterson): the
// K_T points of the fill test. Why not K_T draws of the seed: the draws are
// the same every frame, so their sampling error is a fixed bias of every
// estimate of one shape (a disc in its square: +0.9 % from std::mt19937(7)'s
// (x, y) pairs, +1.9 % from its (y, z) pairs); the sequence's error on such a
// shape is ~(log K)^3 / K, under 0.5 % at K = 4000 (test
// ThinObjects.FillPointsPutPiOverFourInADisc).
double halton_unit(unsigned i, unsigned base, double shift_unit);

// ---- A lying cylinder's length in the fill test (eq. 3).

// The fraction of [x0, x1] along a lying cylinder's axis that its body
// covers: a column of the top silhouette (cells on[b * nx + a], column a
// spanning [origin_x + a cell, origin_x + (a + 1) cell)) counts when any row of
// the section (|row - crest_row| <= section_rows) is on in it. Why: the model
// of a lying cylinder is one section along its whole length, so a position
// along the axis holds the body when any line across the section saw it; a
// gap in one row is a sampling dropout. One row (the crest's or the nearest
// one at least half as full) lost 5-40 % of a 2 cm stick's length at 1 m on a
// time-of-flight camera (cells of 6 mm, two of the four rows patchy), and the
// fill rate and mass with it (-7 % to -25 %). Rows off the crest may carry
// mixed pixels past the ends: [x0, x1] (dense_axis_extent) bounds them.
double cylinder_length_fraction(const std::vector<unsigned char>& on, int nx, int ny, double origin_x, double cell,
                                int crest_row, int section_rows, double x0, double x1);

// The ends of a lying cylinder along its axis: where the density of its points
// along the axis falls below half its median. Why: mixed ("flying") pixels at
// an end lie on the lines of sight past the end's silhouette, spread over
// centimetres along the axis when the axis is not across the view (a 45 deg
// cylinder on a ToF camera: the extent of all points put the origin 4.6-4.9 mm
// off along the axis), but they are one pixel per silhouette pixel, a few per
// bin against the body's dozens. An end with at most one sparse bin past it is
// sharp (no mixed pixels: a structured-light or stereo camera) and stays at the
// extreme point; past a sparse tail of two bins or more the end is placed
// inside the last dense bin by the bin's fill (its count over the median), and
// the next bin out adds its fill too (an end within a bin of the crossing). x: the points'
// coordinates along the axis; [x0, x1] their extent; bin_m: the bin width
// (the raster cell). Returns {x0, x1} when the profile has fewer than 4 bins.
struct AxisExtent {
  double lo = 0, hi = 0;
};
AxisExtent dense_axis_extent(const std::vector<double>& x, double x0, double x1, double bin_m);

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
