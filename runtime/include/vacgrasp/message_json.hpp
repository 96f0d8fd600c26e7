// Human- and machine-readable views of any topic sample (topic echo, the demo
// printer, tests). Long sequences (cloud points) are cut to `max_elements`
// items with a note of the full count; max_elements 0 keeps everything.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace vacgrasp {

// Decodes `cdr` as `type_name` and renders it. Throws std::invalid_argument
// for an unknown type and std::runtime_error for undecodable bytes.
std::string message_to_json(const std::string& type_name, const std::vector<std::uint8_t>& cdr,
                            std::size_t max_elements = 0, int indent = -1);
std::string message_to_yaml(const std::string& type_name, const std::vector<std::uint8_t>& cdr,
                            std::size_t max_elements = 16);

}  // namespace vacgrasp
