#include <vacgrasp/cdr/idl.hpp>

#include <cctype>
#include <functional>
#include <set>
#include <sstream>

namespace vacgrasp::idl {

const char* kind_name(Kind kind) {
  switch (kind) {
    case Kind::Bool: return "boolean";
    case Kind::Octet: return "octet";
    case Kind::Char: return "char";
    case Kind::Int8: return "int8";
    case Kind::UInt8: return "uint8";
    case Kind::Int16: return "int16";
    case Kind::UInt16: return "uint16";
    case Kind::Int32: return "int32";
    case Kind::UInt32: return "uint32";
    case Kind::Int64: return "int64";
    case Kind::UInt64: return "uint64";
    case Kind::Float32: return "float";
    case Kind::Float64: return "double";
    case Kind::String: return "string";
    case Kind::Enum: return "enum";
    case Kind::Struct: return "struct";
    case Kind::Sequence: return "sequence";
    case Kind::Array: return "array";
  }
  return "?";
}

std::string EnumDef::name_of(std::int64_t value) const {
  for (const auto& [n, v] : enumerators)
    if (v == value) return n;
  return {};
}

namespace {

struct Token {
  enum Type { Identifier, Number, String, Punct, End } type = End;
  std::string text;
  int line = 1, column = 1;
};

std::vector<Token> tokenize(const std::string& s, const std::string& source) {
  std::vector<Token> out;
  std::size_t i = 0;
  int line = 1;
  std::size_t line_start = 0;
  bool at_line_start = true;
  auto error = [&](const std::string& what) {
    throw IdlError(source + ":" + std::to_string(line) + ":" + std::to_string(i - line_start + 1) + ": " + what);
  };
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      line_start = ++i;
      at_line_start = true;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (c == '#' && at_line_start) {  // preprocessor line: ignored
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    at_line_start = false;
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const std::size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) error("unterminated /* comment");
      for (std::size_t k = i; k < end; ++k)
        if (s[k] == '\n') {
          ++line;
          line_start = k + 1;
        }
      i = end + 2;
      continue;
    }
    Token t;
    t.line = line;
    t.column = static_cast<int>(i - line_start + 1);
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      const std::size_t b = i;
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '_')) ++i;
      t.type = Token::Identifier;
      t.text = s.substr(b, i - b);
    } else if (std::isdigit(static_cast<unsigned char>(c)) || (c == '.' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      const std::size_t b = i;
      while (i < s.size() && (std::isalnum(static_cast<unsigned char>(s[i])) || s[i] == '.' ||
                              ((s[i] == '+' || s[i] == '-') && (s[i - 1] == 'e' || s[i - 1] == 'E'))))
        ++i;
      t.type = Token::Number;
      t.text = s.substr(b, i - b);
    } else if (c == '"' || c == '\'') {
      const std::size_t b = i++;
      while (i < s.size() && s[i] != c) {
        if (s[i] == '\\') ++i;
        if (i < s.size() && s[i] == '\n') error("newline in a string literal");
        ++i;
      }
      if (i >= s.size()) error("unterminated string literal");
      ++i;
      t.type = Token::String;
      t.text = s.substr(b, i - b);
    } else if (c == ':' && i + 1 < s.size() && s[i + 1] == ':') {
      t.type = Token::Punct;
      t.text = "::";
      i += 2;
    } else if (std::string("{}<>[]();,=@:+-*/()|&~%").find(c) != std::string::npos) {
      t.type = Token::Punct;
      t.text = std::string(1, c);
      ++i;
    } else {
      error(std::string("unexpected character '") + c + "'");
    }
    out.push_back(std::move(t));
  }
  Token end;
  end.type = Token::End;
  end.line = line;
  end.column = static_cast<int>(i - line_start + 1);
  out.push_back(end);
  return out;
}

}  // namespace

class Parser {
 public:
  Parser(const std::string& text, const std::string& source, Definitions& defs)
      : tokens_(tokenize(text, source)), source_(source), defs_(defs) {}

  void parse() {
    while (peek().type != Token::End) definition();
    resolve_all();
  }

 private:
  // A type as written, before name resolution.
  struct Spec {
    Kind kind = Kind::Int32;
    std::string name;  // Struct/Enum reference as written
    std::vector<std::string> scope;  // where it was written, for resolution
    std::shared_ptr<Spec> element;
    std::uint64_t bound = 0;
    Token where;
  };
  struct PendingMember {
    StructDef* owner;
    std::string name;
    std::shared_ptr<Spec> spec;
    std::vector<std::uint64_t> dims;
  };

  const Token& peek(std::size_t ahead = 0) const { return tokens_[std::min(pos_ + ahead, tokens_.size() - 1)]; }
  const Token& take() { return tokens_[pos_ < tokens_.size() - 1 ? pos_++ : pos_]; }
  [[noreturn]] void fail(const Token& t, const std::string& what) const {
    throw IdlError(source_ + ":" + std::to_string(t.line) + ":" + std::to_string(t.column) + ": " + what +
                   (t.type == Token::End ? std::string(", got end of text") : ", got '" + t.text + "'"));
  }
  bool is(const char* text) const { return peek().type != Token::String && peek().text == text; }
  void expect(const char* text, const std::string& context) {
    if (!is(text)) fail(peek(), std::string("expected '") + text + "' " + context);
    take();
  }
  std::string identifier(const std::string& context) {
    if (peek().type != Token::Identifier) fail(peek(), "expected a name " + context);
    return take().text;
  }
  std::string scoped_prefix() const {
    std::string s;
    for (const auto& m : scope_) s += m + "::";
    return s;
  }

  // Annotations: returns the names seen (e.g. "final").
  std::vector<std::string> annotations() {
    std::vector<std::string> names;
    while (is("@")) {
      take();
      std::string name = identifier("after '@'");
      while (is("::")) {
        take();
        name = identifier("in an annotation name");
      }
      if (is("(")) {  // skip arguments, balanced
        int depth = 0;
        do {
          if (peek().type == Token::End) fail(peek(), "unterminated annotation arguments");
          if (is("(")) ++depth;
          if (is(")")) --depth;
          take();
        } while (depth > 0);
      }
      names.push_back(name);
    }
    return names;
  }

  void definition() {
    const auto notes = annotations();
    const Token& t = peek();
    if (t.text == "module") {
      take();
      scope_.push_back(identifier("after 'module'"));
      expect("{", "after the module name");
      while (!is("}")) {
        if (peek().type == Token::End) fail(peek(), "expected '}' closing module '" + scope_.back() + "'");
        definition();
      }
      take();
      scope_.pop_back();
    } else if (t.text == "struct") {
      take();
      struct_def(notes);
    } else if (t.text == "enum") {
      take();
      enum_def();
    } else if (t.text == "const") {
      take();
      const_def();
    } else if (t.text == "typedef") {
      take();
      auto spec = type_spec();
      std::string name = identifier("in typedef");
      std::vector<std::uint64_t> dims = array_dims();
      typedefs_[scoped_prefix() + name] = wrap_dims(spec, dims);
    } else if (t.text == "union" || t.text == "bitmask" || t.text == "bitset" || t.text == "interface") {
      fail(t, "unsupported IDL construct (this decoder supports modules, structs, enums, consts, typedefs)");
    } else {
      fail(t, "expected module, struct, enum, const or typedef");
    }
    expect(";", "after a definition");
  }

  std::shared_ptr<Spec> wrap_dims(std::shared_ptr<Spec> spec, const std::vector<std::uint64_t>& dims) {
    for (auto it = dims.rbegin(); it != dims.rend(); ++it) {
      auto a = std::make_shared<Spec>();
      a->kind = Kind::Array;
      a->element = spec;
      a->bound = *it;
      a->where = spec->where;
      spec = a;
    }
    return spec;
  }

  void struct_def(const std::vector<std::string>& notes) {
    const std::string name = identifier("after 'struct'");
    if (is(";")) return;  // forward declaration
    if (is(":")) fail(peek(), "struct inheritance is not supported");
    StructDef def;
    def.name = scoped_prefix() + name;
    for (const auto& n : notes) {
      if (n == "final") def.extensibility = Extensibility::Final;
      if (n == "appendable") def.extensibility = Extensibility::Appendable;
      if (n == "mutable") def.extensibility = Extensibility::Mutable;
      if (n == "extensibility") def.extensibility = Extensibility::Appendable;  // argument skipped; rare
    }
    if (defs_.find_struct(def.name)) fail(tokens_[pos_ - 1], "struct '" + def.name + "' defined twice");
    defs_.structs_.push_back(std::move(def));
    StructDef* owner = &defs_.structs_.back();
    expect("{", "after the struct name");
    while (!is("}")) {
      if (peek().type == Token::End) fail(peek(), "expected '}' closing struct '" + owner->name + "'");
      annotations();
      auto spec = type_spec();
      while (true) {
        const Token where = peek();
        std::string member = identifier("for a member of '" + owner->name + "'");
        pending_.push_back({owner, member, wrap_dims(spec, array_dims()), {}});
        if (is(",")) {
          take();
          continue;
        }
        break;
      }
      expect(";", "after a member of '" + owner->name + "'");
    }
    take();
  }

  void enum_def() {
    EnumDef def;
    def.name = scoped_prefix() + identifier("after 'enum'");
    expect("{", "after the enum name");
    std::int64_t next = 0;
    while (!is("}")) {
      // @value(N) sets the next value
      std::int64_t value = next;
      while (is("@")) {
        take();
        const std::string a = identifier("after '@'");
        if (a == "value" && is("(")) {
          take();
          value = integer_expr();
          expect(")", "closing @value");
        } else if (is("(")) {
          while (!is(")")) take();
          take();
        }
      }
      const std::string e = identifier("for an enumerator of '" + def.name + "'");
      def.enumerators.emplace_back(e, value);
      next = value + 1;
      // Enumerators are visible in the enclosing scope, e.g. for consts.
      Constant c;
      c.name = scoped_prefix() + e;
      c.is_integer = true;
      c.integer = value;
      c.value_text = std::to_string(value);
      defs_.constants_.push_back(c);
      if (is(",")) take();
      else if (!is("}")) fail(peek(), "expected ',' or '}' in enum '" + def.name + "'");
    }
    take();
    defs_.enums_.push_back(std::move(def));
  }

  void const_def() {
    auto spec = type_spec();
    Constant c;
    c.name = scoped_prefix() + identifier("in a const");
    expect("=", "in const '" + c.name + "'");
    const std::size_t start = pos_;
    const bool integral = spec->kind != Kind::String && spec->kind != Kind::Float32 && spec->kind != Kind::Float64 &&
                          spec->kind != Kind::Struct && spec->kind != Kind::Bool;
    if (integral) {
      c.integer = integer_expr();
      c.is_integer = true;
      c.value_text = std::to_string(c.integer);
    } else {
      while (!is(";")) {
        if (peek().type == Token::End) fail(peek(), "expected ';' after const '" + c.name + "'");
        c.value_text += take().text;
      }
    }
    (void)start;
    defs_.constants_.push_back(c);
  }

  // Integer constant expression: literals, const names, + - * / ( ).
  std::int64_t integer_expr() { return additive(); }
  std::int64_t additive() {
    std::int64_t v = multiplicative();
    while (is("+") || is("-")) {
      const bool plus = take().text == "+";
      const std::int64_t r = multiplicative();
      v = plus ? v + r : v - r;
    }
    return v;
  }
  std::int64_t multiplicative() {
    std::int64_t v = unary();
    while (is("*") || is("/")) {
      const Token op = take();
      const std::int64_t r = unary();
      if (op.text == "/" && r == 0) fail(op, "division by zero in a constant expression");
      v = op.text == "*" ? v * r : v / r;
    }
    return v;
  }
  std::int64_t unary() {
    if (is("-")) {
      take();
      return -unary();
    }
    if (is("(")) {
      take();
      const std::int64_t v = additive();
      expect(")", "in a constant expression");
      return v;
    }
    const Token& t = peek();
    if (t.type == Token::Number) {
      take();
      try {
        std::size_t used = 0;
        const std::int64_t v = std::stoll(t.text, &used, 0);
        if (used != t.text.size()) fail(t, "expected an integer literal");
        return v;
      } catch (const std::logic_error&) {
        fail(t, "expected an integer literal");
      }
    }
    if (t.type == Token::Identifier) {
      std::string name = take().text;
      while (is("::")) {
        take();
        name += "::" + identifier("in a scoped name");
      }
      for (std::size_t depth = scope_.size() + 1; depth-- > 0;) {
        std::string prefix;
        for (std::size_t k = 0; k < depth; ++k) prefix += scope_[k] + "::";
        for (const auto& c : defs_.constants_)
          if (c.name == prefix + name && c.is_integer) return c.integer;
      }
      fail(t, "unknown integer constant '" + name + "'");
    }
    fail(t, "expected an integer constant expression");
  }

  std::vector<std::uint64_t> array_dims() {
    std::vector<std::uint64_t> dims;
    while (is("[")) {
      const Token where = take();
      const std::int64_t n = integer_expr();
      if (n <= 0) fail(where, "array dimension must be > 0, got " + std::to_string(n));
      dims.push_back(static_cast<std::uint64_t>(n));
      expect("]", "closing an array dimension");
    }
    return dims;
  }

  std::shared_ptr<Spec> type_spec() {
    auto spec = std::make_shared<Spec>();
    spec->where = peek();
    spec->scope = scope_;
    const Token& t = peek();
    if (t.type != Token::Identifier && !is("::")) fail(t, "expected a type");
    if (t.text == "sequence") {
      take();
      expect("<", "after 'sequence'");
      spec->kind = Kind::Sequence;
      spec->element = type_spec();
      if (is(",")) {
        take();
        spec->bound = static_cast<std::uint64_t>(integer_expr());
      }
      expect(">", "closing sequence<");
      return spec;
    }
    if (t.text == "string" || t.text == "wstring") {
      if (t.text == "wstring") fail(t, "wstring is not supported");
      take();
      spec->kind = Kind::String;
      if (is("<")) {
        take();
        spec->bound = static_cast<std::uint64_t>(integer_expr());
        expect(">", "closing string<");
      }
      return spec;
    }
    static const std::map<std::string, Kind> simple = {
        {"boolean", Kind::Bool},   {"octet", Kind::Octet},    {"char", Kind::Char},      {"int8", Kind::Int8},
        {"uint8", Kind::UInt8},    {"int16", Kind::Int16},    {"uint16", Kind::UInt16},  {"int32", Kind::Int32},
        {"uint32", Kind::UInt32},  {"int64", Kind::Int64},    {"uint64", Kind::UInt64},  {"float", Kind::Float32},
        {"double", Kind::Float64}, {"short", Kind::Int16},    {"byte", Kind::Octet}};
    if (t.text == "unsigned") {
      take();
      if (is("short")) {
        take();
        spec->kind = Kind::UInt16;
      } else if (is("long")) {
        take();
        spec->kind = Kind::UInt32;
        if (is("long")) {
          take();
          spec->kind = Kind::UInt64;
        }
      } else {
        fail(peek(), "expected short or long after 'unsigned'");
      }
      return spec;
    }
    if (t.text == "long") {
      take();
      spec->kind = Kind::Int32;
      if (is("long")) {
        take();
        spec->kind = Kind::Int64;
      } else if (is("double")) {
        fail(peek(), "long double is not supported");
      }
      return spec;
    }
    auto it = simple.find(t.text);
    if (it != simple.end()) {
      take();
      spec->kind = it->second;
      return spec;
    }
    // scoped name of a struct, enum or typedef: resolved after parsing
    std::string name;
    if (is("::")) take();
    name = identifier("for a type");
    while (is("::")) {
      take();
      name += "::" + identifier("in a scoped type name");
    }
    spec->kind = Kind::Struct;  // or Enum, decided at resolution
    spec->name = name;
    return spec;
  }

  std::shared_ptr<const Type> resolve(const Spec& spec, int depth = 0) {
    if (depth > 64) fail(spec.where, "type nesting too deep (recursive typedef?)");
    auto type = std::make_shared<Type>();
    type->kind = spec.kind;
    type->bound = spec.bound;
    if (spec.element) type->element = resolve(*spec.element, depth + 1);
    if (spec.kind == Kind::Struct && !spec.name.empty()) {
      for (std::size_t d = spec.scope.size() + 1; d-- > 0;) {
        std::string prefix;
        for (std::size_t k = 0; k < d; ++k) prefix += spec.scope[k] + "::";
        const std::string full = prefix + spec.name;
        if (const StructDef* s = defs_.find_struct(full)) {
          type->struct_def = s;
          return type;
        }
        if (const EnumDef* e = defs_.find_enum(full)) {
          type->kind = Kind::Enum;
          type->enum_def = e;
          return type;
        }
        auto td = typedefs_.find(full);
        if (td != typedefs_.end()) return resolve(*td->second, depth + 1);
      }
      fail(spec.where, "unknown type '" + spec.name + "'");
    }
    return type;
  }

  void resolve_all() {
    for (auto& p : pending_) p.owner->members.push_back({p.name, resolve(*p.spec)});
    // A struct that contains itself by value cannot be decoded.
    for (const auto& s : defs_.structs_) check_cycle(&s, {});
  }
  void check_cycle(const StructDef* s, std::set<const StructDef*> seen) {
    if (!seen.insert(s).second) throw IdlError(source_ + ": struct '" + s->name + "' contains itself");
    for (const auto& m : s->members) {
      const Type* t = m.type.get();
      while (t->kind == Kind::Array) t = t->element.get();
      if (t->kind == Kind::Struct) check_cycle(t->struct_def, seen);
    }
  }

  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  std::string source_;
  Definitions& defs_;
  std::vector<std::string> scope_;
  std::vector<PendingMember> pending_;
  std::map<std::string, std::shared_ptr<Spec>> typedefs_;
};

Definitions Definitions::parse(const std::string& text, const std::string& source) {
  Definitions defs;
  Parser(text, source, defs).parse();
  return defs;
}

const StructDef* Definitions::find_struct(const std::string& name) const {
  const std::string n = name.rfind("::", 0) == 0 ? name.substr(2) : name;
  for (const auto& s : structs_)
    if (s.name == n) return &s;
  return nullptr;
}

const EnumDef* Definitions::find_enum(const std::string& name) const {
  const std::string n = name.rfind("::", 0) == 0 ? name.substr(2) : name;
  for (const auto& e : enums_)
    if (e.name == n) return &e;
  return nullptr;
}

std::string inline_includes(const std::string& main_file, const std::map<std::string, std::string>& sources) {
  std::set<std::string> done;
  std::vector<std::string> stack;
  std::string out;
  std::function<void(const std::string&)> add = [&](const std::string& file) {
    if (done.count(file)) return;
    for (const auto& s : stack)
      if (s == file) throw IdlError(file + ": #include cycle");
    auto it = sources.find(file);
    if (it == sources.end())
      throw IdlError((stack.empty() ? std::string("idl") : stack.back()) + ": #include \"" + file + "\" not found");
    stack.push_back(file);
    std::istringstream in(it->second);
    std::string line, body;
    while (std::getline(in, line)) {
      std::size_t b = line.find_first_not_of(" \t");
      if (b != std::string::npos && line[b] == '#') {
        const std::string directive = line.substr(b);
        if (directive.rfind("#include", 0) == 0) {
          const auto open = directive.find_first_of("\"<");
          const auto close = open == std::string::npos ? open : directive.find_first_of("\">", open + 1);
          if (open == std::string::npos || close == std::string::npos)
            throw IdlError(file + ": malformed #include: " + directive);
          std::string name = directive.substr(open + 1, close - open - 1);
          const auto slash = name.rfind('/');
          if (slash != std::string::npos && !sources.count(name)) name = name.substr(slash + 1);
          add(name);
        }
        continue;  // every preprocessor line is dropped
      }
      body += line + "\n";
    }
    stack.pop_back();
    done.insert(file);
    out += body;
  };
  add(main_file);
  return out;
}

}  // namespace vacgrasp::idl
