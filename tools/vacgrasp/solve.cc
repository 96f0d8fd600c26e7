// vacgrasp solve PROBLEM.yaml [--json] [--solver ipopt|lp] (MODEL.md section 5).
#include <cmath>
#include <exception>
#include <iostream>

#include <nlohmann/json.hpp>

#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include "cli_support.hpp"
#include "commands.hpp"

namespace vacgrasp::cli {

namespace {

using namespace vacgrasp::grasp;

// The JSON of MODEL.md section 5: these fields, in this order.
std::string solution_json(const GraspSolution& s, const GraspProblem& problem) {
  nlohmann::ordered_json j;
  j["feasible"] = s.feasible;
  j["reason"] = s.reason;
  if (s.pose) {
    j["pose"] = {{"x_m", s.pose->x_m}, {"y_m", s.pose->y_m}, {"yaw_deg", s.pose->yaw_rad * 180.0 / M_PI}};
    const auto cups = cup_centers(*s.pose, problem.gripper.cup_distance_m);
    j["cup_centers_m"] = nlohmann::ordered_json::array({{cups[0].x, cups[0].y}, {cups[1].x, cups[1].y}});
  } else {
    j["pose"] = nullptr;
    j["cup_centers_m"] = nullptr;
  }
  if (s.vacuum_force_min_n) j["vacuum_force_min_n"] = *s.vacuum_force_min_n;
  else j["vacuum_force_min_n"] = nullptr;
  if (s.vacuum_level) {
    j["vacuum_level"] = {{"name", s.vacuum_level->name},
                         {"pressure_bar", s.vacuum_level->pressure_bar},
                         {"force_n", s.vacuum_level->force_n}};
  } else {
    j["vacuum_level"] = nullptr;
  }
  j["solver"] = s.solver;
  j["solve_ms"] = s.solve_ms;
  return j.dump();  // nlohmann prints doubles round-trip exact (17 significant digits at most)
}

}  // namespace

int solve_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  bool json = false;
  std::string solver_name = "ipopt";
  std::string path;
  CLI::App app("Solves MODEL.md section 3 for one object: the cup pose that needs the least\n"
               "vacuum force (or the given pose's force) and the weakest sufficient level.",
               "vacgrasp solve");
  app.add_option("PROBLEM", path, "the problem file (YAML, MODEL.md section 5)")->type_name("PROBLEM.yaml");
  app.add_flag("--json", json, "print one JSON object (MODEL.md section 5)");
  app.add_option("--solver", solver_name, "ipopt (default: the full NLP) or lp (exact LPs in a yaw search)")
      ->check(one_of({"ipopt", "lp"}))->type_name("NAME");
  try {
    if (!parse_args(app, args, out)) return 0;
    if (path.empty()) throw UsageError("missing PROBLEM.yaml");
  } catch (const UsageError& e) {
    return usage_error(err, "solve", e.what());
  }
  GraspProblem problem;
  try {
    problem = parse_problem_file(path);
  } catch (const std::exception& e) {
    err << e.what() << "\n";
    return 1;
  }
  GraspSolution solution;
  try {
    solution = make_solver(solver_name)->solve(problem);
  } catch (const std::exception& e) {
    err << path << ": " << e.what() << "\n";
    return 1;
  }
  if (json) {
    out << solution_json(solution, problem) << "\n";
    return 0;
  }
  out << (solution.feasible ? "feasible" : "infeasible") << " (solver " << solution.solver << ", "
      << solution.solve_ms << " ms)\n";
  if (!solution.reason.empty()) out << "reason: " << solution.reason << "\n";
  if (solution.pose) {
    const auto cups = cup_centers(*solution.pose, problem.gripper.cup_distance_m);
    out << "pose (SCS): x " << solution.pose->x_m << " m, y " << solution.pose->y_m << " m, yaw "
        << solution.pose->yaw_rad * 180.0 / M_PI << " deg\n"
        << "cups (SCS): (" << cups[0].x << ", " << cups[0].y << ") m and (" << cups[1].x << ", " << cups[1].y
        << ") m\n";
  }
  if (solution.vacuum_force_min_n) {
    out << "F_v,min: " << *solution.vacuum_force_min_n << " N per cup";
    if (!solution.limited_by.empty() && solution.binding_case >= 0)
      out << " (" << case_label(problem, solution.binding_case) << ", set by " << solution.limited_by << ")";
    out << "\n";
  }
  if (solution.vacuum_level) {
    out << "vacuum level: " << solution.vacuum_level->name << " (" << solution.vacuum_level->pressure_bar << " bar, "
        << solution.vacuum_level->force_n << " N per cup)\n";
  } else {
    out << "vacuum level: none sufficient\n";
  }
  return 0;
}

}  // namespace vacgrasp::cli
