// The graph loader (runtime/src/graph.cc): graph YAML as `vacgrasp run` reads it.
#include <vacgrasp/runtime/graph.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vgfuzz::expect_located_error_only([&] { vacgrasp::load_graph_text(text, "/tmp/fuzz/g.yaml"); });
  return 0;
}
