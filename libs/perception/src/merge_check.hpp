// Helpers of merge_check.cc exposed for its tests.
#pragma once

#include <Eigen/Core>

namespace vacgrasp::perception::detail {

// The slope (c1, c2) of the least-squares plane h = c0 + c1 x + c2 y of one top-view
// window: A the normal matrix (s, sx, sy; sx, sxx, sxy; sy, sxy, syy), rhs (sh, sxh, syh).
// Exactly what A.ldlt().solve(rhs) gives in c(1), c(2) (up to the sign of a zero): a
// window symmetric about its cell (all 9 cells, the usual case inside a top) has
// sx = sy = sxy = 0 exactly, and then Eigen's LDLT is a permutation of the diagonal
// with unit L (its updates subtract exact zeros) and its solve divides each right
// side by its diagonal entry: the same divisions, made directly. Anything else (a
// nonzero off-diagonal, a diagonal entry at or below DBL_MIN, a non-finite
// quotient) goes to the LDLT.
Eigen::Vector2d cell_plane_slope(const Eigen::Matrix3d& A, const Eigen::Vector3d& rhs);

// How far (in slope, rise over run) Cramer's rule and the LDLT may be trusted to
// agree on a top-view window's slope. Both solve a 3 x 3 system whose scaled form
// (x, y in cells) has a condition number of at most ~100 for any 5..9 of the 9
// cells, so they differ by ~1e2 x 2.2e-16 x (height / cell) <= ~1e-11 for heights
// of a metre at a 2 mm cell; 1e-7 leaves four orders of magnitude (the test
// CellSlopeWithinIsTheLdltDecision measures the largest difference).
constexpr double kSlopeAgreement = 1e-7;

// Whether the window's slope is within tan_max: exactly
// std::hypot(cell_plane_slope(A, rhs)) <= tan_max. A window not symmetric about
// its cell (the LDLT case of cell_plane_slope, the costly one) is solved by
// Cramer's rule first and decided by it when its slope is more than
// kSlopeAgreement away from tan_max; otherwise (or a non-finite result) the
// LDLT decides, as before. A diagonal A (the full window) is decided from the
// sum of the slope's squares when it is clear of tan_max^2 by a relative 1e-9
// (far beyond its rounding), else by the hypot as before.
bool cell_slope_within(const Eigen::Matrix3d& A, const Eigen::Vector3d& rhs, double tan_max);

}  // namespace vacgrasp::perception::detail
