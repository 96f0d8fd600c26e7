// The plugin loader refuses malformed plugin libraries with a located error
// (the graph entry of the component that names them), never by crashing.
#include <gtest/gtest.h>

#include <vacgrasp/runtime/plugin_loader.hpp>
#include <vacgrasp/runtime/runtime.hpp>

#include "test_support.hpp"

using vacgrasp::ConfigError;
using vacgrasp::Runtime;
using vacgrasp::RuntimeOptions;
using vacgrasp::load_graph_text;
using namespace vacgrasp::testing;

namespace {

std::string construct_error(const std::string& plugin) {
  try {
    Runtime rt(load_graph_text(dds_header(75) + "components:\n  - {id: p, plugin: " + plugin + "}\n", "g.yaml"),
               RuntimeOptions{});
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(PluginLoader, PluginWithANullNameIsRefusedWithALocatedError) {
  const auto e = construct_error("test_null_name");
  EXPECT_NE(e.find("g.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("component 'p'"), std::string::npos) << e;
  EXPECT_NE(e.find("vacgrasp_plugin_test_null_name.so"), std::string::npos) << e;
  EXPECT_NE(e.find("no name"), std::string::npos) << e;
}

TEST(PluginLoader, PluginWithANullCreateIsRefusedWithALocatedError) {
  const auto e = construct_error("test_null_create");
  EXPECT_NE(e.find("g.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("vacgrasp_plugin_test_null_create.so"), std::string::npos) << e;
  EXPECT_NE(e.find("create"), std::string::npos) << e;
  EXPECT_NE(e.find("null"), std::string::npos) << e;
}

TEST(PluginLoader, EntrySymbolThatIsNotAFunctionIsRefusedUncalled) {
  const auto e = construct_error("test_bad_entry");
  EXPECT_NE(e.find("g.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("vacgrasp_plugin_entry is not a function"), std::string::npos) << e;
}

TEST(PluginLoader, EntryReturningAnUnmappedPointerIsRefused) {
  const auto e = construct_error("test_wild_info");
  EXPECT_NE(e.find("g.yaml:4:"), std::string::npos) << e;
  EXPECT_NE(e.find("not readable memory"), std::string::npos) << e;
}

TEST(PluginLoader, AValidPluginStillLoads) {
  vacgrasp::PluginCatalog catalog({VACGRASP_TEST_PLUGIN_DIR});
  const auto lib = catalog.load("test_source");
  EXPECT_STREQ(lib->info().name, "test_source");
}

}  // namespace
