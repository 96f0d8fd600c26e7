#include <vacgrasp/runtime/plugin_loader.hpp>

#include <dlfcn.h>
#include <elf.h>
#include <fcntl.h>
#include <link.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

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

// A plugin is foreign code: its entry point and the PluginInfo it returns are
// checked before the runtime reads through them, so a broken library is a
// located error and never a crash of the loader.

// Copies `n` bytes at `p` into `out`; false when they are not readable memory
// of this process. write(2) to a pipe reports EFAULT instead of faulting; the
// raw system call, so a sanitizer's interceptor does not read `p` itself.
bool read_memory(const void* p, void* out, std::size_t n) {
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return false;
  const bool ok = ::syscall(SYS_write, fds[1], p, n) == static_cast<long>(n) &&
                  ::syscall(SYS_read, fds[0], out, n) == static_cast<long>(n);
  ::close(fds[0]);
  ::close(fds[1]);
  return ok;
}

// The NUL-terminated text at `p` (at most `max` characters), or nullopt when
// it is not readable or longer.
bool read_c_string(const char* p, std::string& out, std::size_t max = 4096) {
  out.clear();
  for (std::size_t i = 0; i < max; ++i) {
    char c;
    if (!read_memory(p + i, &c, 1)) return false;
    if (c == '\0') return true;
    out.push_back(c);
  }
  return false;
}

// Whether `address` lies in an executable mapping of this process (/proc/self/maps).
bool is_code(const void* address) {
  const auto a = reinterpret_cast<std::uintptr_t>(address);
  std::ifstream maps("/proc/self/maps");
  for (std::string line; std::getline(maps, line);) {
    std::uintptr_t begin = 0, end = 0;
    char perms[5] = {0};
    if (std::sscanf(line.c_str(), "%lx-%lx %4s", &begin, &end, perms) != 3) continue;
    if (a >= begin && a < end) return perms[2] == 'x';
  }
  return false;
}

std::string address_text(const void* p) {
  std::ostringstream s;
  s << p;
  return s.str();
}

// Whether the dynamic symbol at `address` is a function (an ELF STT_FUNC or
// GNU indirect function), not data that merely bears the entry's name.
bool is_function_symbol(void* address) {
  Dl_info info{};
  ElfW(Sym)* symbol = nullptr;
  if (::dladdr1(address, &info, reinterpret_cast<void**>(&symbol), RTLD_DL_SYMENT) == 0 || symbol == nullptr) {
    return false;
  }
  const unsigned type = ELF64_ST_TYPE(symbol->st_info);
  return (type == STT_FUNC || type == STT_GNU_IFUNC) && is_code(address);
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
  auto refuse = [&](const std::string& what) {
    dlclose(handle);
    return ConfigError("plugin '" + plugin_name + "': " + found + " " + what);
  };
  void* symbol = dlsym(handle, VACGRASP_PLUGIN_ENTRY_SYMBOL);
  if (symbol == nullptr) {
    throw refuse("has no " VACGRASP_PLUGIN_ENTRY_SYMBOL " entry point (was it built with VACGRASP_PLUGIN?)");
  }
  if (!is_function_symbol(symbol)) {
    throw refuse(": " VACGRASP_PLUGIN_ENTRY_SYMBOL " is not a function (a data symbol of that name); "
                 "define it with VACGRASP_PLUGIN");
  }
  using Entry = const PluginInfo* (*)();
  const PluginInfo* info = reinterpret_cast<Entry>(symbol)();
  PluginInfo copy{};
  if (info != nullptr && !read_memory(info, &copy, sizeof copy)) {
    throw refuse(": " VACGRASP_PLUGIN_ENTRY_SYMBOL " returned " + address_text(info) +
                 ", which is not readable memory (expected a pointer to its PluginInfo)");
  }
  if (info == nullptr || copy.abi_version != kComponentAbiVersion) {
    const std::string got = info == nullptr ? "none" : std::to_string(copy.abi_version);
    throw refuse("was built for component ABI version " + got + ", this runtime needs version " +
                 std::to_string(kComponentAbiVersion) + ": rebuild the plugin against this SDK");
  }
  std::string declared, description;
  if (copy.name == nullptr) throw refuse(": its PluginInfo has no name (null): define it with VACGRASP_PLUGIN");
  if (!read_c_string(copy.name, declared)) {
    throw refuse(": its PluginInfo name points to " + address_text(copy.name) + ", not readable text");
  }
  if (copy.description != nullptr && !read_c_string(copy.description, description)) {
    throw refuse(": its PluginInfo description points to " + address_text(copy.description) +
                 ", not readable text");
  }
  for (const auto& [field, fn] : {std::pair<const char*, const void*>{"create", reinterpret_cast<const void*>(copy.create)},
                                  {"destroy", reinterpret_cast<const void*>(copy.destroy)}}) {
    if (fn == nullptr) throw refuse(std::string(": its PluginInfo has a null ") + field + " function");
    if (!is_code(fn)) {
      throw refuse(std::string(": its PluginInfo ") + field + " points to " + address_text(fn) + ", which is not code");
    }
  }
  if (plugin_name != declared) throw refuse("declares itself as '" + declared + "'");
  auto lib = std::make_shared<PluginLibrary>(found, handle, info);
  loaded_.emplace_back(plugin_name, lib);
  return lib;
}

}  // namespace vacgrasp
