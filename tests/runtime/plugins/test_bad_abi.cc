// Test plugin built for a future component ABI: the runtime must refuse it.
#include <vacgrasp/component.hpp>

extern "C" __attribute__((visibility("default"))) const vacgrasp::PluginInfo* vacgrasp_plugin_entry() {
  static const vacgrasp::PluginInfo info{vacgrasp::kComponentAbiVersion + 41, "test_bad_abi", "test: wrong ABI",
                                         nullptr, nullptr};
  return &info;
}
