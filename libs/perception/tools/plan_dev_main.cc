// Development entry point for `vacgrasp plan` (the lead wires run_plan_command
// into the `vacgrasp` executable).
#include <iostream>

#include "vacgrasp/perception/plan_command.hpp"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (!args.empty() && args.front() == "plan") args.erase(args.begin());
  return vacgrasp::perception::run_plan_command(args, std::cout, std::cerr);
}
