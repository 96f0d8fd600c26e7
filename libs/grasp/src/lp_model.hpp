// Internal: the section-3 LP as a Clp model, for a fixed yaw and either a
// fixed or a free cup midpoint P (moments are taken about P, so the model
// stays linear in P for a fixed yaw).
#pragma once

#include <optional>
#include <vector>

#include <vacgrasp/grasp/geometry.hpp>
#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp::detail {

struct LpRequest {
  const GraspProblem* problem = nullptr;
  std::vector<LoadCase> cases;           // the cases to include (all share F_v and P)
  double yaw_rad = 0.0;
  bool position_free = false;            // P variable, inside the midpoint region
  Vec2 position;                         // used when !position_free
  const std::vector<HalfPlane>* edges = nullptr;  // needed when position_free
  bool relax_friction = false;           // drop the friction and torsion bounds (diagnosis)
  // Set: second stage. F_v <= cap and minimise |P|^2 (ties go nearest the SCS origin).
  std::optional<double> force_cap_n;
  // With force_cap_n: minimise max(|x|, |y|) instead (an LP; GLPK only).
  bool minimise_linf_position = false;
};

enum class LpStatus { optimal, infeasible, failed };

struct LpResult {
  LpStatus status = LpStatus::failed;
  double force_n = 0.0;
  Vec2 position;
  // solve_glpk only, when optimal: every column (F_v, x, y, then per case and
  // cup N, Tx, Ty[, Mx, My, Mz]), the columns' reduced costs and the rows'
  // duals (per case: force x, y, z, moment about P x, y, z, then per cup the
  // two rows of each bound-by-N in that order; then one row per edge), in
  // GLPK's sign convention (reduced cost = c - A' dual). The ipopt solver
  // warm-starts from them.
  std::vector<double> columns, column_duals, row_duals;
};

LpResult solve_clp(const LpRequest& request);
// The same model in GLPK (about 20x less per-call overhead than Clp on these
// tiny LPs); the QP stage is delegated to Clp.
LpResult solve_glpk(const LpRequest& request);
// The same LP at each yaw of `yaws_rad` (request.yaw_rad ignored), each solve
// starting from the previous one's optimal basis: several times faster than
// independent solves for a sweep of nearby yaws. One result per yaw.
std::vector<LpResult> solve_glpk_sweep(const LpRequest& request, const std::vector<double>& yaws_rad);

}  // namespace vacgrasp::grasp::detail
