// Developer front end for the bag commands until `vacgrasp bag` exists:
//   vacgrasp_bag_dev info run.mcap
#include <iostream>

#include <vacgrasp/mcap/bag_command.hpp>

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return vacgrasp::mcap::run_bag_command(args, std::cout, std::cerr);
}
