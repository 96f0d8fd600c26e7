// `vacgrasp topic delay` against a real DDS publisher (this test process, Fast
// DDS or Cyclone DDS, loopback) whose samples carry known stamps: source_stamp
// 30 s and stamp 10 s before the moment each is written, so the ages the verb
// prints are those offsets plus the delivery time (milliseconds). Domains 90-92.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <regex>
#include <thread>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include "test_support.hpp"

using namespace vacgrasp;
using namespace vacgrasp::testing;

namespace {

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

vg::Time to_time(std::int64_t ns) {
  vg::Time t;
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return t;
}

TransportConfig loopback(const std::string& middleware, int domain) {
  TransportConfig c;
  c.middleware = middleware;
  c.domain_id = domain;
  c.interfaces = {"127.0.0.1"};
  c.initial_peers = {"127.0.0.1"};
  c.participant_name = "topic-delay-test";
  return c;
}

// Writes samples of `make(i)` at 20 Hz until stopped.
class Publisher {
 public:
  Publisher(const TransportConfig& config, const std::string& topic, const std::string& type,
            std::function<std::vector<std::uint8_t>(std::uint64_t)> make)
      : transport_(make_transport(config)), writer_(transport_->create_writer(topic, type, QosSpec{})) {
    thread_ = std::thread([this, make] {
      for (std::uint64_t i = 0; !stop_.load(); ++i) {
        writer_->write(make(i));
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  ~Publisher() {
    stop_.store(true);
    thread_.join();
  }

 private:
  std::unique_ptr<Transport> transport_;
  std::unique_ptr<TransportWriter> writer_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

std::vector<std::uint8_t> grasp_command(std::uint64_t seq) {
  vg::GraspCommand m;
  const std::int64_t now = system_now_ns();
  m.header().stamp(to_time(now - 10'000'000'000));
  m.header().source_stamp(to_time(now - 30'000'000'000));
  m.header().seq(seq);
  m.header().frame_id("rcs");
  std::vector<std::uint8_t> out;
  serialize_message(m, out);
  return out;
}

// The last report's figures for `label` ("source_stamp age" or "stamp age"), in ms.
std::vector<double> last_figures(const std::string& output, const std::string& label) {
  const std::regex line(label + R"(: +median ([0-9.]+) ms  p90 ([0-9.]+) ms  p99 ([0-9.]+) ms  max ([0-9.]+) ms)");
  std::vector<double> figures;
  for (std::sregex_iterator it(output.begin(), output.end(), line), end; it != end; ++it) {
    figures = {std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stod((*it)[4])};
  }
  return figures;
}

void expect_known_ages(const std::string& middleware, int domain) {
  Publisher publisher(loopback(middleware, domain), "/vacgrasp/grasps", "vg::GraspCommand", grasp_command);
  const auto r = run_process(vacgrasp_exe() + " topic delay /vacgrasp/grasps --count 20 --window 10 --wait 10" +
                             " --loopback --domain " + std::to_string(domain) + " --middleware " + middleware);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto source = last_figures(r.output, "source_stamp age");
  const auto stamp = last_figures(r.output, "stamp age");
  ASSERT_EQ(source.size(), 4u) << r.output;
  ASSERT_EQ(stamp.size(), 4u) << r.output;
  // The offsets the publisher put in, plus a delivery of well under a second.
  for (double v : source) {
    EXPECT_GE(v, 30000.0) << r.output;
    EXPECT_LT(v, 31000.0) << r.output;
  }
  for (double v : stamp) {
    EXPECT_GE(v, 10000.0) << r.output;
    EXPECT_LT(v, 11000.0) << r.output;
  }
  // median <= p90 <= p99 <= max
  EXPECT_LE(source[0], source[1]);
  EXPECT_LE(source[1], source[2]);
  EXPECT_LE(source[2], source[3]);
  EXPECT_NE(r.output.find(" Hz  window: 10 samples"), std::string::npos) << r.output;
}

TEST(TopicDelay, ReportsTheAgesOfKnownStampsFromAFastDdsPublisher) { expect_known_ages("fastdds", 90); }

TEST(TopicDelay, ReportsTheAgesOfKnownStampsFromACycloneDdsPublisher) { expect_known_ages("cyclonedds", 91); }

TEST(TopicDelay, RefusesATypeWithoutHeaderNamingIt) {
  Publisher publisher(loopback("fastdds", 92), "/clock", "vg::Clock", [](std::uint64_t) {
    vg::Clock m;
    m.now(to_time(system_now_ns()));
    std::vector<std::uint8_t> out;
    serialize_message(m, out);
    return out;
  });
  const auto r = run_process(vacgrasp_exe() + " topic delay /clock --count 5 --wait 10 --loopback --domain 92");
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("topic '/clock' has type vg::Clock, which has no Header"), std::string::npos) << r.output;
}

}  // namespace
