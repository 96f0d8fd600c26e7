#include <vacgrasp/grasp/solve_command.hpp>

#include <cmath>
#include <exception>

#include <nlohmann/json.hpp>

#include <vacgrasp/grasp/problem_file.hpp>

namespace vacgrasp::grasp {

namespace {

const char* kUsage =
    "usage: vacgrasp solve PROBLEM.yaml [--json] [--solver ipopt|lp]\n"
    "  Solves MODEL.md section 3 for one object: the cup pose that needs the least\n"
    "  vacuum force (or the given pose's force) and the weakest sufficient level.\n"
    "  --json           print one JSON object (MODEL.md section 5)\n"
    "  --solver NAME    ipopt (default: the full NLP) or lp (exact LPs in a yaw search)\n";

}  // namespace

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

int run_solve_command(const std::vector<std::string>& args_in, std::ostream& out, std::ostream& err) {
  std::vector<std::string> args = args_in;
  if (!args.empty() && args[0] == "solve") args.erase(args.begin());
  bool json = false;
  std::string solver_name = "ipopt";
  std::string path;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "--json") {
      json = true;
    } else if (a == "--solver" || a.rfind("--solver=", 0) == 0) {
      if (a == "--solver") {
        if (i + 1 >= args.size()) {
          err << "vacgrasp solve: --solver needs a value (ipopt or lp)\n" << kUsage;
          return 2;
        }
        solver_name = args[++i];
      } else {
        solver_name = a.substr(9);
      }
      if (solver_name != "ipopt" && solver_name != "lp") {
        err << "vacgrasp solve: --solver: expected ipopt or lp, got '" << solver_name << "'\n";
        return 2;
      }
    } else if (a == "--help" || a == "-h") {
      out << kUsage;
      return 0;
    } else if (!a.empty() && a[0] == '-') {
      err << "vacgrasp solve: unknown option '" << a << "'\n" << kUsage;
      return 2;
    } else if (path.empty()) {
      path = a;
    } else {
      err << "vacgrasp solve: one problem file expected, got '" << path << "' and '" << a << "'\n";
      return 2;
    }
  }
  if (path.empty()) {
    err << "vacgrasp solve: missing PROBLEM.yaml\n" << kUsage;
    return 2;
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

}  // namespace vacgrasp::grasp
