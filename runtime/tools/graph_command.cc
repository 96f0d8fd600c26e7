#include <iostream>
#include <map>
#include <set>

#include <vacgrasp/runtime/describe.hpp>
#include <vacgrasp/runtime/graph.hpp>
#include <vacgrasp/runtime/plugin_loader.hpp>

#include "commands.hpp"

namespace vacgrasp {
namespace cli {

int graph_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string path;
  bool dot = false;
  for (const auto& a : args) {
    if (a == "--dot") dot = true;
    else if (a == "--help" || a == "-h") {
      out << "usage: vacgrasp graph GRAPH.yaml [--dot]\n"
             "  prints the components and the topics that connect them; --dot prints Graphviz\n"
             "  (vacgrasp graph g.yaml --dot | dot -Tpng > g.png)\n";
      return 0;
    } else if (path.empty()) path = a;
    else {
      err << "vacgrasp graph: unexpected argument '" << a << "'\n";
      return 2;
    }
  }
  if (path.empty()) {
    err << "usage: vacgrasp graph GRAPH.yaml [--dot]\n";
    return 2;
  }
  Graph g;
  try {
    g = load_graph_file(path);
  } catch (const ConfigError& e) {
    err << e.what() << "\n";
    return 3;
  }
  auto type_of = [&](const std::string& topic) {
    const TopicConfig* t = g.find_topic(topic);
    return t && !t->type_name.empty() ? t->type_name : std::string("(type from ports)");
  };
  if (dot) {
    out << "digraph vacgrasp {\n  rankdir=LR;\n  node [fontname=\"Helvetica\"];\n";
    std::set<std::string> topics;
    for (const auto& c : g.components) {
      out << "  \"" << c.id << "\" [shape=box, style=rounded, label=\"" << c.id << "\\n(" << c.plugin << ")\"];\n";
      for (const auto& b : c.outputs) {
        for (const auto& t : b.topics) {
          topics.insert(t);
          out << "  \"" << c.id << "\" -> \"topic:" << t << "\" [label=\"" << b.port << "\"];\n";
        }
      }
      for (const auto& b : c.inputs) {
        for (const auto& t : b.topics) {
          topics.insert(t);
          out << "  \"topic:" << t << "\" -> \"" << c.id << "\" [label=\"" << b.port << "\"];\n";
        }
      }
    }
    for (const auto& t : topics) {
      out << "  \"topic:" << t << "\" [shape=ellipse, label=\"" << t << "\\n" << type_of(t) << "\"];\n";
    }
    out << "}\n";
    return 0;
  }
  out << "graph " << path << "  (middleware " << g.transport.middleware << ", domain " << g.transport.domain_id
      << ")\n";
  for (const auto& c : g.components) {
    out << "  " << c.id << " [" << c.plugin << "]\n";
    for (const auto& b : c.inputs) {
      const std::string queue = b.queue.text().empty() ? "" : "  queue " + b.queue.text();
      for (const auto& t : b.topics) out << "    <- " << b.port << ": " << t << "  " << type_of(t) << queue << "\n";
    }
    for (const auto& b : c.outputs) {
      for (const auto& t : b.topics) out << "    -> " << b.port << ": " << t << "  " << type_of(t) << "\n";
    }
  }
  // Topics nobody reads or nobody writes are worth a warning.
  std::map<std::string, std::pair<int, int>> use;
  for (const auto& c : g.components) {
    for (const auto& b : c.outputs) for (const auto& t : b.topics) use[t].first++;
    for (const auto& b : c.inputs) for (const auto& t : b.topics) use[t].second++;
  }
  for (const auto& [t, n] : use) {
    if (n.first == 0) out << "  note: topic " << t << " has no writer in this graph (expected from outside?)\n";
    if (n.second == 0) out << "  note: topic " << t << " has no reader in this graph\n";
  }
  return 0;
}

namespace {

const char* kPluginsUsage =
    "usage: vacgrasp plugins [DIR..]\n"
    "       vacgrasp plugins --describe NAME [--format text|yaml|json] [--params FILE.yaml] [--set PARAM=V].. [DIR..]\n"
    "  lists the plugins the runtime finds; --describe prints a plugin's ports and every parameter its\n"
    "  constructor reads, with default and limits (--params/--set give values, to get past a required file)\n";

// `vacgrasp plugins --describe NAME ...`: the describing logic is the runtime's (describe.hpp).
int describe_command(const std::string& name, const std::vector<std::string>& args, std::ostream& out,
                     std::ostream& err) {
  std::vector<std::string> dirs;
  std::string format = "text", params_file;
  std::vector<std::string> sets;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    const bool has_value = i + 1 < args.size();
    if ((a == "--format" || a == "--params" || a == "--set") && !has_value) {
      err << "vacgrasp plugins: " << a << " needs a value\n";
      return 2;
    }
    if (a == "--format") format = args[++i];
    else if (a == "--params") params_file = args[++i];
    else if (a == "--set") sets.push_back(args[++i]);
    else dirs.push_back(a);
  }
  if (format != "text" && format != "yaml" && format != "json") {
    err << "vacgrasp plugins: --format: expected text, yaml or json, got '" << format << "'\n";
    return 2;
  }
  PluginCatalog catalog(dirs);
  const std::string owner = "plugin '" + name + "'";
  Params given = params_file.empty() ? Params(owner) : Params::from_yaml_file(params_file, owner);
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) {
      err << "vacgrasp plugins: --set " << s << ": expected PARAM=VALUE\n";
      return 2;
    }
    given.set_from_text(s.substr(0, eq), s.substr(eq + 1));
  }
  out << format_description(describe_component(*catalog.load(name), given), format);
  return 0;
}

}  // namespace

int plugins_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--help" || args[i] == "-h") {
      out << kPluginsUsage;
      return 0;
    }
    if (args[i] == "--describe") {
      if (i + 1 >= args.size()) {
        err << kPluginsUsage;
        return 2;
      }
      std::vector<std::string> rest(args.begin(), args.begin() + static_cast<std::ptrdiff_t>(i));
      rest.insert(rest.end(), args.begin() + static_cast<std::ptrdiff_t>(i) + 2, args.end());
      return describe_command(args[i + 1], rest, out, err);
    }
  }
  PluginCatalog catalog(args);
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
