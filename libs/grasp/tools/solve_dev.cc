// vacgrasp_solve_dev PROBLEM.yaml [--json] [--solver ipopt|lp]: the same as
// `vacgrasp solve`, for development before the CLI wires it in.
#include <iostream>
#include <string>
#include <vector>

#include <vacgrasp/grasp/solve_command.hpp>

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return vacgrasp::grasp::run_solve_command(args, std::cout, std::cerr);
}
