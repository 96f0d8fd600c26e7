// The graph's clock: the replay clock and its timer schedule as units, the
// `clock:` field of a graph, source timestamps through both DDS vendors, and
// timers of a running graph under `clock: replay` driven over a real /clock
// topic. DDS domains 40-43, loopback only.
#include <gtest/gtest.h>

#include <condition_variable>
#include <mutex>
#include <thread>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/clock.hpp>
#include <vacgrasp/runtime/runtime.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "graph_error.hpp"
#include "inbox.hpp"
#include "test_support.hpp"

using namespace vacgrasp;
using vacgrasp::testing::graph_error;

namespace {

using vacgrasp::testing::Inbox;

constexpr std::int64_t kMs = 1000000;
constexpr std::int64_t kT0 = 1700000000LL * 1000000000LL + 123456789;  // a recording's time, ns

// ---- ReplayClock -----------------------------------------------------------

TEST(ReplayClock, IsUnsetAndReadsZeroBeforeTheFirstSample) {
  ReplayClock clock;
  EXPECT_FALSE(clock.is_set());
  EXPECT_EQ(clock.now_ns(), 0);
}

TEST(ReplayClock, FollowsTheTimesItIsGivenAndNeverGoesBack) {
  ReplayClock clock;
  EXPECT_TRUE(clock.advance_to(kT0));
  EXPECT_TRUE(clock.is_set());
  EXPECT_EQ(clock.now_ns(), kT0);
  EXPECT_TRUE(clock.advance_to(kT0 + 5 * kMs));
  EXPECT_EQ(clock.now_ns(), kT0 + 5 * kMs);
  EXPECT_FALSE(clock.advance_to(kT0 + 1 * kMs)) << "an older time is ignored";
  EXPECT_FALSE(clock.advance_to(kT0 + 5 * kMs)) << "the same time is no move";
  EXPECT_EQ(clock.now_ns(), kT0 + 5 * kMs);
}

TEST(ReplayClock, WakesItsWatchersOnEveryMoveAndOnlyThen) {
  ReplayClock clock;
  int woken = 0;
  const int id = clock.watch([&] { ++woken; });
  clock.advance_to(kT0);
  clock.advance_to(kT0);           // no move
  clock.advance_to(kT0 - kMs);     // no move
  clock.advance_to(kT0 + kMs);
  EXPECT_EQ(woken, 2);
  clock.unwatch(id);
  clock.advance_to(kT0 + 2 * kMs);
  EXPECT_EQ(woken, 2) << "an unwatched callback is not called";
}

// ---- ReplayTimerSchedule ---------------------------------------------------

TEST(ReplayTimerSchedule, FiresAtTheFirstClockSampleThenOnAGridFromIt) {
  ReplayTimerSchedule s;
  s.period_ns = 100 * kMs;
  EXPECT_TRUE(s.due(kT0)) << "unset: the first clock time fires it";
  s.fired_at(kT0);
  EXPECT_FALSE(s.due(kT0)) << "replay time standing still fires nothing";
  EXPECT_FALSE(s.due(kT0 + 99 * kMs));
  EXPECT_TRUE(s.due(kT0 + 100 * kMs));
  s.fired_at(kT0 + 100 * kMs);
  EXPECT_EQ(*s.next_ns, kT0 + 200 * kMs);
}

TEST(ReplayTimerSchedule, AJumpOverSeveralPeriodsFiresOnceAndKeepsThePhase) {
  ReplayTimerSchedule s;
  s.period_ns = 100 * kMs;
  s.fired_at(kT0);
  // Jump from T0 to T0+350 ms: ticks at 100, 200, 300 were missed.
  ASSERT_TRUE(s.due(kT0 + 350 * kMs));
  s.fired_at(kT0 + 350 * kMs);
  EXPECT_FALSE(s.due(kT0 + 350 * kMs)) << "fired once, not once per missed period";
  EXPECT_EQ(*s.next_ns, kT0 + 400 * kMs) << "the next deadline stays on the grid T0 + k*period";
  // Landing exactly on a grid point: the next one is a whole period later.
  s.fired_at(kT0 + 400 * kMs);
  EXPECT_EQ(*s.next_ns, kT0 + 500 * kMs);
}

// ---- clock: in the graph ---------------------------------------------------

const char* kComponents = "components:\n  - {id: a, plugin: test_source}\n";

TEST(GraphClock, DefaultsToTheSystemClock) {
  const Graph g = load_graph_text(kComponents, "g.yaml");
  EXPECT_EQ(g.clock.source, ClockSource::system);
  EXPECT_EQ(g.clock.topic, "/clock");
}

TEST(GraphClock, ReplayShortAndLongForm) {
  const Graph a = load_graph_text(std::string("clock: replay\n") + kComponents, "g.yaml");
  EXPECT_EQ(a.clock.source, ClockSource::replay);
  EXPECT_EQ(a.clock.topic, "/clock");
  const Graph b = load_graph_text(std::string("clock: {source: replay, topic: /sim/clock}\n") + kComponents, "g.yaml");
  EXPECT_EQ(b.clock.source, ClockSource::replay);
  EXPECT_EQ(b.clock.topic, "/sim/clock");
}

TEST(GraphClock, BadValuesAreReportedWithTheirLocation) {
  EXPECT_EQ(graph_error(std::string("clock: wallclock\n") + kComponents),
            "g.yaml:1:8: clock: expected system or replay, got 'wallclock'");
  EXPECT_EQ(graph_error(std::string("clock: {source: replay, rate: 2}\n") + kComponents),
            "g.yaml:1:25: clock: unknown field 'rate' (known: source, topic)");
  EXPECT_EQ(graph_error(std::string("clock: {topic: /c}\n") + kComponents),
            "g.yaml:1:8: clock: missing 'source' (system or replay)");
  EXPECT_EQ(graph_error(std::string("clock: [replay]\n") + kComponents),
            "g.yaml:1:8: clock: expected system or replay (or {source: replay, topic: /clock})");
  const std::string wrong_type = graph_error(std::string("clock: replay\ntopics:\n  - {name: /clock, type: PointCloud}\n") +
                                             kComponents);
  EXPECT_EQ(wrong_type,
            "g.yaml:3:5: topic '/clock' is the graph's clock topic (clock: replay at g.yaml:1:8) and must be of type "
            "Clock, got vg::PointCloud");
}

// ---- source timestamps through the transports ------------------------------

TransportConfig loopback(const std::string& middleware, int domain) {
  TransportConfig c;
  c.middleware = middleware;
  c.domain_id = domain;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  return c;
}

bool wait_until(double timeout_s, const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return true;
}

void expect_write_at_carries_the_source_timestamp(const std::string& middleware, int domain) {
  auto writer_side = make_transport(loopback(middleware, domain));
  auto reader_side = make_transport(loopback(middleware, domain));
  QosSpec q;
  q.transient_local = true;  // the sample waits for the reader
  q.depth = 2;
  Inbox inbox;
  auto writer = writer_side->create_writer("/clocktest/stamped", "vg::Clock", q);
  auto reader = reader_side->create_reader("/clocktest/stamped", "vg::Clock", q, inbox.handler());
  ASSERT_TRUE(wait_until(10, [&] { return writer->matched_readers() > 0; })) << middleware;
  vg::Clock c;
  std::vector<std::uint8_t> cdr;
  serialize_message(c, cdr);
  writer->write_at(cdr, kT0);
  writer->write_at(cdr, kT0 + 7);
  ASSERT_TRUE(inbox.wait_for(2, 10)) << middleware;
  const auto got = inbox.samples();
  EXPECT_EQ(got[0].source_time_ns, kT0) << middleware;
  EXPECT_EQ(got[1].source_time_ns, kT0 + 7) << middleware;
}

TEST(TransportSourceTime, FastDdsWriteAtCarriesTheGivenSourceTimestamp) {
  expect_write_at_carries_the_source_timestamp("fastdds", 42);
}

TEST(TransportSourceTime, CycloneDdsWriteAtCarriesTheGivenSourceTimestamp) {
  expect_write_at_carries_the_source_timestamp("cyclonedds", 43);
}

// ---- timers of a running graph under clock: replay -------------------------

std::int64_t stamp_ns(const RawSample& s) {
  vg::PointCloud m;
  deserialize_message(s.cdr, m);
  return static_cast<std::int64_t>(m.header().stamp().sec()) * 1000000000 + m.header().stamp().nanosec();
}

TEST(ReplayTimers, FireWhenReplayTimeCrossesTheirDeadlinesAndNeverWhileItStandsStill) {
  const int domain = 40;
  const std::string yaml = vacgrasp::testing::dds_header(domain) +
                           "clock: replay\n"
                           "topics:\n"
                           "  - {name: /ticks, type: PointCloud, qos: {history: keep_all}}\n"
                           "  - {name: /clock, type: Clock, qos: {history: keep_all}}\n"
                           "components:\n"
                           "  - {id: ticker, plugin: test_ticker, params: {period_s: 0.1}, outputs: {out: /ticks}}\n";
  Runtime rt(load_graph_text(yaml, "replay_timers.yaml"), RuntimeOptions{});
  rt.start();
  auto probe = make_transport(loopback("fastdds", domain));
  QosSpec q;
  q.keep_all = true;
  Inbox ticks;
  auto reader = probe->create_reader("/ticks", "vg::PointCloud", q, ticks.handler());
  auto clock = probe->create_writer("/clock", "vg::Clock", q);
  ASSERT_TRUE(wait_until(10, [&] { return clock->matched_readers() > 0; }));
  // The ticker's writer must match our reader before it publishes anything.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(ticks.samples().empty()) << "no timer fires before the first clock sample";

  auto publish = [&](std::int64_t ns) {
    vg::Clock c;
    c.now(Context::to_time(ns));
    std::vector<std::uint8_t> cdr;
    serialize_message(c, cdr);
    clock->write(cdr);
  };
  // Settles: waits for `n` ticks, then a while longer to see that no more come.
  auto ticks_after = [&](std::size_t n) {
    ticks.wait_for(n, 10);
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    std::vector<std::int64_t> stamps;
    for (const auto& s : ticks.samples()) stamps.push_back(stamp_ns(s));
    return stamps;
  };
  publish(kT0);
  EXPECT_EQ(ticks_after(1), (std::vector<std::int64_t>{kT0})) << "first tick at the first clock time";
  publish(kT0 + 50 * kMs);
  EXPECT_EQ(ticks_after(1).size(), 1u) << "50 ms of a 100 ms period: no tick";
  publish(kT0 + 350 * kMs);
  EXPECT_EQ(ticks_after(2), (std::vector<std::int64_t>{kT0, kT0 + 350 * kMs}))
      << "a jump over three deadlines fires once, at the time it jumped to";
  publish(kT0 + 400 * kMs);
  EXPECT_EQ(ticks_after(3), (std::vector<std::int64_t>{kT0, kT0 + 350 * kMs, kT0 + 400 * kMs}))
      << "the next deadline stays on the grid T0 + k * 100 ms";
  publish(kT0 + 200 * kMs);
  EXPECT_EQ(ticks_after(3).size(), 3u) << "an older clock sample is ignored";
  rt.stop();
}

TEST(ReplayTimers, RunClockOverrideTurnsASystemGraphToReplay) {
  const int domain = 41;
  const std::string yaml = vacgrasp::testing::dds_header(domain) +
                           "components:\n"
                           "  - {id: ticker, plugin: test_ticker, params: {period_s: 0.01}, outputs: {out: /ticks}}\n";
  RuntimeOptions o;
  o.clock = ClockSource::replay;
  Runtime rt(load_graph_text(yaml, "override.yaml"), o);
  EXPECT_EQ(rt.graph().clock.source, ClockSource::replay);
  rt.start();
  auto probe = make_transport(loopback("fastdds", domain));
  Inbox ticks;
  auto reader = probe->create_reader("/ticks", "vg::PointCloud", QosSpec{}, ticks.handler());
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_TRUE(ticks.samples().empty()) << "a 10 ms timer under an unset replay clock stays silent";
  rt.stop();
}

}  // namespace
