// The verbs of `vacgrasp`, one file each. Each takes the words after the verb,
// prints to `out` / `err` and returns the exit code (0 fine, 1 failed, 2 usage
// error, 3 configuration error). main.cc lists the verbs this build has.
#pragma once

#include <iosfwd>
#include <string>
#include <vector>

namespace vacgrasp {
namespace cli {

using Command = int (*)(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

int run_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int graph_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int topic_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int plugins_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
// With libs/mcap (VACGRASP_CLI_HAS_MCAP):
int record_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int play_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int bag_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
// With libs/grasp (VACGRASP_CLI_HAS_GRASP):
int solve_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
// With libs/perception (VACGRASP_CLI_HAS_PLAN):
int plan_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace cli
}  // namespace vacgrasp
