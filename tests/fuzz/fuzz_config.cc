// The configuration YAML loaders: parameter maps (libs/params), scene files
// (libs/synthetic) and gripper files (libs/grasp). The first byte picks one.
#include <vacgrasp/config_file.hpp>
#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/params.hpp>
#include <vacgrasp/synthetic/synthetic_camera.hpp>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  switch (data[0] % 3) {
    case 0:
      vgfuzz::expect_located_error_only([&] {
        const vacgrasp::Params p = vacgrasp::Params::from_yaml_text(text, "p.yaml", "component 'c'");
        // A component's typical reads, so the typed accessors see hostile values too.
        for (const auto& k : p.keys()) {
          vgfuzz::expect_located_error_only([&] { p.get_double(k, 0.0, vacgrasp::Bounds::positive()); });
          vgfuzz::expect_located_error_only([&] { p.get_doubles(k, {}, 3); });
          vgfuzz::expect_located_error_only([&] { p.get_string(k, ""); });
          vgfuzz::expect_located_error_only([&] { p.children(k); });
        }
        p.unread_keys();
      });
      break;
    case 1:
      vgfuzz::expect_located_error_only([&] { vacgrasp::synthetic::parse_scene(text, "s.yaml"); });
      break;
    default:
      vgfuzz::expect_located_error_only([&] { vacgrasp::grasp::parse_gripper_text(text, "gr.yaml"); });
      break;
  }
  return 0;
}
