// Test plugin whose entry returns a pointer to memory nobody mapped: the
// loader must refuse it instead of reading through the pointer.
#include <cstdint>

#include <vacgrasp/component.hpp>

extern "C" __attribute__((visibility("default"))) const vacgrasp::PluginInfo* vacgrasp_plugin_entry() {
  return reinterpret_cast<const vacgrasp::PluginInfo*>(static_cast<std::uintptr_t>(0x10));
}
