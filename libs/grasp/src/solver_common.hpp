// Internal: what both solvers share: fixed-pose evaluation, candidate
// filtering (seal check), vacuum level choice and the reasons.
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include <vacgrasp/grasp/solver.hpp>

namespace vacgrasp::grasp::detail {

struct Candidate {
  SurfacePose pose;
  double force_n = 0.0;
};

struct SearchOutcome {
  std::vector<Candidate> candidates;  // best first; empty: no pose at all
  std::string reason;                 // when empty: why
  std::uint32_t reject_flags = 0;
};

using Clock = std::chrono::steady_clock;

// Full answer for problem.fixed_pose.
GraspSolution solve_fixed_pose(const GraspProblem& problem, const SolveOptions& options,
                               const std::string& solver, Clock::time_point start);

// Full answer from a search outcome (filters, re-evaluates the chosen pose
// exactly, picks the vacuum level).
GraspSolution finish(const GraspProblem& problem, const SearchOutcome& outcome, const SolveOptions& options,
                     const std::string& solver, Clock::time_point start);

// The weakest level with force_n >= force (1e-9 relative slack for rounding).
const VacuumLevel* weakest_sufficient_level(const Gripper& gripper, double force_n);

// Lexicographic order of candidates: force (to tol), then distance of P from
// the SCS origin (to 1e-9 m), then |yaw|.
bool better_candidate(const Candidate& a, const Candidate& b);
double force_tolerance(double force_n);

// What must be true about the geometry/structure before searching: "" or reason.
SearchOutcome structural_failure(const GraspProblem& problem, const std::vector<double>& yaws);

// Poses spread over the surface (36 yaws x a grid of midpoints; along the
// cup line through the pierce point for the point model), feasible ones only,
// best first: the fallback when a pose filter rejects every optimum.
std::vector<Candidate> spread_candidates(const GraspProblem& problem);

constexpr const char* kNoPoseFound = "no pose found that balances every load case";

// Why a search found no pose although some yaw fits (structure, friction);
// kNoPoseFound when nothing explains it.
std::string explain_no_pose(const GraspProblem& problem, const std::vector<double>& yaws, std::uint32_t& flags);

}  // namespace vacgrasp::grasp::detail

namespace vacgrasp::grasp::detail {
std::unique_ptr<GraspSolver> make_lp_solver();
std::unique_ptr<GraspSolver> make_ipopt_solver();
}  // namespace vacgrasp::grasp::detail
