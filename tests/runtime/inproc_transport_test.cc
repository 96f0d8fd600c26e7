// `middleware: inproc`: the in-process transport behind the seam, a graph run
// on it, and the CLI's answers for it. No network, no DDS domain.
#include <gtest/gtest.h>

#include <vacgrasp/runtime/graph.hpp>
#include <vacgrasp/runtime/runtime.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include <atomic>
#include <map>
#include <mutex>
#include <thread>

#include "test_support.hpp"

using vacgrasp::QosSpec;
using vacgrasp::RawSample;
using vacgrasp::Transport;
using vacgrasp::TransportConfig;
using namespace vacgrasp::testing;

namespace {

std::unique_ptr<Transport> inproc() {
  TransportConfig c;
  c.middleware = "inproc";
  return vacgrasp::make_transport(c);
}

QosSpec transient(int depth) {
  QosSpec q;
  q.transient_local = true;
  q.depth = depth;
  return q;
}

std::vector<std::uint8_t> bytes(std::uint8_t tag, std::size_t size = 7) {
  std::vector<std::uint8_t> b(size);
  for (std::size_t i = 0; i < size; ++i) b[i] = static_cast<std::uint8_t>(tag + i);
  return b;
}

// What a reader got, filled on whatever thread writes.
struct Received {
  std::mutex mutex;
  std::vector<RawSample> samples;
  vacgrasp::SampleHandler handler() {
    return [this](RawSample&& s) {
      std::lock_guard<std::mutex> lock(mutex);
      samples.push_back(std::move(s));
    };
  }
  std::vector<std::uint8_t> tags() {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<std::uint8_t> out;
    for (const auto& s : samples) out.push_back(s.cdr.at(0));
    return out;
  }
};

TEST(InprocTransport, SampleArrivesByteIdenticalWithTopicTypeAndTimes) {
  auto t = inproc();
  Received got;
  auto reader = t->create_reader("/a", "vg::PointCloud", QosSpec{}, got.handler());
  auto writer = t->create_writer("/a", "vg::PointCloud", QosSpec{});
  const auto odd = bytes(3, 13);  // not a multiple of 4: the length must survive exactly
  writer->write(odd);
  ASSERT_EQ(got.samples.size(), 1u);  // delivered synchronously, on the writing thread
  const RawSample& s = got.samples[0];
  EXPECT_EQ(s.cdr, odd);
  EXPECT_EQ(s.topic, "/a");
  EXPECT_EQ(s.type_name, "vg::PointCloud");
  EXPECT_GT(s.source_time_ns, 1600000000LL * 1000000000LL);  // system clock, after 2020
  EXPECT_GE(s.receive_time_ns, s.source_time_ns);
}

TEST(InprocTransport, EveryMatchedReaderGetsEverySampleAndTheCountsFollow) {
  auto t = inproc();
  auto writer = t->create_writer("/a", "vg::PointCloud", QosSpec{});
  EXPECT_EQ(writer->matched_readers(), 0);
  writer->write(bytes(0));  // nobody listens: dropped
  Received one, two;
  auto r1 = t->create_reader("/a", "vg::PointCloud", QosSpec{}, one.handler());
  auto r2 = t->create_reader("/a", "vg::PointCloud", QosSpec{}, two.handler());
  EXPECT_EQ(writer->matched_readers(), 2);
  EXPECT_EQ(r1->matched_writers(), 1);
  writer->write(bytes(1));
  writer->write(bytes(2));
  r2.reset();
  EXPECT_EQ(writer->matched_readers(), 1);
  writer->write(bytes(3));
  EXPECT_EQ(one.tags(), (std::vector<std::uint8_t>{1, 2, 3}));
  EXPECT_EQ(two.tags(), (std::vector<std::uint8_t>{1, 2}));
  auto second_writer = t->create_writer("/a", "vg::PointCloud", QosSpec{});
  EXPECT_EQ(r1->matched_writers(), 2);
  writer.reset();
  EXPECT_EQ(r1->matched_writers(), 1);
}

TEST(InprocTransport, ReadersOfAnotherTopicGetNothing) {
  auto t = inproc();
  Received other;
  auto reader = t->create_reader("/b", "vg::PointCloud", QosSpec{}, other.handler());
  auto writer = t->create_writer("/a", "vg::PointCloud", QosSpec{});
  writer->write(bytes(1));
  EXPECT_TRUE(other.tags().empty());
  EXPECT_EQ(writer->matched_readers(), 0);
}

TEST(InprocTransport, AnEndpointOfAnotherTypeOnATopicIsRefusedNamingBothTypes) {
  auto t = inproc();
  auto writer = t->create_writer("/grasps", "vg::GraspCommand", QosSpec{});
  try {
    auto reader = t->create_reader("/grasps", "vg::PointCloud", QosSpec{}, [](RawSample&&) {});
    FAIL() << "a reader of another type was created";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("vg::PointCloud"), std::string::npos) << what;
    EXPECT_NE(what.find("vg::GraspCommand"), std::string::npos) << what;
    EXPECT_NE(what.find("'/grasps'"), std::string::npos) << what;
  }
  Received got;
  auto reader = t->create_reader("/status", "vg::VacuumStatus", QosSpec{}, got.handler());
  EXPECT_THROW(t->create_writer("/status", "vg::PointCloud", QosSpec{}), std::runtime_error);
  EXPECT_EQ(writer->matched_readers(), 0);  // the refused reader left nothing behind
}

TEST(InprocTransport, TransientLocalKeepsTheLastDepthSamplesPerWriterForLateReaders) {
  auto t = inproc();
  auto w1 = t->create_writer("/cmd", "vg::GraspCommand", transient(3));
  for (std::uint8_t i = 0; i < 5; ++i) w1->write(bytes(i));
  Received late;
  auto reader = t->create_reader("/cmd", "vg::GraspCommand", transient(10), late.handler());
  EXPECT_EQ(late.tags(), (std::vector<std::uint8_t>{2, 3, 4}));  // the last 3, oldest first
  w1->write(bytes(5));  // live after the history
  EXPECT_EQ(late.tags(), (std::vector<std::uint8_t>{2, 3, 4, 5}));

  // The reader's own depth bounds what it gets; a second writer keeps its own history.
  auto w2 = t->create_writer("/cmd", "vg::GraspCommand", transient(3));
  w2->write(bytes(20));
  Received shallow;
  auto shallow_reader = t->create_reader("/cmd", "vg::GraspCommand", transient(1), shallow.handler());
  EXPECT_EQ(shallow.tags(), (std::vector<std::uint8_t>{5, 20}));

  // A volatile reader gets no history; a destroyed writer's history is gone.
  Received fresh;
  auto volatile_reader = t->create_reader("/cmd", "vg::GraspCommand", QosSpec{}, fresh.handler());
  EXPECT_TRUE(fresh.tags().empty());
  w1.reset();
  Received after;
  auto after_reader = t->create_reader("/cmd", "vg::GraspCommand", transient(10), after.handler());
  EXPECT_EQ(after.tags(), (std::vector<std::uint8_t>{20}));
}

TEST(InprocTransport, QosMatchesAsInDdsRequestedAgainstOffered) {
  auto t = inproc();
  QosSpec best_effort;
  best_effort.reliable = false;
  auto be_writer = t->create_writer("/a", "vg::PointCloud", best_effort);
  Received reliable_got, be_got;
  auto reliable_reader = t->create_reader("/a", "vg::PointCloud", QosSpec{}, reliable_got.handler());
  auto be_reader = t->create_reader("/a", "vg::PointCloud", best_effort, be_got.handler());
  EXPECT_EQ(be_writer->matched_readers(), 1);  // the reliable reader asks for more than offered
  EXPECT_EQ(reliable_reader->matched_writers(), 0);
  be_writer->write(bytes(1));
  EXPECT_TRUE(reliable_got.tags().empty());
  EXPECT_EQ(be_got.tags(), (std::vector<std::uint8_t>{1}));

  auto volatile_writer = t->create_writer("/b", "vg::PointCloud", QosSpec{});
  Received tl_got;
  auto tl_reader = t->create_reader("/b", "vg::PointCloud", transient(1), tl_got.handler());
  EXPECT_EQ(volatile_writer->matched_readers(), 0);
  volatile_writer->write(bytes(2));
  EXPECT_TRUE(tl_got.tags().empty());
}

TEST(InprocTransport, DiscoveredTopicsCountWritersAndReadersWithTheirType) {
  auto t = inproc();
  EXPECT_TRUE(t->discovered_topics().empty());
  auto w = t->create_writer("/z", "vg::PointCloud", QosSpec{});
  auto r1 = t->create_reader("/z", "vg::PointCloud", QosSpec{}, [](RawSample&&) {});
  auto r2 = t->create_reader("/z", "vg::PointCloud", QosSpec{}, [](RawSample&&) {});
  auto s = t->create_reader("/a", "vg::VacuumStatus", QosSpec{}, [](RawSample&&) {});
  auto topics = t->discovered_topics();
  ASSERT_EQ(topics.size(), 2u);
  EXPECT_EQ(topics[0].name, "/a");  // sorted by name
  EXPECT_EQ(topics[0].type_name, "vg::VacuumStatus");
  EXPECT_EQ(topics[0].writers, 0);
  EXPECT_EQ(topics[0].readers, 1);
  EXPECT_EQ(topics[1].name, "/z");
  EXPECT_EQ(topics[1].type_name, "vg::PointCloud");
  EXPECT_EQ(topics[1].writers, 1);
  EXPECT_EQ(topics[1].readers, 2);
  s.reset();
  topics = t->discovered_topics();
  ASSERT_EQ(topics.size(), 1u);
  EXPECT_EQ(topics[0].name, "/z");
}

TEST(InprocTransport, TwoTransportsAreTwoSeparateBuses) {
  auto a = inproc();
  auto b = inproc();
  Received got;
  auto reader = b->create_reader("/a", "vg::PointCloud", QosSpec{}, got.handler());
  auto writer = a->create_writer("/a", "vg::PointCloud", QosSpec{});
  writer->write(bytes(1));
  EXPECT_TRUE(got.tags().empty());
  EXPECT_EQ(writer->matched_readers(), 0);
}

TEST(InprocTransport, AHandlerMayWriteAndCreateEndpointsWithoutDeadlock) {
  auto t = inproc();
  auto relayed_writer = t->create_writer("/relayed", "vg::PointCloud", QosSpec{});
  std::vector<std::unique_ptr<vacgrasp::TransportReader>> made_in_handler;
  auto relay = t->create_reader("/raw", "vg::PointCloud", QosSpec{}, [&](RawSample&& s) {
    relayed_writer->write(s.cdr);
    made_in_handler.push_back(t->create_reader("/other", "vg::PointCloud", QosSpec{}, [](RawSample&&) {}));
  });
  Received got;
  auto sink = t->create_reader("/relayed", "vg::PointCloud", QosSpec{}, got.handler());
  auto raw_writer = t->create_writer("/raw", "vg::PointCloud", QosSpec{});
  raw_writer->write(bytes(7));
  EXPECT_EQ(got.tags(), (std::vector<std::uint8_t>{7}));
  EXPECT_EQ(made_in_handler.size(), 1u);
}

TEST(InprocTransport, ConcurrentWritersDeliverEverySampleOnceInEachWritersOrder) {
  auto t = inproc();
  constexpr int kThreads = 4;
  constexpr int kPerThread = 2000;
  std::mutex mutex;
  std::map<int, std::vector<int>> by_writer;  // writer index -> sequence numbers in arrival order
  auto reader = t->create_reader("/a", "vg::PointCloud", QosSpec{}, [&](RawSample&& s) {
    std::lock_guard<std::mutex> lock(mutex);
    by_writer[s.cdr[0]].push_back(s.cdr[1] | (s.cdr[2] << 8));
  });
  std::vector<std::thread> threads;
  for (int w = 0; w < kThreads; ++w) {
    threads.emplace_back([&t, w] {
      auto writer = t->create_writer("/a", "vg::PointCloud", QosSpec{});
      for (int i = 0; i < kPerThread; ++i) {
        writer->write({static_cast<std::uint8_t>(w), static_cast<std::uint8_t>(i & 0xff),
                       static_cast<std::uint8_t>(i >> 8)});
      }
    });
  }
  for (auto& th : threads) th.join();
  ASSERT_EQ(by_writer.size(), static_cast<std::size_t>(kThreads));
  for (const auto& [w, seqs] : by_writer) {
    ASSERT_EQ(seqs.size(), static_cast<std::size_t>(kPerThread)) << "writer " << w;
    for (int i = 0; i < kPerThread; ++i) ASSERT_EQ(seqs[i], i) << "writer " << w;
  }
}

TEST(InprocTransport, NoCallbackRunsAfterAReaderWasDestroyedWhileAnotherThreadWrites) {
  auto t = inproc();
  auto writer = t->create_writer("/a", "vg::PointCloud", QosSpec{});
  std::atomic<bool> done{false};
  std::thread writing([&] {
    while (!done.load()) writer->write(bytes(1));
  });
  // One per reader; all outlive the writing thread, so a late call is counted instead of crashing.
  struct Round {
    std::atomic<bool> destroyed{false};
    std::atomic<int> calls{0};
    std::atomic<int> calls_after_destruction{0};
  };
  std::vector<std::unique_ptr<Round>> rounds;
  for (int i = 0; i < 3000; ++i) {
    rounds.push_back(std::make_unique<Round>());
    Round* round = rounds.back().get();
    auto reader = t->create_reader("/a", "vg::PointCloud", QosSpec{}, [round](RawSample&&) {
      if (round->destroyed.load()) round->calls_after_destruction++;
      round->calls++;
      std::this_thread::yield();  // widens the window in which the destructor races a call
    });
    while (round->calls.load() == 0) std::this_thread::yield();  // destroyed while being called
    reader.reset();
    round->destroyed = true;
  }
  done = true;
  writing.join();
  int late = 0;
  for (const auto& r : rounds) late += r->calls_after_destruction.load();
  EXPECT_EQ(late, 0);
}

// The runtime on `middleware: inproc`: the whole pipeline in one process.
std::string inproc_pipeline(const std::string& seq_file, int count) {
  std::string g = pipeline_graph(0, seq_file, count, 200);
  const std::string dds = "dds: {domain_id: 0,";
  g.replace(g.find(dds), dds.size(), "dds: {middleware: inproc, domain_id: 0,");
  return g;
}

TEST(InprocGraph, SourceRelaySinkPipelineDeliversEverySampleInOrder) {
  TempDir dir("inproc_pipeline");
  const std::string seq = dir.file("seq");
  const vacgrasp::Graph graph = vacgrasp::load_graph_text(inproc_pipeline(seq, 50), "g.yaml");
  ASSERT_EQ(graph.transport.middleware, "inproc");
  std::ostringstream log;
  vacgrasp::RuntimeOptions options;
  options.log = &log;
  {
    vacgrasp::Runtime rt(graph, options);
    rt.start();
    std::atomic<bool> interrupted{false};
    vacgrasp::RunLimits limits;
    limits.max_samples = 50;
    limits.duration_s = 60;
    const std::string why = rt.run(limits, interrupted);
    EXPECT_NE(why.find("received 50 samples"), std::string::npos) << why << "\n" << log.str();
    const auto stats = rt.stats();
    rt.stop();
    for (const auto& s : stats) EXPECT_EQ(s.dropped, 0u) << s.id;
  }
  std::vector<std::string> expected;
  for (int i = 0; i < 50; ++i) expected.push_back(std::to_string(i));
  EXPECT_EQ(read_lines(seq), expected) << log.str();
}

TEST(InprocGraph, GraphFileAcceptsInprocAndRefusesSecurityWithIt) {
  EXPECT_EQ(vacgrasp::load_graph_text("dds: {middleware: inproc}\ncomponents: [{id: a, plugin: test_source}]\n", "g.yaml").transport.middleware,
            "inproc");
  try {
    vacgrasp::load_graph_text("dds: {middleware: mqtt}\ncomponents: [{id: a, plugin: test_source}]\n", "g.yaml");
    FAIL() << "an unknown middleware was accepted";
  } catch (const vacgrasp::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("inproc"), std::string::npos) << e.what();  // listed as a choice
  }
  TransportConfig secure;
  secure.middleware = "inproc";
  secure.security = vacgrasp::SecurityConfig{};
  EXPECT_THROW(vacgrasp::make_transport(secure), std::runtime_error);
}

TEST(InprocCli, RunTakesMiddlewareInprocAndTheOtherProcessToolsRefuseIt) {
  TempDir dir("inproc_cli");
  const std::string graph = dir.write("g.yaml", pipeline_graph(0, dir.file("seq"), 3, 100));
  const auto run = run_process(vacgrasp_exe() + " run " + graph + " --middleware inproc --max-samples 3 --duration 60");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("received 3 samples"), std::string::npos) << run.output;
  EXPECT_EQ(read_lines(dir.file("seq")), (std::vector<std::string>{"0", "1", "2"})) << run.output;

  const auto only = run_process(vacgrasp_exe() + " run " + graph + " --middleware inproc --only src --duration 1");
  EXPECT_EQ(only.exit_code, 2) << only.output;
  EXPECT_NE(only.output.find("--only with middleware inproc"), std::string::npos) << only.output;

  const auto topic = run_process(vacgrasp_exe() + " topic list --wait 0 --middleware inproc");
  EXPECT_EQ(topic.exit_code, 2) << topic.output;
  EXPECT_NE(topic.output.find("cannot see an inproc graph"), std::string::npos) << topic.output;

  const auto record = run_process(vacgrasp_exe() + " record /raw -o " + dir.file("x.mcap") +
                                  " --middleware inproc --duration 1");
  EXPECT_EQ(record.exit_code, 2) << record.output;
  EXPECT_NE(record.output.find("add a recorder component to the graph itself"), std::string::npos) << record.output;
  const auto play = run_process(vacgrasp_exe() + " play " + dir.file("x.mcap") + " --middleware inproc");
  EXPECT_EQ(play.exit_code, 2) << play.output;
  EXPECT_NE(play.output.find("add a player component to the graph itself"), std::string::npos) << play.output;
}

}  // namespace
