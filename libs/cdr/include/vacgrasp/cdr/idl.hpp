// A parser for the subset of OMG IDL 4 that our topics use (idl/*.idl):
// modules, structs (with @final/@appendable/@mutable), enums, consts,
// typedefs, primitive types, string, sequence<T[,N]> and fixed arrays.
// Preprocessor lines are ignored, so the text must have its #include'd types
// inlined already (inline_includes() does that), as MCAP's omgidl schema
// encoding requires.
#pragma once

#include <cstdint>
#include <deque>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vacgrasp::idl {

// "schema:12:5: expected ';' after member 'x', got '}'"
class IdlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Kind {
  Bool, Octet, Char, Int8, UInt8, Int16, UInt16, Int32, UInt32, Int64, UInt64, Float32, Float64,
  String, Enum, Struct, Sequence, Array
};
const char* kind_name(Kind kind);

struct StructDef;
struct EnumDef;

// A resolved type. Arrays are nested: double m[2][3] is Array(2) of Array(3) of Float64.
struct Type {
  Kind kind = Kind::Int32;
  const StructDef* struct_def = nullptr;  // Kind::Struct
  const EnumDef* enum_def = nullptr;      // Kind::Enum
  std::shared_ptr<const Type> element;    // Sequence, Array
  std::uint64_t bound = 0;                // Array: length; Sequence/String: max (0 = unbounded)
};

struct Member {
  std::string name;
  std::shared_ptr<const Type> type;
};

enum class Extensibility { Final, Appendable, Mutable };

struct StructDef {
  std::string name;  // scoped: vg::PointCloud
  Extensibility extensibility = Extensibility::Appendable;  // the IDL 4 default
  std::vector<Member> members;
};

struct EnumDef {
  std::string name;
  std::vector<std::pair<std::string, std::int64_t>> enumerators;
  std::string name_of(std::int64_t value) const;  // "" when not an enumerator
};

struct Constant {
  std::string name;  // scoped
  std::string value_text;
  bool is_integer = false;
  std::int64_t integer = 0;
};

class Definitions {
 public:
  // Parses IDL text; `source` names it in errors. Throws IdlError with line:column.
  static Definitions parse(const std::string& text, const std::string& source = "schema");
  const StructDef* find_struct(const std::string& scoped_name) const;
  const EnumDef* find_enum(const std::string& scoped_name) const;
  const std::deque<StructDef>& structs() const { return structs_; }
  const std::deque<EnumDef>& enums() const { return enums_; }
  const std::vector<Constant>& constants() const { return constants_; }

 private:
  friend class Parser;
  std::deque<StructDef> structs_;  // deque: pointers to elements stay valid
  std::deque<EnumDef> enums_;
  std::vector<Constant> constants_;
};

// Resolves `#include "X"` / `#include <X>` from `sources` (file name -> text)
// recursively, each file once, and drops every preprocessor line, giving one
// self-contained IDL text. Throws IdlError for a missing include or a cycle.
std::string inline_includes(const std::string& main_file, const std::map<std::string, std::string>& sources);

}  // namespace vacgrasp::idl
