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

// Thrown for any configuration mistake; what() is the full, located message.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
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
