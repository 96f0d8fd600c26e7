// Test plugin whose entry symbol is data, not a function: calling it would
// jump into a non-executable page. The loader must refuse it unrun.
#include <vacgrasp/component.hpp>

extern "C" __attribute__((visibility("default"))) const unsigned char vacgrasp_plugin_entry[16] = {0};
