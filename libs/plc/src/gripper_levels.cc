#include <vacgrasp/plc/bridge.hpp>

#include <yaml-cpp/yaml.h>

#include <stdexcept>

namespace vacgrasp::plc {

std::vector<std::string> load_vacuum_level_names(const std::string& gripper_file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(gripper_file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(gripper_file + ": " + e.what());
  }
  const YAML::Node levels = root["vacuum_levels"];
  if (!levels || !levels.IsSequence())
    throw std::runtime_error(gripper_file + ": vacuum_levels: expected a list of levels");
  std::vector<std::string> names;
  for (const auto& level : levels) {
    if (!level["name"])
      throw std::runtime_error(gripper_file + ":" + std::to_string(level.Mark().line + 1) + ": vacuum_levels[" +
                               std::to_string(names.size()) + "].name: missing");
    names.push_back(level["name"].as<std::string>());
  }
  return names;
}

}  // namespace vacgrasp::plc
