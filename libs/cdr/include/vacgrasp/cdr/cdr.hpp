// A generic CDR decoder driven by parsed IDL (idl.hpp): prints any message
// (as YAML-like text or as JSON: the one message printer of `topic echo`,
// `bag echo` and the console_printer component) and compares two messages field by field with a numeric tolerance. It
// decodes plain CDR (XCDR1, encapsulation CDR_BE/CDR_LE, what Fast CDR 1 and
// our @final types produce) and plain XCDR2 (CDR2_BE/CDR2_LE) for final
// structs. Streaming: no tree is built, so 1 M-point clouds are cheap.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <vacgrasp/cdr/idl.hpp>

namespace vacgrasp::cdr {

// "offset 40 (field xyz): sequence length 1000000 needs 4000000 bytes, 12 left"
class CdrError : public std::runtime_error {
 public:
  CdrError(std::size_t offset, const std::string& what);
  std::size_t offset() const { return offset_; }

 private:
  std::size_t offset_;
};

enum class Style {
  Yaml,  // one "name: value" line per field, nested by indentation (bag echo, topic echo)
  Json,  // one line of JSON: members in IDL order, enums by name, NaN/inf as null
};

struct PrintOptions {
  std::size_t max_elements = 16;  // of each sequence/array (0 = all); the rest is summarised
  Style style = Style::Yaml;
};

// Prints the message. Yaml: a summarised sequence ends with "... (N elements)";
// Json: it ends with the string "... K more of N". Floats print their
// shortest round-trip text (a float as the double it widens to in JSON, as
// JavaScript reads it). Throws CdrError on malformed bytes (including
// trailing garbage beyond padding).
void print_message(const idl::StructDef& root, const std::uint8_t* data, std::size_t size, std::ostream& out,
                   const PrintOptions& options = {});

// The parsed schema of each type, parsed once: for printers that see many
// messages of a few types. `idl_text` is the type's omgidl text (includes
// inlined); it is read only the first time a type name is asked for.
class SchemaCache {
 public:
  // Throws idl::IdlError for bad IDL, std::invalid_argument when the text
  // does not define `type_name`.
  const idl::StructDef& root(const std::string& type_name, const std::string& idl_text);

 private:
  std::map<std::string, std::unique_ptr<idl::Definitions>> definitions_;
};

// One message as text in `options.style`, its schema given as text
// (e.g. from an MCAP schema record or vacgrasp::message_schema_idl).
std::string format_message(const std::string& type_name, const std::string& idl_text, const std::uint8_t* data,
                           std::size_t size, const PrintOptions& options = {});

struct CompareOptions {
  double abs_tolerance = 0.0;  // floats and doubles: |a - b| <= abs + rel * max(|a|, |b|)
  double rel_tolerance = 0.0;
  bool tolerance_for_integers = false;  // integers too (otherwise exact)
  std::vector<std::string> ignore_fields;  // dotted paths without indices, e.g. "header.stamp"
  std::size_t max_differences = 10;
};

struct Difference {
  std::string path;  // e.g. objects[2].mass_kg
  std::string a, b;
};

// Both messages must be of type `root`. Returns the differences (up to
// max_differences); empty when equal within tolerance.
std::vector<Difference> compare_messages(const idl::StructDef& root, const std::uint8_t* a, std::size_t a_size,
                                         const std::uint8_t* b, std::size_t b_size, const CompareOptions& options);

// The numeric value (integer, float, boolean or enum) of the field at a
// dotted path without indices, e.g. "header.seq" or "fault_code"; nullopt when
// the path names no numeric field. Throws CdrError on malformed bytes before it.
std::optional<double> read_number(const idl::StructDef& root, const std::uint8_t* data, std::size_t size,
                                  const std::string& dotted_path);

// Counts the leaf values of a message (checks that it decodes fully).
std::size_t count_values(const idl::StructDef& root, const std::uint8_t* data, std::size_t size);

}  // namespace vacgrasp::cdr
