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

}  // namespace vacgrasp::perception::detail
