#pragma once

#include <iostream>
#include <string>

#include <vacgrasp/component.hpp>
#include <vacgrasp/message_json.hpp>

namespace vacgrasp {
namespace cli {

inline void print_message(std::ostream& out, const RawSample& s, const std::string& format, std::size_t max_elements) {
  if (format == "json") {
    out << message_to_json(s.type_name, s.cdr, max_elements) << "\n";
  } else {
    out << message_to_yaml(s.type_name, s.cdr, max_elements);
    if (format == "text") out << "---\n";
  }
}

}  // namespace cli
}  // namespace vacgrasp
