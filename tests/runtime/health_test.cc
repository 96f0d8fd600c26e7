// The health topic: every process publishes vg::ProcessHealth (per-component
// counters) on the graph's health topic. Real runtime, real Fast DDS
// participants, loopback only, private domains 53-54.
#include <gtest/gtest.h>

#include <unistd.h>

#include <mutex>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/runtime.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "graph_error.hpp"
#include "test_support.hpp"

using vacgrasp::ConfigError;
using vacgrasp::Runtime;
using vacgrasp::RuntimeOptions;
using vacgrasp::load_graph_text;
using namespace vacgrasp::testing;

namespace {

TEST(Health, OnByDefaultAndConfigurable) {
  const std::string comps = "components:\n  - {id: s, plugin: test_source, outputs: {out: /a}}\n";
  const auto d = load_graph_text(comps, "cell.yaml");
  EXPECT_TRUE(d.health.enabled);
  EXPECT_EQ(d.health.topic, "/vacgrasp/health");
  EXPECT_DOUBLE_EQ(d.health.period_s, 1.0);
  EXPECT_EQ(d.name, "cell");  // no name: the file name
  const auto g = load_graph_text("name: line3\nhealth: {topic: /line3/health, period_s: 0.5}\n" + comps, "g.yaml");
  EXPECT_EQ(g.health.topic, "/line3/health");
  EXPECT_DOUBLE_EQ(g.health.period_s, 0.5);
  EXPECT_EQ(g.name, "line3");
  EXPECT_FALSE(load_graph_text("health: {enabled: false}\n" + comps, "g.yaml").health.enabled);
  EXPECT_NE(graph_error("health: {period_s: 0}\n" + comps).find("g.yaml:1:20: health: period_s: expected > 0"),
            std::string::npos)
      << graph_error("health: {period_s: 0}\n" + comps);
  EXPECT_NE(graph_error("health: {rate: 1}\n" + comps).find("health: rate: unknown field (known: enabled, topic, period_s)"),
            std::string::npos);
}

TEST(Health, TheHealthTopicMustNotCarryAnotherType) {
  try {
    Runtime rt(load_graph_text(dds_header(53) +
                                   "topics:\n  - {name: /vacgrasp/health, type: PointCloud}\n"
                                   "components:\n  - {id: s, plugin: test_source, outputs: {out: /a}}\n",
                               "g.yaml"),
               RuntimeOptions{});
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("g.yaml:4:5: topic '/vacgrasp/health' is the health topic"), std::string::npos)
        << e.what();
  }
}

TEST(Health, ARunningGraphReportsItsComponentsAndTheirCounters) {
  TempDir dir("health_sample");
  std::ostringstream log;
  RuntimeOptions options;
  options.log = &log;
  Runtime rt(load_graph_text(pipeline_graph(53, dir.file("seq"), 100000, 50) +
                                 "name: health_test\nhealth: {period_s: 0.2}\n",
                             "g.yaml"),
             options);

  vacgrasp::TransportConfig probe_config = rt.graph().transport;
  probe_config.participant_name = "health-probe";
  auto probe = vacgrasp::make_transport(probe_config);
  std::mutex mutex;
  std::vector<vg::ProcessHealth> reports;
  auto reader = probe->create_reader("/vacgrasp/health", "vg::ProcessHealth", vacgrasp::QosSpec{},
                                     [&](vacgrasp::RawSample&& s) {
                                       vg::ProcessHealth m;
                                       vacgrasp::deserialize_message(s.cdr, m);
                                       std::lock_guard<std::mutex> lock(mutex);
                                       reports.push_back(std::move(m));
                                     });
  rt.start();
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  std::optional<vg::ProcessHealth> seen;
  while (!seen && std::chrono::steady_clock::now() < until) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    std::lock_guard<std::mutex> lock(mutex);
    // A window counts the callbacks that finished in it: wait for one where
    // both the source's timer and the sink's input ran.
    for (const auto& r : reports) {
      bool sink_ran = false, source_ran = false;
      for (const auto& c : r.components()) {
        sink_ran = sink_ran || (c.id() == "sink" && c.samples_in() > 0 && c.callbacks() > 0);
        source_ran = source_ran || (c.id() == "src" && c.callbacks() > 0);
      }
      if (sink_ran && source_ran) seen = r;
    }
  }
  rt.stop();
  ASSERT_TRUE(seen) << "no health report with samples for the sink in 20 s (" << reports.size() << " reports)\n"
                    << log.str();
  EXPECT_EQ(seen->graph(), "health_test");
  EXPECT_EQ(seen->pid(), static_cast<std::int32_t>(::getpid()));
  EXPECT_EQ(seen->process(), seen->host() + ":" + std::to_string(::getpid()));
  EXPECT_DOUBLE_EQ(seen->window_s(), 0.2);
  EXPECT_GT(seen->header().stamp().sec(), 0);
  ASSERT_EQ(seen->components().size(), 3u);
  EXPECT_EQ(seen->components()[0].id(), "src");
  EXPECT_EQ(seen->components()[0].plugin(), "test_source");
  EXPECT_EQ(seen->components()[0].samples_in(), 0u);   // a source takes no input
  EXPECT_GT(seen->components()[0].callbacks(), 0u);    // but its timer runs
  EXPECT_EQ(seen->components()[1].id(), "relay");
  EXPECT_GT(seen->components()[1].samples_in(), 0u);
  const auto& sink = seen->components()[2];
  EXPECT_EQ(sink.id(), "sink");
  EXPECT_GT(sink.samples_in(), 0u);
  EXPECT_EQ(sink.errors(), 0u);
  EXPECT_GE(sink.callback_p99_ms(), sink.callback_p50_ms());
  EXPECT_GE(sink.callback_max_ms(), sink.callback_p99_ms());
  // A component's own figures (Context::report_health) travel with its counters.
  ASSERT_EQ(sink.values().size(), 1u);
  EXPECT_EQ(sink.values()[0].key(), "last_seq");
  EXPECT_GE(sink.values()[0].value(), 0.0);
  EXPECT_TRUE(seen->components()[0].values().empty()) << "a component that reports nothing has no values";
}

TEST(Health, TopicEchoPrintsTheReport) {
  // The one schema-driven printer (libs/cdr) quotes strings with "..." in text and yaml.
  TempDir dir("health_cli");
  const std::string graph = dir.write("g.yaml", pipeline_graph(54, dir.file("seq"), 100000, 20) + "name: echo_cell\n");
  BackgroundProcess running(vacgrasp_exe() + " run " + graph + " --duration 60", dir.file("run.log"));
  const auto echo = run_process(vacgrasp_exe() + " topic echo /vacgrasp/health --count 1 --format yaml --wait 10"
                                " --domain 54 --loopback");
  EXPECT_EQ(echo.exit_code, 0) << echo.output;
  EXPECT_NE(echo.output.find("graph: \"echo_cell\""), std::string::npos) << echo.output;
  EXPECT_NE(echo.output.find("id: \"src\""), std::string::npos) << echo.output;
  EXPECT_NE(echo.output.find("id: \"relay\""), std::string::npos) << echo.output;
  EXPECT_NE(echo.output.find("plugin: \"test_sink\""), std::string::npos) << echo.output;
  EXPECT_NE(echo.output.find("callback_p99_ms: "), std::string::npos) << echo.output;
  const auto json = run_process(vacgrasp_exe() + " topic echo /vacgrasp/health --count 1 --format json --wait 10"
                                " --domain 54 --loopback");
  EXPECT_NE(json.output.find("\"graph\":\"echo_cell\""), std::string::npos) << json.output;
  running.signal(SIGINT);
  EXPECT_EQ(running.wait(20), 0) << running.output();
}

}  // namespace
