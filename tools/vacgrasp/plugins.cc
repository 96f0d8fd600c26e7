// vacgrasp plugins [DIR...]: the component plugins the runtime finds and loads.
#include <iostream>

#include <vacgrasp/runtime/plugin_loader.hpp>

#include "cli_support.hpp"
#include "commands.hpp"

namespace vacgrasp {
namespace cli {

int plugins_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<std::string> dirs;
  CLI::App app("lists the component plugins the runtime can load: those in DIR..., on VACGRASP_PLUGIN_PATH\n"
               "and in the build's and the installation's plugin folders",
               "vacgrasp plugins");
  app.add_option("DIR", dirs, "more folders to search first");
  try {
    if (!parse_args(app, args, out)) return 0;
  } catch (const UsageError& e) {
    return usage_error(err, "plugins", e.what());
  }
  PluginCatalog catalog(dirs);
  for (const auto& name : catalog.available()) {
    try {
      auto lib = catalog.load(name);
      out << name << "  " << lib->info().description << "\n    " << lib->path() << "\n";
    } catch (const ConfigError& e) {
      out << name << "  (cannot load: " << e.what() << ")\n";
    }
  }
  if (catalog.available().empty()) {
    err << "no plugins found; searched:";
    for (const auto& d : catalog.search_dirs()) err << " " << d;
    err << "\n";
    return 1;
  }
  return 0;
}

}  // namespace cli
}  // namespace vacgrasp
