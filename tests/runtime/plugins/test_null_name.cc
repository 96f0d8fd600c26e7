// Test plugin whose PluginInfo has a null name: the loader must refuse it
// with a located error instead of building a std::string from nullptr.
#include <vacgrasp/component.hpp>

namespace {
class Nothing : public vacgrasp::Component {
 public:
  explicit Nothing(vacgrasp::Context&) {}
};
}  // namespace

extern "C" __attribute__((visibility("default"))) const vacgrasp::PluginInfo* vacgrasp_plugin_entry() {
  static const vacgrasp::PluginInfo info{
      vacgrasp::kComponentAbiVersion, nullptr, "test: null name",
      [](vacgrasp::Context& c) -> vacgrasp::Component* { return new Nothing(c); },
      [](vacgrasp::Component* c) { delete c; }};
  return &info;
}
