#include <vacgrasp/runtime/plugin_loader.hpp>

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <set>

#ifndef VACGRASP_BUILD_PLUGIN_DIR
#define VACGRASP_BUILD_PLUGIN_DIR ""
#endif
#ifndef VACGRASP_INSTALL_PLUGIN_DIR
#define VACGRASP_INSTALL_PLUGIN_DIR ""
#endif

namespace vacgrasp {
namespace fs = std::filesystem;

namespace {
constexpr const char* kPrefix = "vacgrasp_plugin_";
constexpr const char* kSuffix = ".so";

std::string executable_dir() {
  std::error_code ec;
  fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : self.parent_path().string();
}
}  // namespace

PluginLibrary::PluginLibrary(const std::string& path, void* handle, const PluginInfo* info)
    : path_(path), handle_(handle), info_(info) {}

PluginLibrary::~PluginLibrary() {
  if (handle_ != nullptr) dlclose(handle_);
}

std::string PluginCatalog::file_name_for(const std::string& plugin_name) {
  return std::string(kPrefix) + plugin_name + kSuffix;
}

PluginCatalog::PluginCatalog(std::vector<std::string> extra_dirs) : dirs_(std::move(extra_dirs)) {
  if (const char* env = std::getenv("VACGRASP_PLUGIN_PATH")) {
    std::string all(env);
    std::size_t start = 0;
    while (start <= all.size()) {
      const std::size_t colon = all.find(':', start);
      const std::string dir = all.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
      if (!dir.empty()) dirs_.push_back(dir);
      if (colon == std::string::npos) break;
      start = colon + 1;
    }
  }
  // Installed runtime: <prefix>/bin/vacgrasp -> <prefix>/lib/vacgrasp/plugins.
  const std::string exe_dir = executable_dir();
  if (!exe_dir.empty()) {
    const fs::path installed = fs::path(exe_dir) / ".." / VACGRASP_INSTALL_PLUGIN_DIR;
    // The build tree layout: build/bin/vacgrasp -> build/plugins.
    const fs::path build_tree = fs::path(exe_dir) / ".." / "plugins";
    for (const fs::path& p : {build_tree, installed}) {
      if (fs::is_directory(p)) dirs_.push_back(fs::weakly_canonical(p).string());
    }
  }
  if (std::string(VACGRASP_BUILD_PLUGIN_DIR).size() > 0) dirs_.push_back(VACGRASP_BUILD_PLUGIN_DIR);
  // Drop duplicates, keep order.
  std::vector<std::string> unique;
  for (const auto& d : dirs_) {
    if (std::find(unique.begin(), unique.end(), d) == unique.end()) unique.push_back(d);
  }
  dirs_ = std::move(unique);
}

std::vector<std::string> PluginCatalog::available() const {
  std::set<std::string> names;
  for (const auto& dir : dirs_) {
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string f = entry.path().filename().string();
      if (f.rfind(kPrefix, 0) == 0 && f.size() > std::string(kPrefix).size() + 3 &&
          f.compare(f.size() - 3, 3, kSuffix) == 0) {
        names.insert(f.substr(std::string(kPrefix).size(), f.size() - std::string(kPrefix).size() - 3));
      }
    }
  }
  return {names.begin(), names.end()};
}

std::shared_ptr<PluginLibrary> PluginCatalog::load(const std::string& plugin_name) {
  for (auto& [name, weak] : loaded_) {
    if (name == plugin_name) {
      if (auto lib = weak.lock()) return lib;
    }
  }
  std::string found;
  for (const auto& dir : dirs_) {
    const fs::path candidate = fs::path(dir) / file_name_for(plugin_name);
    if (fs::exists(candidate)) {
      found = candidate.string();
      break;
    }
  }
  if (found.empty()) {
    std::string dirs, known;
    for (const auto& d : dirs_) dirs += (dirs.empty() ? "" : ", ") + d;
    for (const auto& k : available()) known += (known.empty() ? "" : ", ") + k;
    throw ConfigError("unknown plugin '" + plugin_name + "' (known plugins: " + (known.empty() ? "none" : known) +
                      "; searched: " + (dirs.empty() ? "no folder" : dirs) +
                      "; add a folder with plugin_path or VACGRASP_PLUGIN_PATH)");
  }
  void* handle = dlopen(found.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw ConfigError("plugin '" + plugin_name + "': cannot load " + found + ": " + dlerror());
  }
  using Entry = const PluginInfo* (*)();
  auto entry = reinterpret_cast<Entry>(dlsym(handle, VACGRASP_PLUGIN_ENTRY_SYMBOL));
  if (entry == nullptr) {
    dlclose(handle);
    throw ConfigError("plugin '" + plugin_name + "': " + found + " has no " VACGRASP_PLUGIN_ENTRY_SYMBOL
                      " entry point (was it built with VACGRASP_PLUGIN?)");
  }
  const PluginInfo* info = entry();
  if (info == nullptr || info->abi_version != kComponentAbiVersion) {
    const std::string got = info == nullptr ? "none" : std::to_string(info->abi_version);
    dlclose(handle);
    throw ConfigError("plugin '" + plugin_name + "': " + found + " was built for component ABI version " + got +
                      ", this runtime needs version " + std::to_string(kComponentAbiVersion) +
                      ": rebuild the plugin against this SDK");
  }
  if (plugin_name != info->name) {
    const std::string declared = info->name;
    dlclose(handle);
    throw ConfigError("plugin '" + plugin_name + "': " + found + " declares itself as '" + declared + "'");
  }
  auto lib = std::make_shared<PluginLibrary>(found, handle, info);
  loaded_.emplace_back(plugin_name, lib);
  return lib;
}

}  // namespace vacgrasp
