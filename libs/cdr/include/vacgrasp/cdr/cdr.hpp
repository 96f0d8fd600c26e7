// A generic CDR decoder driven by parsed IDL (idl.hpp): prints any message
// and compares two messages field by field with a numeric tolerance. It
// decodes plain CDR (XCDR1, encapsulation CDR_BE/CDR_LE, what Fast CDR 1 and
// our @final types produce) and plain XCDR2 (CDR2_BE/CDR2_LE) for final
// structs. Streaming: no tree is built, so 1 M-point clouds are cheap.
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <stdexcept>
#include <string>
#include <vector>

#include <vacgrasp/mcap/idl.hpp>

namespace vacgrasp::mcap::cdr {

// "offset 40 (field xyz): sequence length 1000000 needs 4000000 bytes, 12 left"
class CdrError : public std::runtime_error {
 public:
  CdrError(std::size_t offset, const std::string& what);
  std::size_t offset() const { return offset_; }

 private:
  std::size_t offset_;
};

struct PrintOptions {
  std::size_t max_elements = 16;  // of each sequence/array; the rest is summarised
};

// Prints the message as YAML-like text. Throws CdrError on malformed bytes
// (including trailing garbage beyond padding).
void print_message(const idl::StructDef& root, const std::uint8_t* data, std::size_t size, std::ostream& out,
                   const PrintOptions& options = {});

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

}  // namespace vacgrasp::mcap::cdr
