#include <vacgrasp/params.hpp>
#include <vacgrasp/config_file.hpp>

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace vacgrasp {

struct Params::Impl {
  std::string source;   // file name for messages
  std::string owner;    // "component 'seg'"
  std::string prefix;   // dotted path of this map inside the root ("" for the root)
  YAML::Node node;      // a map (or null when empty)
  // Shared by a root and all its child views: which dotted keys were read,
  // and which container keys were entered (so their own keys are checked).
  std::shared_ptr<std::set<std::string>> read_keys;
  std::shared_ptr<std::set<std::string>> entered_keys;
  // Set for a describing Params (and shared by its child views): every read, recorded.
  std::shared_ptr<std::vector<ParamDescription>> described;
};

namespace {

std::string mark_text(const std::string& source, const YAML::Mark& mark) {
  if (mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

// `precision` 6 is the wording of error messages (kept as it is); descriptions use 15.
std::string format_number(double v, int precision = 6) {
  std::ostringstream s;
  s.precision(precision);
  s << v;
  return s.str();
}

std::string describe_value(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

std::string bounds_text(const Bounds& b, int precision = 6) {
  std::string t;
  if (b.min) t += (b.min_exclusive ? "> " : ">= ") + format_number(*b.min, precision);
  if (b.max) {
    t += std::string(t.empty() ? "" : " and ") + (b.max_exclusive ? "< " : "<= ") + format_number(*b.max, precision);
  }
  return t;
}

bool within(const Bounds& b, double v) {
  if (b.min && (b.min_exclusive ? !(v > *b.min) : !(v >= *b.min))) return false;
  if (b.max && (b.max_exclusive ? !(v < *b.max) : !(v <= *b.max))) return false;
  return true;
}

constexpr int kDescribePrecision = 15;  // a description shows a default or a bound exactly

std::string list_text(const std::vector<double>& v) {
  std::string t;
  for (double d : v) t += (t.empty() ? "" : ", ") + format_number(d, kDescribePrecision);
  return "[" + t + "]";
}

std::string list_text(const std::vector<std::string>& v) {
  std::string t;
  for (const auto& e : v) t += (t.empty() ? "" : ", ") + e;
  return "[" + t + "]";
}

// A value that satisfies `b`, for a required number a describing Params must invent.
double placeholder_within(const Bounds& b) {
  if (b.min && b.max) return (*b.min + *b.max) / 2;
  if (b.min) return b.min_exclusive ? *b.min + 1 : *b.min;
  if (b.max) return b.max_exclusive ? *b.max - 1 : *b.max;
  return 1.0;
}

// Records one read of a describing Params; the first read of a name wins,
// except over a bare has() (type "any"), which a typed read refines.
void record(const Params::Impl& impl, const std::string& name, ParamDescription d) {
  if (!impl.described) return;
  d.name = impl.prefix.empty() ? name : impl.prefix + "." + name;
  for (auto& e : *impl.described) {
    if (e.name != d.name) continue;
    if (e.type == "any" && d.type != "any") e = std::move(d);
    return;
  }
  impl.described->push_back(std::move(d));
}

ParamDescription entry(const std::string& type, const std::string& default_text, const Bounds& bounds = {}) {
  ParamDescription d;
  d.type = type;
  d.default_text = default_text;
  d.bounds = bounds_text(bounds, kDescribePrecision);
  return d;
}

ParamDescription required_entry(const std::string& type, const Bounds& bounds = {}) {
  ParamDescription d = entry(type, "", bounds);
  d.required = true;
  return d;
}

}  // namespace

Params::Params(std::string owner) : impl_(std::make_shared<Impl>()) {
  impl_->owner = std::move(owner);
  impl_->source = "<parameters>";
  impl_->node = YAML::Node(YAML::NodeType::Map);
  impl_->read_keys = std::make_shared<std::set<std::string>>();
  impl_->entered_keys = std::make_shared<std::set<std::string>>();
}

Params::Params(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
Params::~Params() = default;
Params::Params(Params&&) noexcept = default;
Params& Params::operator=(Params&&) noexcept = default;
Params::Params(const Params&) = default;
Params& Params::operator=(const Params&) = default;

Params Params::from_yaml_text(const std::string& yaml_text, const std::string& source,
                              const std::string& owner) {
  Params p(owner);
  p.impl_->source = source;
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError::located(mark_text(source, e.mark), owner, "", "invalid YAML: " + e.msg);
  }
  check_unique_keys(node, source);
  if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) {
    throw ConfigError::located(mark_text(source, node.Mark()), owner, "",
                               "expected a map of parameters, got " + describe_value(node));
  }
  p.impl_->node.reset(node);
  return p;
}

Params Params::from_yaml_file(const std::string& path, const std::string& owner) {
  return from_yaml_text(read_config_file(path), path, owner);
}


Params Params::describing(const Params& given) {
  Params p(given);
  p.impl_ = std::make_shared<Impl>(*given.impl_);
  p.impl_->read_keys = std::make_shared<std::set<std::string>>();
  p.impl_->entered_keys = std::make_shared<std::set<std::string>>();
  p.impl_->described = std::make_shared<std::vector<ParamDescription>>();
  return p;
}

std::vector<ParamDescription> Params::described() const {
  return impl_->described ? *impl_->described : std::vector<ParamDescription>{};
}

bool Params::has(const std::string& name) const {
  record(*impl_, name, entry("any", ""));
  const YAML::Node& map = impl_->node;
  return map.IsMap() && map[name].IsDefined() && !map[name].IsNull();
}

std::string Params::location(const std::string& name) const {
  if (!name.empty() && impl_->node.IsMap()) {
    for (const auto& kv : impl_->node) {
      if (kv.first.Scalar() == name) return mark_text(impl_->source, kv.second.Mark());
    }
  }
  return mark_text(impl_->source, impl_->node.Mark());
}

const std::string& Params::owner() const { return impl_->owner; }

void Params::fail(const std::string& name, const std::string& message) const {
  const std::string key = impl_->prefix.empty() ? name : (name.empty() ? impl_->prefix : impl_->prefix + "." + name);
  throw ConfigError(location(name), key, message,
                    location(name) + ": " + impl_->owner + ": " + (key.empty() ? "" : key + ": ") + message);
}

namespace {

// A missing required value: located at the map that lacks it (the text of
// fail("", ...)), with the missing parameter as the key.
[[noreturn]] void fail_missing(const Params& p, const Params::Impl& impl, const std::string& name,
                               const std::string& message) {
  const std::string key = impl.prefix.empty() ? name : impl.prefix + "." + name;
  throw ConfigError(p.location(), key, message,
                    p.location() + ": " + impl.owner + ": " + (impl.prefix.empty() ? "" : impl.prefix + ": ") + message);
}

// A looked-up value; `present` is false when the key is absent or null.
struct Found {
  bool present = false;
  YAML::Node node;
  bool IsDefined() const { return present; }
  bool IsScalar() const { return present && node.IsScalar(); }
  bool IsSequence() const { return present && node.IsSequence(); }
  bool IsMap() const { return present && node.IsMap(); }
};

// Looks a key up and marks it read.
Found lookup(Params::Impl& impl, const std::string& name) {
  impl.read_keys->insert(impl.prefix.empty() ? name : impl.prefix + "." + name);
  if (!impl.node.IsMap()) return {};
  const YAML::Node& map = impl.node;  // const: a lookup must not insert the key
  YAML::Node n = map[name];
  if (!n.IsDefined() || n.IsNull()) return {};
  return {true, n};
}

}  // namespace

double Params::get_double(const std::string& name, double default_value, Bounds bounds) const {
  record(*impl_, name, entry("double", format_number(default_value, kDescribePrecision), bounds));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  double v = default_value;
  if (f.IsDefined()) {
    if (!n.IsScalar()) fail(name, "expected a number, got " + describe_value(n));
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(name, "expected a number, got " + describe_value(n));
    }
    if (!std::isfinite(v)) fail(name, "expected a finite number, got " + describe_value(n));
  }
  if (!within(bounds, v)) fail(name, "expected " + bounds_text(bounds) + ", got " + format_number(v));
  return v;
}

double Params::require_double(const std::string& name, Bounds bounds) const {
  record(*impl_, name, required_entry("double", bounds));
  if (impl_->described && !has(name)) return placeholder_within(bounds);
  if (!has(name)) fail_missing(*this, *impl_, name, "missing required parameter '" + name + "' (a number" +
                               (bounds_text(bounds).empty() ? "" : ", " + bounds_text(bounds)) + ")");
  return get_double(name, 0.0, bounds);
}

std::int64_t Params::get_int(const std::string& name, std::int64_t default_value, Bounds bounds) const {
  record(*impl_, name, entry("int", std::to_string(default_value), bounds));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  std::int64_t v = default_value;
  if (f.IsDefined()) {
    if (!n.IsScalar()) fail(name, "expected an integer, got " + describe_value(n));
    try {
      v = n.as<std::int64_t>();
    } catch (const YAML::Exception&) {
      fail(name, "expected an integer, got " + describe_value(n));
    }
  }
  if (!within(bounds, static_cast<double>(v))) {
    fail(name, "expected " + bounds_text(bounds) + ", got " + std::to_string(v));
  }
  return v;
}

bool Params::get_bool(const std::string& name, bool default_value) const {
  record(*impl_, name, entry("bool", default_value ? "true" : "false"));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  if (!f.IsDefined()) return default_value;
  try {
    if (n.IsScalar()) return n.as<bool>();
  } catch (const YAML::Exception&) {
  }
  fail(name, "expected true or false, got " + describe_value(n));
}

std::string Params::get_string(const std::string& name, const std::string& default_value,
                               const std::vector<std::string>& one_of) const {
  ParamDescription d = entry("string", default_value);
  d.one_of = one_of;
  record(*impl_, name, std::move(d));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  std::string v = default_value;
  if (f.IsDefined()) {
    if (!n.IsScalar()) fail(name, "expected a string, got " + describe_value(n));
    v = n.Scalar();
  }
  if (!one_of.empty()) {
    bool ok = false;
    std::string list;
    for (const auto& o : one_of) {
      ok = ok || o == v;
      list += (list.empty() ? "" : ", ") + o;
    }
    if (!ok) fail(name, "expected one of " + list + ", got '" + v + "'");
  }
  return v;
}

std::string Params::require_string(const std::string& name) const {
  record(*impl_, name, required_entry("string"));
  if (impl_->described && !has(name)) return "<" + name + ">";
  if (!has(name)) fail_missing(*this, *impl_, name, "missing required parameter '" + name + "' (a string)");
  return get_string(name, "");
}

std::vector<double> Params::get_doubles(const std::string& name, const std::vector<double>& default_value,
                                        std::size_t expected_size) const {
  ParamDescription d = entry("doubles", list_text(default_value));
  d.expected_size = expected_size;
  record(*impl_, name, std::move(d));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  std::vector<double> v = default_value;
  if (f.IsDefined()) {
    if (!n.IsSequence()) fail(name, "expected a list of numbers, got " + describe_value(n));
    v.clear();
    for (std::size_t i = 0; i < n.size(); ++i) {
      try {
        v.push_back(n[i].as<double>());
      } catch (const YAML::Exception&) {
        fail(name, "element " + std::to_string(i) + ": expected a number, got " + describe_value(n[i]));
      }
    }
  }
  if (expected_size != 0 && v.size() != expected_size) {
    fail(name, "expected " + std::to_string(expected_size) + " numbers, got " + std::to_string(v.size()));
  }
  return v;
}

std::vector<std::string> Params::get_strings(const std::string& name,
                                             const std::vector<std::string>& default_value) const {
  record(*impl_, name, entry("strings", list_text(default_value)));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  if (!f.IsDefined()) return default_value;
  if (n.IsScalar()) return {n.Scalar()};
  if (!n.IsSequence()) fail(name, "expected a list of strings, got " + describe_value(n));
  std::vector<std::string> v;
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsScalar()) fail(name, "element " + std::to_string(i) + ": expected a string, got " + describe_value(n[i]));
    v.push_back(n[i].Scalar());
  }
  return v;
}

std::string Params::get_path(const std::string& name, const std::string& default_value) const {
  record(*impl_, name, entry("path", default_value));
  const std::string value = get_string(name, default_value);
  if (value.empty() || value[0] == '/') return value;
  const std::filesystem::path source(impl_->source);
  if (impl_->source.empty() || impl_->source[0] == '<' || !source.has_parent_path()) return value;
  return (source.parent_path() / value).lexically_normal().string();
}

std::string Params::require_path(const std::string& name) const {
  record(*impl_, name, required_entry("path"));
  if (impl_->described && !has(name)) return "<" + name + ">";
  if (!has(name)) fail_missing(*this, *impl_, name, "missing required parameter '" + name + "' (a path)");
  return get_path(name, "");
}

Params Params::child(const std::string& name) const {
  record(*impl_, name, entry("map", ""));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  const std::string path = impl_->prefix.empty() ? name : impl_->prefix + "." + name;
  impl_->entered_keys->insert(path);
  if (f.IsDefined() && !n.IsMap()) fail(name, "expected a map, got " + describe_value(n));
  auto impl = std::make_shared<Impl>(*impl_);
  impl->prefix = path;
  impl->node.reset(f.IsDefined() ? n : YAML::Node(YAML::NodeType::Map));
  return Params(impl);
}

std::vector<Params> Params::children(const std::string& name) const {
  record(*impl_, name, entry("list of maps", ""));
  const Found f = lookup(*impl_, name);
  const YAML::Node& n = f.node;
  const std::string path = impl_->prefix.empty() ? name : impl_->prefix + "." + name;
  impl_->entered_keys->insert(path);
  std::vector<Params> out;
  if (!f.IsDefined() && impl_->described) {
    // One placeholder element, so the fields the component reads of each element are recorded.
    auto impl = std::make_shared<Impl>(*impl_);
    impl->prefix = path + "[]";
    impl->node.reset(YAML::Node(YAML::NodeType::Map));
    out.push_back(Params(impl));
    return out;
  }
  if (!f.IsDefined()) return out;
  if (!n.IsSequence()) fail(name, "expected a list of maps, got " + describe_value(n));
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap()) fail(name, "element " + std::to_string(i) + ": expected a map, got " + describe_value(n[i]));
    auto impl = std::make_shared<Impl>(*impl_);
    impl->prefix = path + "[" + std::to_string(i) + "]";
    impl->node.reset(n[i]);
    impl_->entered_keys->insert(impl->prefix);
    out.push_back(Params(impl));
  }
  return out;
}

std::vector<std::string> Params::keys() const {
  std::vector<std::string> k;
  if (!impl_->node.IsMap()) return k;
  for (const auto& kv : impl_->node) k.push_back(kv.first.Scalar());
  return k;
}

namespace {
void collect_unread(const YAML::Node& node, const std::string& prefix, const std::set<std::string>& read,
                    const std::set<std::string>& entered, std::vector<std::string>& out) {
  if (!node.IsMap()) return;
  for (const auto& kv : node) {
    const std::string key = prefix.empty() ? kv.first.Scalar() : prefix + "." + kv.first.Scalar();
    if (!read.count(key)) {
      out.push_back(key);
      continue;
    }
    if (!entered.count(key)) continue;
    if (kv.second.IsMap()) collect_unread(kv.second, key, read, entered, out);
    if (kv.second.IsSequence()) {
      for (std::size_t i = 0; i < kv.second.size(); ++i) {
        const std::string element = key + "[" + std::to_string(i) + "]";
        if (entered.count(element)) collect_unread(kv.second[i], element, read, entered, out);
      }
    }
  }
}
}  // namespace

std::vector<std::string> Params::unread_keys() const {
  std::vector<std::string> out;
  collect_unread(impl_->node, impl_->prefix, *impl_->read_keys, *impl_->entered_keys, out);
  return out;
}

void Params::set_from_text(const std::string& dotted_name, const std::string& yaml_value) {
  YAML::Node value;
  try {
    value = YAML::Load(yaml_value);
  } catch (const YAML::Exception& e) {
    const std::string message = "cannot parse value '" + yaml_value + "': " + e.msg;
    throw ConfigError("", dotted_name, message, impl_->owner + ": " + dotted_name + ": " + message);
  }
  if (!impl_->node.IsMap()) impl_->node.reset(YAML::Node(YAML::NodeType::Map));
  YAML::Node cursor = impl_->node;
  std::string rest = dotted_name;
  for (;;) {
    const auto dot = rest.find('.');
    const std::string head = rest.substr(0, dot);
    if (head.empty()) {
      throw ConfigError("", dotted_name, "empty parameter name",
                        impl_->owner + ": empty parameter name in '" + dotted_name + "'");
    }
    if (dot == std::string::npos) {
      cursor[head] = value;
      return;
    }
    YAML::Node next = cursor[head];
    if (!next.IsDefined() || next.IsNull() || !next.IsMap()) {
      cursor[head] = YAML::Node(YAML::NodeType::Map);
    }
    cursor.reset(cursor[head]);
    rest = rest.substr(dot + 1);
  }
}

std::string Params::to_yaml() const {
  YAML::Emitter out;
  out << impl_->node;
  return out.c_str();
}

Params make_params_from_node(const YAML::Node& node, const std::string& source, const std::string& owner) {
  Params p(owner);
  p.impl_->source = source;
  p.impl_->node.reset(node.IsDefined() && !node.IsNull() ? node : YAML::Node(YAML::NodeType::Map));
  if (!p.impl_->node.IsMap()) {
    throw ConfigError::located(mark_text(source, node.Mark()), owner, "params",
                               "expected a map, got " + describe_value(node));
  }
  return p;
}

}  // namespace vacgrasp
