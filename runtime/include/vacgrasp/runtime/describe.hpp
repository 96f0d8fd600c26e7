// What a component plugin needs: its ports and every parameter with its
// default and limits, as `vacgrasp plugins --describe NAME` prints them.
//
// Nothing is kept by hand: the component's constructor runs once against a
// describing Params (Params::describing), which records each get_*,
// require_*, has, child and children call, and a context that records the
// ports and timers it declares. Required values get placeholders so the
// constructor proceeds; one that needs a real file (or a value the
// placeholder does not satisfy) stops it, and the description then says how
// far it got and why. Run the constructor with real values (`given`) to go
// further.
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/params.hpp>
#include <vacgrasp/runtime/plugin_loader.hpp>

namespace vacgrasp {

struct PortDescription {
  std::string name;
  std::string type_name;  // "vg::PointCloud"; "" for a raw port (its type comes from the topic)
};

struct ComponentDescription {
  std::string plugin;
  std::string description;
  std::string library;                      // file path
  std::vector<PortDescription> inputs;
  std::vector<PortDescription> outputs;
  std::vector<double> timer_periods_s;      // every(period_s) calls, with the values read
  std::vector<ParamDescription> params;     // in the order the constructor reads them
  std::vector<std::string> given_but_unread; // keys of `given` the constructor never read
  bool complete = true;                     // the constructor ran to its end
  std::string stopped_because;              // else what it threw
};

// Builds the component once from `given` (usually an empty Params) in
// describing mode and destroys it again; never starts it.
ComponentDescription describe_component(const PluginLibrary& library, const Params& given);

// format: "text", "yaml" or "json" (throws std::invalid_argument otherwise).
std::string format_description(const ComponentDescription& d, const std::string& format);

}  // namespace vacgrasp
