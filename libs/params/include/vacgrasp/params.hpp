// Typed, validated access to a component's parameters (the `params:` map of a
// graph node). Every read is checked and every error names the file, the line,
// the component and the value:
//   config/graphs/demo.yaml:14:20: component 'seg': leaf_size_m: expected > 0, got -1
// The runtime remembers which keys a component read; a key it never read is an
// unknown parameter and stops the graph before anything starts.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace YAML {
class Node;
}

namespace vacgrasp {

// Thrown for any configuration mistake; what() is the full, located message
// ("g.yaml:9:14: component 'camera': rate_hz: expected > 0, got -2"). The parts
// are also kept apart, so callers (the runtime's error report, an editor
// integration) need not parse the text: location() "file:line:col" (or "file",
// or "" when unknown), key() the dotted parameter or field name (or ""), and
// message() what is wrong ("expected > 0, got -2").
class ConfigError : public std::runtime_error {
 public:
  // Unstructured: the text is the message; location and key are unknown.
  explicit ConfigError(const std::string& text) : std::runtime_error(text), message_(text) {}
  explicit ConfigError(const char* text) : ConfigError(std::string(text)) {}
  // Structured: what() is `full_text` (which callers build in their own
  // wording), the parts are kept for callers that need them.
  ConfigError(std::string location, std::string key, std::string message, const std::string& full_text)
      : std::runtime_error(full_text), location_(std::move(location)), key_(std::move(key)), message_(std::move(message)) {}
  // The usual wording: "LOCATION: OWNER: KEY: MESSAGE" (empty parts left out).
  static ConfigError located(const std::string& location, const std::string& owner, const std::string& key,
                             const std::string& message) {
    std::string text = location;
    for (const std::string* part : {&owner, &key}) {
      if (!part->empty()) text += (text.empty() ? "" : ": ") + *part;
    }
    text += (text.empty() ? "" : ": ") + message;
    return ConfigError(location, key, message, text);
  }

  const std::string& location() const { return location_; }
  const std::string& key() const { return key_; }
  const std::string& message() const { return message_; }

 private:
  std::string location_;
  std::string key_;
  std::string message_;
};

// What a describing Params (Params::describing) records of one read: the
// parameter's dotted name, its type, its default and its limits, taken from
// the call the component's constructor makes, so no list is kept by hand.
struct ParamDescription {
  std::string name;          // dotted: "rate_hz", "materials.wood.density_kg_m3", "vacuum_levels[].name"
  std::string type;          // double, int, bool, string, path, doubles, strings, map, list of maps, any
  bool required = false;     // a require_* call: no default
  std::string default_text;  // the default as YAML text ("20", "periodic", "[0, 0, 1]"); "" when required
  std::string bounds;        // "> 0 and <= 1000"; "" when unbounded
  std::vector<std::string> one_of;  // accepted values of a string
  std::size_t expected_size = 0;    // of a list of numbers; 0 = any
};

// Inclusive or exclusive limits for a numeric parameter.
struct Bounds {
  std::optional<double> min;
  std::optional<double> max;
  bool min_exclusive = false;
  bool max_exclusive = false;

  static Bounds positive() { return {0.0, std::nullopt, true, false}; }
  static Bounds non_negative() { return {0.0, std::nullopt, false, false}; }
  static Bounds at_least(double v) { return {v, std::nullopt, false, false}; }
  static Bounds between(double lo, double hi) { return {lo, hi, false, false}; }
};

class Params {
 public:
  // An empty parameter set; `owner` names it in messages ("component 'seg'").
  explicit Params(std::string owner = "parameters");
  // Parses YAML text (a map). `source` is the file name used in messages.
  static Params from_yaml_text(const std::string& yaml_text, const std::string& source,
                               const std::string& owner);
  static Params from_yaml_file(const std::string& path, const std::string& owner);
  // A parameter set that records every read (get_*, require_*, has, child,
  // children) for `vacgrasp plugins --describe`. Values come from `given`
  // (usually empty): absent optional values take their defaults and required
  // ones a placeholder that satisfies their bounds ("<name>" for a string or
  // a path), so a constructor can proceed; children() of an absent list gives
  // one placeholder element so the element's fields are recorded too.
  static Params describing(const Params& given);
  // The reads recorded so far by a describing Params (and its child views),
  // in first-read order, one entry per name; empty for an ordinary Params.
  std::vector<ParamDescription> described() const;
  ~Params();
  Params(Params&&) noexcept;
  Params& operator=(Params&&) noexcept;
  Params(const Params&);
  Params& operator=(const Params&);

  bool has(const std::string& name) const;

  // Optional parameters: the default applies when the key is absent.
  double get_double(const std::string& name, double default_value, Bounds bounds = {}) const;
  std::int64_t get_int(const std::string& name, std::int64_t default_value, Bounds bounds = {}) const;
  bool get_bool(const std::string& name, bool default_value) const;
  // `one_of`, when not empty, lists the accepted values.
  std::string get_string(const std::string& name, const std::string& default_value,
                         const std::vector<std::string>& one_of = {}) const;
  // `expected_size` 0 accepts any length.
  std::vector<double> get_doubles(const std::string& name, const std::vector<double>& default_value,
                                  std::size_t expected_size = 0) const;
  std::vector<std::string> get_strings(const std::string& name,
                                       const std::vector<std::string>& default_value) const;

  // A file or folder path (globs allowed). A relative path is taken relative
  // to the folder of the file that holds it, so graphs can be run from anywhere.
  std::string get_path(const std::string& name, const std::string& default_value) const;
  std::string require_path(const std::string& name) const;

  // Required parameters: absent is an error.
  double require_double(const std::string& name, Bounds bounds = {}) const;
  std::string require_string(const std::string& name) const;

  // A nested map, e.g. `materials: {wood: {density_kg_m3: 700}}`.
  Params child(const std::string& name) const;
  // A list of maps, e.g. `vacuum_levels: [{name: I, force_n: 4}]`.
  std::vector<Params> children(const std::string& name) const;
  // The keys of this map, in file order.
  std::vector<std::string> keys() const;

  // Keys present in this map (recursively: "a.b") that were never read.
  std::vector<std::string> unread_keys() const;
  // Throws ConfigError located at `name` (or at the map when name is empty).
  [[noreturn]] void fail(const std::string& name, const std::string& message) const;
  // "file:line:col" of a key, or of the map when name is empty.
  std::string location(const std::string& name = "") const;
  const std::string& owner() const;

  // Sets or replaces a value from text parsed as YAML ("0.01", "[1,2]", "true").
  // Used for command-line overrides (`--set seg.leaf_size_m=0.01`).
  void set_from_text(const std::string& dotted_name, const std::string& yaml_value);
  // The YAML text of this map (for recording the configuration).
  std::string to_yaml() const;

  struct Impl;
  // Wraps an already-parsed YAML map (the graph loader's `params:`).
  friend Params make_params_from_node(const YAML::Node& node, const std::string& source,
                                      const std::string& owner);

 private:
  explicit Params(std::shared_ptr<Impl> impl);
  std::shared_ptr<Impl> impl_;  // shared: child() views share the read-tracking of the root
};

}  // namespace vacgrasp
