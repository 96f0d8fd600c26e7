// The omgidl parser and the schema-driven CDR decoder (libs/cdr). First byte:
// < 0x80 decodes the rest as a message of one of the project's topic types
// (idl/*.idl); >= 0x80 parses the rest as IDL text and decodes a fixed buffer
// against its first struct.
#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/cdr/idl.hpp>

#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <vector>

#include "fuzz_support.hpp"

namespace {

struct Schemas {
  std::vector<std::unique_ptr<vacgrasp::idl::Definitions>> defs;
  std::vector<const vacgrasp::idl::StructDef*> roots;
};

const Schemas& schemas() {
  static const Schemas s = [] {
    Schemas out;
    std::map<std::string, std::string> sources;
    for (const auto& e : std::filesystem::directory_iterator(VACGRASP_IDL_DIR)) {
      if (e.path().extension() != ".idl") continue;
      std::ifstream in(e.path());
      std::stringstream text;
      text << in.rdbuf();
      sources[e.path().filename().string()] = text.str();
    }
    for (const auto& [file, text] : sources) {
      const std::string type = "vg::" + file.substr(0, file.size() - 4);
      try {
        auto defs = std::make_unique<vacgrasp::idl::Definitions>(
            vacgrasp::idl::Definitions::parse(vacgrasp::idl::inline_includes(file, sources), file));
        if (const auto* root = defs->find_struct(type)) {
          out.roots.push_back(root);
          out.defs.push_back(std::move(defs));
        }
      } catch (const std::exception&) {
      }
    }
    if (out.roots.empty()) std::abort();  // the IDL folder was not found: the target would test nothing
    return out;
  }();
  return s;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::uint8_t* body = data + 1;
  const std::size_t n = size - 1;
  vacgrasp::cdr::PrintOptions print;
  print.max_elements = 8;
  if (data[0] < 0x80) {
    const auto& s = schemas();
    const auto* root = s.roots[data[0] % s.roots.size()];
    vgfuzz::expect_located_error_only([&] { vacgrasp::cdr::count_values(*root, body, n); });
    vgfuzz::expect_located_error_only([&] {
      std::ostringstream out;
      print.style = data[0] & 1 ? vacgrasp::cdr::Style::Json : vacgrasp::cdr::Style::Yaml;
      vacgrasp::cdr::print_message(*root, body, n, out, print);
    });
  } else {
    vgfuzz::expect_located_error_only([&] {
      const auto defs = vacgrasp::idl::Definitions::parse(std::string(reinterpret_cast<const char*>(body), n), "fuzz.idl");
      static const std::uint8_t kBuffer[64] = {0, 1, 0, 0, 3, 0, 0, 0, 'a', 'b', 0, 0, 2, 0, 0, 0};
      for (const auto& root : defs.structs())
        vgfuzz::expect_located_error_only([&] { vacgrasp::cdr::count_values(root, kBuffer, sizeof kBuffer); });
    });
  }
  return 0;
}
