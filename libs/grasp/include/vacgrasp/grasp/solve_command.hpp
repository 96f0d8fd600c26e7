// `vacgrasp solve PROBLEM.yaml [--json] [--solver ipopt|lp]` (MODEL.md section 5).
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include <vacgrasp/grasp/solver.hpp>

namespace vacgrasp::grasp {

// `args` are the words after `vacgrasp solve` (a leading "solve" is skipped).
// Returns the process exit code: 0 when solved (feasible or not), 1 when the
// problem file is malformed or unreadable, 2 for a usage error.
int run_solve_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// The JSON object of section 5 (fields and order exactly as documented,
// numbers at full precision, null where there is nothing to report).
std::string solution_json(const GraspSolution& solution, const GraspProblem& problem);

}  // namespace vacgrasp::grasp
