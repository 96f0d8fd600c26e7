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
int record_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int play_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);
int plugins_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace cli
}  // namespace vacgrasp

// Commands that live with their libraries (solve, plan, bag...), added by
// runtime/tools/CMakeLists.txt when those libraries exist.
#include "extra_verbs.hpp"
