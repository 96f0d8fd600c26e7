#include <vacgrasp/cdr/cdr.hpp>

#include <charconv>
#include <cmath>
#include <cstring>
#include <sstream>

namespace vacgrasp::cdr {

using idl::Kind;
using idl::StructDef;
using idl::Type;

CdrError::CdrError(std::size_t offset, const std::string& what)
    : std::runtime_error("offset " + std::to_string(offset) + ": " + what), offset_(offset) {}

namespace {

constexpr std::size_t kEncapsulationSize = 4;

// Reads primitives with CDR alignment (relative to the end of the 4-byte
// encapsulation header) and bounds checks that name the offset.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {
    if (size < kEncapsulationSize)
      throw CdrError(0, "message of " + std::to_string(size) + " bytes has no 4-byte encapsulation header");
    if (data[0] != 0) throw CdrError(0, "unknown encapsulation id " + std::to_string(data[0] * 256 + data[1]));
    switch (data[1]) {
      case 0x00: little_ = false; max_align_ = 8; break;  // CDR_BE
      case 0x01: little_ = true; max_align_ = 8; break;   // CDR_LE
      case 0x06: little_ = false; max_align_ = 4; break;  // CDR2_BE (plain)
      case 0x07: little_ = true; max_align_ = 4; break;   // CDR2_LE (plain)
      case 0x02: case 0x03: case 0x0a: case 0x0b:
        throw CdrError(0, "parameter-list (mutable) encapsulation is not supported");
      case 0x08: case 0x09:
        throw CdrError(0, "delimited XCDR2 (appendable) encapsulation is not supported; use @final types");
      default:
        throw CdrError(0, "unknown encapsulation id " + std::to_string(data[1]));
    }
    pos_ = kEncapsulationSize;
  }
  const std::uint8_t* raw(std::size_t n, const char* what) {
    need(n, what);
    const auto* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  void align(std::size_t n) {
    n = std::min(n, max_align_);
    const std::size_t rel = pos_ - kEncapsulationSize;
    const std::size_t pad = (n - rel % n) % n;
    need(pad, "alignment padding");
    pos_ += pad;
  }
  std::uint64_t unsigned_value(std::size_t n, const char* what) {
    align(n);
    const auto* p = raw(n, what);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[little_ ? i : n - 1 - i]) << (8 * i);
    return v;
  }
  std::uint32_t u32(const char* what) { return static_cast<std::uint32_t>(unsigned_value(4, what)); }
  void need(std::size_t n, const char* what) const {
    if (n > size_ - pos_)
      throw CdrError(pos_, std::string(what) + " needs " + std::to_string(n) + " bytes, " +
                               std::to_string(size_ - pos_) + " left");
  }
  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }
  void finish() const {
    // Fast CDR pads the end of a message to 4 bytes; anything beyond is not ours.
    if (size_ - pos_ > 3)
      throw CdrError(pos_, std::to_string(size_ - pos_) + " bytes left over after the message: schema does not match");
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  bool little_ = true;
  std::size_t max_align_ = 8;
};

std::size_t primitive_size(Kind k) {
  switch (k) {
    case Kind::Bool: case Kind::Octet: case Kind::Char: case Kind::Int8: case Kind::UInt8: return 1;
    case Kind::Int16: case Kind::UInt16: return 2;
    case Kind::Int32: case Kind::UInt32: case Kind::Float32: case Kind::Enum: return 4;
    case Kind::Int64: case Kind::UInt64: case Kind::Float64: return 8;
    default: return 0;
  }
}

struct Scalar {
  enum { Signed, Unsigned, Floating, Boolean } type = Signed;
  std::int64_t i = 0;
  std::uint64_t u = 0;
  double f = 0;
  double as_double() const { return type == Floating ? f : type == Unsigned || type == Boolean ? double(u) : double(i); }
};

Scalar read_scalar(Kind k, Cursor& c, const char* what) {
  const std::size_t n = primitive_size(k);
  const std::uint64_t bits = c.unsigned_value(n, what);
  Scalar s;
  switch (k) {
    case Kind::Bool:
      s.type = Scalar::Boolean;
      s.u = bits;
      if (bits > 1) throw CdrError(c.pos() - 1, std::string(what) + ": boolean byte is " + std::to_string(bits));
      break;
    case Kind::Octet: case Kind::UInt8: case Kind::UInt16: case Kind::UInt32: case Kind::UInt64: case Kind::Char:
      s.type = Scalar::Unsigned;
      s.u = bits;
      break;
    case Kind::Int8: s.i = static_cast<std::int8_t>(bits); break;
    case Kind::Int16: s.i = static_cast<std::int16_t>(bits); break;
    case Kind::Int32: case Kind::Enum: s.i = static_cast<std::int32_t>(bits); break;
    case Kind::Int64: s.i = static_cast<std::int64_t>(bits); break;
    case Kind::Float32: {
      s.type = Scalar::Floating;
      const std::uint32_t b32 = static_cast<std::uint32_t>(bits);
      float f;
      std::memcpy(&f, &b32, 4);
      s.f = f;
      break;
    }
    case Kind::Float64: {
      s.type = Scalar::Floating;
      double d;
      std::memcpy(&d, &bits, 8);
      s.f = d;
      break;
    }
    default: throw CdrError(c.pos(), "internal: not a primitive");
  }
  return s;
}

std::string format_scalar(const Scalar& s, Kind k, const Type* type) {
  char buf[64];
  switch (s.type) {
    case Scalar::Boolean: return s.u ? "true" : "false";
    case Scalar::Unsigned: return std::to_string(s.u);
    case Scalar::Signed:
      if (k == Kind::Enum && type && type->enum_def) {
        const std::string n = type->enum_def->name_of(s.i);
        if (!n.empty()) return n;
      }
      return std::to_string(s.i);
    case Scalar::Floating: {
      if (std::isnan(s.f)) return "nan";
      if (std::isinf(s.f)) return s.f > 0 ? "inf" : "-inf";
      auto r = k == Kind::Float32 ? std::to_chars(buf, buf + sizeof buf, static_cast<float>(s.f))
                                  : std::to_chars(buf, buf + sizeof buf, s.f);
      return std::string(buf, r.ptr);
    }
  }
  return "?";
}

std::string read_string(Cursor& c, const char* what) {
  const std::uint32_t n = c.u32(what);
  if (n == 0) return {};  // some writers send 0 for the empty string
  const auto* p = c.raw(n, what);
  if (p[n - 1] != 0) throw CdrError(c.pos() - 1, std::string(what) + ": string is not NUL-terminated");
  return std::string(reinterpret_cast<const char*>(p), n - 1);
}

std::string quote(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') out += '\\';
    if (static_cast<unsigned char>(ch) < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", static_cast<unsigned char>(ch));
      out += b;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::uint64_t element_count(const Type& t, Cursor& c, const std::string& name) {
  if (t.kind == Kind::Array) return t.bound;
  const std::uint32_t n = c.u32("sequence length");
  if (t.bound && n > t.bound)
    throw CdrError(c.pos() - 4, name + ": sequence length " + std::to_string(n) + " exceeds its bound " + std::to_string(t.bound));
  // Every element takes at least one byte (a struct of primitives) unless empty
  // structs exist; this rejects absurd lengths before looping over them.
  const std::size_t min = primitive_size(t.element->kind);
  if (min && static_cast<std::uint64_t>(n) * min > c.remaining())
    throw CdrError(c.pos() - 4, name + ": sequence length " + std::to_string(n) + " needs " +
                                    std::to_string(std::uint64_t(n) * min) + " bytes, " + std::to_string(c.remaining()) + " left");
  return n;
}

bool is_primitive(Kind k) { return primitive_size(k) > 0; }

void skip_value(const Type& t, Cursor& c);

// ---- printing

class Printer {
 public:
  Printer(std::ostream& out, const PrintOptions& o) : out_(out), options_(o) {}

  void struct_fields(const StructDef& s, Cursor& c, int indent) {
    check(s, c);
    for (const auto& m : s.members) {
      out_ << std::string(indent, ' ') << m.name << ":";
      value(*m.type, c, indent, m.name);
    }
  }

 private:
  void value(const Type& t, Cursor& c, int indent, const std::string& name) {
    if (is_primitive(t.kind)) {
      out_ << " " << format_scalar(read_scalar(t.kind, c, name.c_str()), t.kind, &t) << "\n";
    } else if (t.kind == Kind::String) {
      out_ << " " << quote(read_string(c, name.c_str())) << "\n";
    } else if (t.kind == Kind::Struct) {
      out_ << "\n";
      struct_fields(*t.struct_def, c, indent + 2);
    } else {
      const std::uint64_t n = element_count(t, c, name);
      const Type& e = *t.element;
      if (is_primitive(e.kind) || e.kind == Kind::String) {
        out_ << " [";
        for (std::uint64_t i = 0; i < n; ++i) {
          const std::string text = e.kind == Kind::String ? quote(read_string(c, name.c_str()))
                                                          : format_scalar(read_scalar(e.kind, c, name.c_str()), e.kind, &e);
          if (i < options_.max_elements) out_ << (i ? ", " : "") << text;
        }
        if (n > options_.max_elements) out_ << ", ... (" << n << " elements)";
        out_ << "]\n";
      } else {
        if (n == 0) out_ << " []";
        out_ << "\n";
        for (std::uint64_t i = 0; i < n; ++i) {
          if (i < options_.max_elements) {
            out_ << std::string(indent + 2, ' ') << "- #" << i << ":";
            value(e, c, indent + 4, name);
          } else {
            skip(e, c, name);
          }
        }
        if (n > options_.max_elements)
          out_ << std::string(indent + 2, ' ') << "... (" << n << " elements)\n";
      }
    }
  }
  void skip(const Type& t, Cursor& c, const std::string& name) {
    std::ostream* saved = nullptr;
    (void)saved;
    if (is_primitive(t.kind)) {
      read_scalar(t.kind, c, name.c_str());
    } else if (t.kind == Kind::String) {
      read_string(c, name.c_str());
    } else if (t.kind == Kind::Struct) {
      check(*t.struct_def, c);
      for (const auto& m : t.struct_def->members) skip(*m.type, c, m.name);
    } else {
      const std::uint64_t n = element_count(t, c, name);
      for (std::uint64_t i = 0; i < n; ++i) skip(*t.element, c, name);
    }
  }
  static void check(const StructDef& s, Cursor& c) {
    if (s.extensibility == idl::Extensibility::Mutable)
      throw CdrError(c.pos(), "struct '" + s.name + "' is @mutable: not supported");
  }
  std::ostream& out_;
  PrintOptions options_;
};

// ---- JSON printing (one line, no tree: cheap for big clouds)

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (u < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", u);
      out += b;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string json_scalar(const Scalar& s, Kind k, const Type* type) {
  char buf[64];
  switch (s.type) {
    case Scalar::Boolean: return s.u ? "true" : "false";
    case Scalar::Unsigned: return std::to_string(s.u);
    case Scalar::Signed:
      if (k == Kind::Enum && type && type->enum_def) {
        const std::string n = type->enum_def->name_of(s.i);
        if (!n.empty()) return json_string(n);
      }
      return std::to_string(s.i);
    case Scalar::Floating: {
      if (!std::isfinite(s.f)) return "null";  // JSON has no NaN or infinity
      // A float widened to double: what a JSON reader (JavaScript, nlohmann) gets back.
      const auto r = std::to_chars(buf, buf + sizeof buf, s.f);
      std::string text(buf, r.ptr);
      if (text.find_first_of(".e") == std::string::npos) text += ".0";  // keep it a floating-point number
      return text;
    }
  }
  return "null";
}

class JsonPrinter {
 public:
  JsonPrinter(std::ostream& out, const PrintOptions& o) : out_(out), options_(o) {}

  void struct_value(const StructDef& s, Cursor& c) {
    if (s.extensibility == idl::Extensibility::Mutable)
      throw CdrError(c.pos(), "struct '" + s.name + "' is @mutable: not supported");
    out_ << "{";
    bool first = true;
    for (const auto& m : s.members) {
      out_ << (first ? "" : ",") << json_string(m.name) << ":";
      first = false;
      value(*m.type, c, m.name);
    }
    out_ << "}";
  }

 private:
  void value(const Type& t, Cursor& c, const std::string& name) {
    if (is_primitive(t.kind)) {
      out_ << json_scalar(read_scalar(t.kind, c, name.c_str()), t.kind, &t);
    } else if (t.kind == Kind::String) {
      out_ << json_string(read_string(c, name.c_str()));
    } else if (t.kind == Kind::Struct) {
      struct_value(*t.struct_def, c);
    } else {
      const std::uint64_t n = element_count(t, c, name);
      const std::uint64_t shown = options_.max_elements == 0 ? n : std::min<std::uint64_t>(n, options_.max_elements);
      out_ << "[";
      for (std::uint64_t i = 0; i < n; ++i) {
        if (i < shown) {
          if (i) out_ << ",";
          value(*t.element, c, name);
        } else {
          skip_value(*t.element, c);
        }
      }
      if (shown < n) out_ << (shown ? "," : "") << json_string("... " + std::to_string(n - shown) + " more of " + std::to_string(n));
      out_ << "]";
    }
  }
  std::ostream& out_;
  PrintOptions options_;
};

// ---- comparison

struct PathNode {
  const PathNode* parent;
  const std::string* name;  // member name, or null for an index
  std::uint64_t index;
};

std::string render(const PathNode* p) {
  if (!p) return "";
  std::string parent = render(p->parent);
  if (p->name) return parent.empty() ? *p->name : parent + "." + *p->name;
  return parent + "[" + std::to_string(p->index) + "]";
}

class Comparer {
 public:
  Comparer(const CompareOptions& o) : options_(o) {}
  std::vector<Difference> diffs;

  void struct_fields(const StructDef& s, Cursor& a, Cursor& b, const PathNode* path, const std::string& plain) {
    for (const auto& m : s.members) {
      PathNode node{path, &m.name, 0};
      const std::string member_plain = plain.empty() ? m.name : plain + "." + m.name;
      const bool ignored = is_ignored(member_plain);
      value(*m.type, a, b, &node, member_plain, ignored);
    }
  }

 private:
  bool is_ignored(const std::string& plain) const {
    for (const auto& f : options_.ignore_fields)
      if (plain == f || (plain.size() > f.size() && plain.compare(0, f.size(), f) == 0 && plain[f.size()] == '.'))
        return true;
    return false;
  }
  void add(const PathNode* path, std::string va, std::string vb) {
    if (diffs.size() < options_.max_differences) diffs.push_back({render(path), std::move(va), std::move(vb)});
    else truncated_ = true;
  }
  bool equal(const Scalar& x, const Scalar& y) const {
    if (x.type == Scalar::Floating) {
      if (std::isnan(x.f) && std::isnan(y.f)) return true;
      if (x.f == y.f) return true;
      const double tol = options_.abs_tolerance + options_.rel_tolerance * std::max(std::fabs(x.f), std::fabs(y.f));
      return std::fabs(x.f - y.f) <= tol;
    }
    if (x.type == Scalar::Signed ? x.i == y.i : x.u == y.u) return true;
    if (!options_.tolerance_for_integers) return false;
    const double dx = x.as_double(), dy = y.as_double();
    return std::fabs(dx - dy) <= options_.abs_tolerance + options_.rel_tolerance * std::max(std::fabs(dx), std::fabs(dy));
  }

  void value(const Type& t, Cursor& a, Cursor& b, const PathNode* path, const std::string& plain, bool ignored) {
    const char* what = "value";
    if (is_primitive(t.kind)) {
      const Scalar x = read_scalar(t.kind, a, what), y = read_scalar(t.kind, b, what);
      if (!ignored && !equal(x, y)) add(path, format_scalar(x, t.kind, &t), format_scalar(y, t.kind, &t));
    } else if (t.kind == Kind::String) {
      const std::string x = read_string(a, what), y = read_string(b, what);
      if (!ignored && x != y) add(path, quote(x), quote(y));
    } else if (t.kind == Kind::Struct) {
      if (ignored) {
        skip(t, a);
        skip(t, b);
        return;
      }
      struct_fields(*t.struct_def, a, b, path, plain);
    } else {
      const std::uint64_t na = element_count(t, a, plain), nb = element_count(t, b, plain);
      if (na != nb) {
        if (!ignored) add(path, std::to_string(na) + " elements", std::to_string(nb) + " elements");
        for (std::uint64_t i = 0; i < na; ++i) skip(*t.element, a);
        for (std::uint64_t i = 0; i < nb; ++i) skip(*t.element, b);
        return;
      }
      for (std::uint64_t i = 0; i < na; ++i) {
        PathNode node{path, nullptr, i};
        value(*t.element, a, b, &node, plain, ignored);
      }
    }
  }
  void skip(const Type& t, Cursor& c) {
    if (is_primitive(t.kind)) read_scalar(t.kind, c, "value");
    else if (t.kind == Kind::String) read_string(c, "value");
    else if (t.kind == Kind::Struct)
      for (const auto& m : t.struct_def->members) skip(*m.type, c);
    else {
      const std::uint64_t n = element_count(t, c, "value");
      for (std::uint64_t i = 0; i < n; ++i) skip(*t.element, c);
    }
  }
  CompareOptions options_;
  bool truncated_ = false;
};

std::size_t count(const Type& t, Cursor& c) {
  if (is_primitive(t.kind)) {
    read_scalar(t.kind, c, "value");
    return 1;
  }
  if (t.kind == Kind::String) {
    read_string(c, "value");
    return 1;
  }
  std::size_t total = 0;
  if (t.kind == Kind::Struct) {
    for (const auto& m : t.struct_def->members) total += count(*m.type, c);
    return total;
  }
  const std::uint64_t n = element_count(t, c, "value");
  for (std::uint64_t i = 0; i < n; ++i) total += count(*t.element, c);
  return total;
}

void skip_value(const Type& t, Cursor& c) {
  if (is_primitive(t.kind)) read_scalar(t.kind, c, "value");
  else if (t.kind == Kind::String) read_string(c, "value");
  else if (t.kind == Kind::Struct)
    for (const auto& m : t.struct_def->members) skip_value(*m.type, c);
  else {
    const std::uint64_t n = element_count(t, c, "value");
    for (std::uint64_t i = 0; i < n; ++i) skip_value(*t.element, c);
  }
}

}  // namespace

std::optional<double> read_number(const StructDef& root, const std::uint8_t* data, std::size_t size,
                                  const std::string& dotted_path) {
  Cursor c(data, size);
  const StructDef* current = &root;
  std::size_t start = 0;
  while (current) {
    const std::size_t dot = dotted_path.find('.', start);
    const std::string head = dotted_path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    const StructDef* next = nullptr;
    for (const auto& m : current->members) {
      if (m.name != head) {
        skip_value(*m.type, c);
        continue;
      }
      if (dot == std::string::npos) {
        if (!is_primitive(m.type->kind)) return std::nullopt;
        return read_scalar(m.type->kind, c, m.name.c_str()).as_double();
      }
      if (m.type->kind != Kind::Struct) return std::nullopt;
      next = m.type->struct_def;
      break;
    }
    if (!next) return std::nullopt;
    current = next;
    start = dot + 1;
  }
  return std::nullopt;
}

void print_message(const StructDef& root, const std::uint8_t* data, std::size_t size, std::ostream& out,
                   const PrintOptions& options) {
  Cursor c(data, size);
  if (options.style == Style::Json) {
    JsonPrinter(out, options).struct_value(root, c);
  } else {
    PrintOptions yaml = options;
    if (yaml.max_elements == 0) yaml.max_elements = static_cast<std::size_t>(-1);  // 0 = all
    Printer(out, yaml).struct_fields(root, c, 0);
  }
  c.finish();
}

const idl::StructDef& SchemaCache::root(const std::string& type_name, const std::string& idl_text) {
  auto it = definitions_.find(type_name);
  if (it == definitions_.end()) {
    auto defs = std::make_unique<idl::Definitions>(idl::Definitions::parse(idl_text, "schema " + type_name));
    it = definitions_.emplace(type_name, std::move(defs)).first;
  }
  const idl::StructDef* root = it->second->find_struct(type_name);
  if (!root) throw std::invalid_argument("schema of '" + type_name + "' does not define struct '" + type_name + "'");
  return *root;
}

std::string format_message(const std::string& type_name, const std::string& idl_text, const std::uint8_t* data,
                           std::size_t size, const PrintOptions& options) {
  SchemaCache cache;
  std::ostringstream out;
  print_message(cache.root(type_name, idl_text), data, size, out, options);
  return out.str();
}

std::vector<Difference> compare_messages(const StructDef& root, const std::uint8_t* a, std::size_t a_size,
                                         const std::uint8_t* b, std::size_t b_size, const CompareOptions& options) {
  Cursor ca(a, a_size), cb(b, b_size);
  Comparer comparer(options);
  try {
    comparer.struct_fields(root, ca, cb, nullptr, "");
  } catch (const CdrError& e) {
    // Name which side is malformed.
    throw CdrError(e.offset(), std::string("decoding failed: ") + e.what());
  }
  ca.finish();
  cb.finish();
  return comparer.diffs;
}

std::size_t count_values(const StructDef& root, const std::uint8_t* data, std::size_t size) {
  Cursor c(data, size);
  std::size_t total = 0;
  for (const auto& m : root.members) total += count(*m.type, c);
  c.finish();
  return total;
}

}  // namespace vacgrasp::cdr
