// topic echo's view of a sample: the schema-driven printer of libs/cdr (the
// same one `bag echo` and the console_printer component use), fed with the
// IDL text the message types carry.
#pragma once

#include <ostream>
#include <string>

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/component.hpp>

namespace vacgrasp {
namespace cli {

// format: text | yaml (indented fields) or json (one line).
inline void print_message(std::ostream& out, cdr::SchemaCache& schemas, const RawSample& s, const std::string& format,
                          std::size_t max_elements) {
  cdr::PrintOptions options;
  options.max_elements = max_elements;
  options.style = format == "json" ? cdr::Style::Json : cdr::Style::Yaml;
  cdr::print_message(schemas.root(s.type_name, message_schema_idl(s.type_name)), s.cdr.data(), s.cdr.size(), out,
                     options);
  if (format == "json") out << "\n";
  else if (format == "text") out << "---\n";
}

}  // namespace cli
}  // namespace vacgrasp
