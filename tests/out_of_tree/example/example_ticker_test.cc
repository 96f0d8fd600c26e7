// The out-of-tree component's own test, on the installed test harness:
// no DDS, no threads, the harness's manual clock.
#include <gtest/gtest.h>

#include <vacgrasp/testing/harness.hpp>

using vacgrasp::testing::ComponentHarness;
using vacgrasp::testing::HarnessOptions;

namespace {

HarnessOptions options() {
  HarnessOptions o;
  o.plugin_path = {EXAMPLE_PLUGIN_DIR};  // where this project builds its plugin
  o.source = "ticker.yaml";
  return o;
}

TEST(ExampleTicker, PublishesOnePointAtItsHeightEveryTenthOfASecond) {
  ComponentHarness h("example_ticker", "height_m: 0.75\n", options());
  h.start();        // first tick right away
  h.advance(0.25);  // ticks at 0.1 and 0.2
  const auto clouds = h.outputs<vg::PointCloud>("cloud");
  ASSERT_EQ(clouds.size(), 3u);
  for (std::uint32_t i = 0; i < 3; ++i) {
    EXPECT_EQ(clouds[i].header().seq(), i);
    EXPECT_FLOAT_EQ(clouds[i].xyz()[2], 0.75f);
  }
}

TEST(ExampleTicker, ANegativeHeightIsALocatedConfigError) {
  try {
    ComponentHarness h("example_ticker", "height_m: -1\n", options());
    FAIL() << "a negative height was accepted";
  } catch (const vacgrasp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("ticker.yaml:1:"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("height_m: expected > 0, got -1"), std::string::npos) << e.what();
  }
}

}  // namespace
