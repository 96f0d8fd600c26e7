// The `bag` sub-commands of the vacgrasp CLI, usable without DDS:
//   bag info FILE
//   bag recover IN [-o OUT]
//   bag diff A B [--tolerance X] [--rel-tolerance X] [--ignore FIELD]... [--topics T1,T2] [--max-diffs N]
//   bag echo FILE [--topic T] [--limit N] [--max-elements N]
//   bag verify FILE
//   bag snapshot OUTPUT.mcap   (a recorder in snapshot mode writes its buffer)
// `args` starts after "bag" (e.g. {"info", "run.mcap"}). Exit codes: 0 fine,
// 1 differences found / file damaged, 2 usage error or unreadable input.
#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

namespace vacgrasp::mcap {

int run_bag_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

// Usage text of the bag commands.
std::string bag_usage();

// Renders one CDR message as YAML-like text using an omgidl schema (the IDL
// text with includes inlined, as stored in MCAP files) and the scoped type
// name. For `topic echo`. Throws std::runtime_error naming what failed.
std::string format_cdr_message(const std::string& type_name, const std::string& idl_text, const std::uint8_t* cdr,
                               std::size_t size, std::size_t max_elements = 16);

}  // namespace vacgrasp::mcap
