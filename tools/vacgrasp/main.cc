// vacgrasp: the one command-line entry point, in the habits of the ROS 2 CLI.
#include <cstring>
#include <iostream>
#include <string>
#include <vector>

#include <vacgrasp/runtime/allocator.hpp>

#include "commands.hpp"

namespace {

struct Verb {
  const char* name;
  const char* summary;
  vacgrasp::cli::Command run;
};

// The verbs of this build: those whose library was left out
// (-DVACGRASP_EXCLUDE=mcap, ...) are left out here too.
const std::vector<Verb>& verbs() {
  namespace cli = vacgrasp::cli;
  static const std::vector<Verb> table{
      {"run", "run a graph (or part of it: --only) until stopped", cli::run_command},
      {"graph", "print or draw (--dot) the wiring of a graph file", cli::graph_command},
      {"topic", "list, echo or measure the rate of live topics", cli::topic_command},
#ifdef VACGRASP_CLI_HAS_MCAP
      {"record", "record topics to an MCAP file (the recorder component)", cli::record_command},
      {"play", "play MCAP recordings back onto their topics (the player component)", cli::play_command},
#endif
      {"plugins", "list the component plugins the runtime can load (--describe NAME: ports, parameters)", cli::plugins_command},
#ifdef VACGRASP_CLI_HAS_GRASP
      {"solve", "solve one grasp problem file (MODEL.md section 5)", cli::solve_command},
#endif
#ifdef VACGRASP_CLI_HAS_PLAN
      {"plan", "perceive (and plan) one cloud file, print JSON", cli::plan_command},
#endif
#ifdef VACGRASP_CLI_HAS_MCAP
      {"bag", "inspect, recover and compare MCAP recordings", cli::bag_command},
#endif
  };
  return table;
}

void usage(std::ostream& out) {
  out << "usage: vacgrasp <command> [args]   (vacgrasp <command> --help for its options)\n\ncommands:\n";
  for (const auto& v : verbs()) out << "  " << v.name << std::string(10 - std::strlen(v.name), ' ') << v.summary << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  vacgrasp::tune_allocator_for_large_samples();
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    usage(argc < 2 ? std::cerr : std::cout);
    return argc < 2 ? 2 : 0;
  }
  const std::string verb = argv[1];
  std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& v : verbs()) {
    if (verb == v.name) {
      try {
        return v.run(args, std::cout, std::cerr);
      } catch (const std::exception& e) {
        std::cerr << "vacgrasp " << verb << ": " << e.what() << "\n";
        return 1;
      }
    }
  }
  std::cerr << "vacgrasp: unknown command '" << verb << "'\n";
  usage(std::cerr);
  return 2;
}
