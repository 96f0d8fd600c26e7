// The error a graph text gets, for the runtime tests that check messages.
#pragma once

#include <vacgrasp/component.hpp>
#include <vacgrasp/runtime/graph.hpp>

#include <string>

namespace vacgrasp {
namespace testing {

// The message load_graph_text throws for `yaml` read as the file "g.yaml",
// or "(no error)" when the graph loads.
inline std::string graph_error(const std::string& yaml) {
  try {
    load_graph_text(yaml, "g.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace testing
}  // namespace vacgrasp
