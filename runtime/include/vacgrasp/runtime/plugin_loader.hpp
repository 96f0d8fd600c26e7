// Finds and loads component libraries. A plugin named `file_sensor` lives in
// `vacgrasp_plugin_file_sensor.so`, searched in order in: the graph's
// plugin_path, $VACGRASP_PLUGIN_PATH (colon-separated), the build tree, and
// the install prefix (<prefix>/lib/vacgrasp/plugins).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <vacgrasp/component.hpp>

namespace vacgrasp {

// A loaded library. Instances keep a shared reference so the code stays
// mapped while any component made from it lives.
class PluginLibrary {
 public:
  PluginLibrary(const std::string& path, void* handle, const PluginInfo* info);
  ~PluginLibrary();
  PluginLibrary(const PluginLibrary&) = delete;
  PluginLibrary& operator=(const PluginLibrary&) = delete;
  const PluginInfo& info() const { return *info_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  void* handle_;
  const PluginInfo* info_;
};

class PluginCatalog {
 public:
  explicit PluginCatalog(std::vector<std::string> extra_dirs = {});
  // Throws ConfigError naming the plugin, the folders searched and the plugins
  // found there, or the ABI mismatch.
  std::shared_ptr<PluginLibrary> load(const std::string& plugin_name);
  // Names of every plugin found in the search folders.
  std::vector<std::string> available() const;
  const std::vector<std::string>& search_dirs() const { return dirs_; }

  static std::string file_name_for(const std::string& plugin_name);

 private:
  std::vector<std::string> dirs_;
  std::vector<std::pair<std::string, std::weak_ptr<PluginLibrary>>> loaded_;
};

}  // namespace vacgrasp
