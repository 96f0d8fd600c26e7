// vacgrasp plugins [DIR...]: the component plugins the runtime finds and loads;
// --describe NAME: one plugin's ports and every parameter its constructor reads
// (the describing logic is the runtime's: vacgrasp/runtime/describe.hpp).
#include <iostream>

#include <vacgrasp/runtime/describe.hpp>
#include <vacgrasp/runtime/plugin_loader.hpp>

#include "cli_support.hpp"
#include "commands.hpp"

namespace vacgrasp {
namespace cli {

int plugins_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::vector<std::string> dirs, sets;
  std::string describe, format = "text", params_file;
  CLI::App app("lists the component plugins the runtime can load: those in DIR..., on VACGRASP_PLUGIN_PATH\n"
               "and in the build's and the installation's plugin folders; --describe NAME prints a plugin's ports\n"
               "and every parameter its constructor reads, with default and limits",
               "vacgrasp plugins");
  app.add_option("DIR", dirs, "more folders to search first");
  app.add_option("--describe", describe, "describe this plugin")->type_name("NAME");
  app.add_option("--format", format, "with --describe: text, yaml or json")
      ->check(CLI::IsMember({"text", "yaml", "json"}))->type_name("text|yaml|json");
  app.add_option("--params", params_file, "with --describe: parameter values (to get past a required file)")
      ->type_name("FILE.yaml");
  app.add_option("--set", sets, "with --describe: one parameter value")->allow_extra_args(false)->type_name("PARAM=V");
  try {
    if (!parse_args(app, args, out)) return 0;
  } catch (const UsageError& e) {
    return usage_error(err, "plugins", e.what());
  }
  PluginCatalog catalog(dirs);
  if (!describe.empty()) {
    const std::string owner = "plugin '" + describe + "'";
    Params given = params_file.empty() ? Params(owner) : Params::from_yaml_file(params_file, owner);
    for (const auto& kv : sets) {
      const auto eq = kv.find('=');
      if (eq == std::string::npos || eq == 0) return usage_error(err, "plugins", "--set " + kv + ": expected PARAM=VALUE");
      given.set_from_text(kv.substr(0, eq), kv.substr(eq + 1));
    }
    out << format_description(describe_component(*catalog.load(describe), given), format);
    return 0;
  }
  for (const auto& name : catalog.available()) {
    try {
      auto lib = catalog.load(name);
      out << name << "  " << (lib->info().description != nullptr ? lib->info().description : "") << "\n    " << lib->path() << "\n";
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
