// Test plugin whose PluginInfo has a null create (and destroy): the loader
// must refuse it before the runtime calls through the null pointer.
#include <vacgrasp/component.hpp>

extern "C" __attribute__((visibility("default"))) const vacgrasp::PluginInfo* vacgrasp_plugin_entry() {
  static const vacgrasp::PluginInfo info{vacgrasp::kComponentAbiVersion, "test_null_create", "test: null create",
                                         nullptr, nullptr};
  return &info;
}
