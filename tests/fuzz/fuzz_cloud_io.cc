// PCD, PLY and depth-PNG readers (libs/cloud_io). The first byte picks the kind.
#include <vacgrasp/cloud_io/cloud_io.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kNames[] = {"f.pcd", "f.ply", "f.png"};
  const std::string name = kNames[data[0] % 3];
  const std::string bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  vacgrasp::cloud_io::DepthImageOptions options;
  options.intrinsics = {500, 500, 320, 240};
  options.max_points = 1u << 20;  // keeps each run small; the limit itself is what is checked
  vgfuzz::expect_located_error_only([&] { vacgrasp::cloud_io::parse_cloud_bytes(bytes, name, options); });
  return 0;
}
