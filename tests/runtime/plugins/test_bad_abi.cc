// Test plugin built for another component ABI (42): the runtime must refuse it.
#include <vacgrasp/component.hpp>

namespace {
constexpr std::uint32_t kForeignAbiVersion = 42;
static_assert(kForeignAbiVersion != vacgrasp::kComponentAbiVersion, "the test needs an ABI the runtime does not speak");
}  // namespace

extern "C" __attribute__((visibility("default"))) const vacgrasp::PluginInfo* vacgrasp_plugin_entry() {
  static const vacgrasp::PluginInfo info{kForeignAbiVersion, "test_bad_abi", "test: wrong ABI", nullptr, nullptr};
  return &info;
}
