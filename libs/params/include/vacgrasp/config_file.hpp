// Reading configuration files (graphs, grippers, problems, scenes, materials,
// cells, intrinsics) safely: one bounded reader and one YAML parse that every
// loader uses, so a hostile or mistaken path (`gripper_file: /dev/zero`, a
// FIFO, a folder, a 5 GB log) or a YAML file with a key written twice is
// refused with an error naming the file, instead of being read without bound
// or silently half-applied.
#pragma once

#include <cstddef>
#include <string>

namespace YAML {
class Node;
}

namespace vacgrasp {

// No configuration file of this project comes near this (the largest, a
// scene, is a few kB); a problem file with many objects stays far below.
constexpr std::size_t kMaxConfigFileBytes = 16u << 20;  // 16 MiB

// The whole text of a configuration file. Throws ConfigError located at
// `path` when it is missing, not a regular file (a device, a FIFO, a folder,
// a socket), unreadable, or larger than `max_bytes` (checked while reading,
// so a file that grows cannot get past it).
std::string read_config_file(const std::string& path, std::size_t max_bytes = kMaxConfigFileBytes);

// Parses YAML text and applies check_unique_keys. Throws ConfigError
// ("source:line:col: invalid YAML: ...") on a syntax error.
YAML::Node parse_yaml_text(const std::string& yaml_text, const std::string& source);

// Refuses a map anywhere in `root` that holds the same key twice
// ("g.yaml:7:3: duplicate key 'rate_hz' (first at line 5)"): yaml-cpp keeps
// both and a lookup silently takes one of them. Also refuses a document whose
// aliases expand to more than a million nodes (a "billion laughs" file).
void check_unique_keys(const YAML::Node& root, const std::string& source);

}  // namespace vacgrasp
