// Latency and loss of 640x480 PointCloud samples (3.7 MB CDR) through the
// runtime's Fast DDS transport, at 30 Hz, reliable keep_last 4:
//   same participant (components of one process) and two participants
//   (two processes on one host: shared memory + UDP loopback).
// Usage: transport_bench [samples=200] [domain=201] [--glibc-defaults]
#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/allocator.hpp>
#include <vacgrasp/runtime/transport.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

using namespace vacgrasp;
using Clock = std::chrono::steady_clock;

namespace {

std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void run_case(const char* name, Transport& pub_side, Transport& sub_side, int samples) {
  QosSpec qos;
  qos.depth = 4;
  std::mutex mutex;
  std::vector<double> latency_ms;
  auto reader = sub_side.create_reader("/bench/cloud", "vg::PointCloud", qos, [&](RawSample&& s) {
    vg::PointCloud m;
    deserialize_message(s.cdr, m);
    const std::int64_t sent = static_cast<std::int64_t>(m.header().stamp().sec()) * 1000000000 + m.header().stamp().nanosec();
    std::lock_guard<std::mutex> lock(mutex);
    latency_ms.push_back((now_ns() - sent) / 1e6);
  });
  auto writer = pub_side.create_writer("/bench/cloud", "vg::PointCloud", qos);
  while (writer->matched_readers() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  vg::PointCloud m;
  m.width(640);
  m.height(480);
  m.xyz(std::vector<float>(3 * 640 * 480, 0.5f));
  std::vector<std::uint8_t> buffer;
  auto next = Clock::now();
  for (int i = 0; i < samples; ++i) {
    const std::int64_t t = now_ns();
    m.header().seq(i);
    m.header().stamp().sec(static_cast<std::int32_t>(t / 1000000000));
    m.header().stamp().nanosec(static_cast<std::uint32_t>(t % 1000000000));
    serialize_message(m, buffer);
    writer->write(buffer);
    next += std::chrono::microseconds(33333);
    std::this_thread::sleep_until(next);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  std::lock_guard<std::mutex> lock(mutex);
  std::vector<double> l = latency_ms;
  std::sort(l.begin(), l.end());
  auto pct = [&](double p) { return l.empty() ? 0.0 : l[std::min(l.size() - 1, static_cast<std::size_t>(p * l.size()))]; };
  std::printf("%-28s sent %d received %zu  latency median %.2f ms  p99 %.2f ms  max %.2f ms  (%zu bytes/sample)\n", name,
              samples, l.size(), pct(0.5), pct(0.99), l.empty() ? 0.0 : l.back(), buffer.size());
}

}  // namespace

int main(int argc, char** argv) {
  // --glibc-defaults: measure without the runtime's allocator policy.
  const bool glibc_defaults = argc > 3 && std::string(argv[3]) == "--glibc-defaults";
  if (!glibc_defaults) tune_allocator_for_large_samples();
  const int samples = argc > 1 ? std::atoi(argv[1]) : 200;
  const int domain = argc > 2 ? std::atoi(argv[2]) : 201;
  TransportConfig config;
  config.domain_id = domain;
  config.interfaces = {"127.0.0.1"};
  config.initial_peers = {"127.0.0.1"};
  {
    auto one = make_transport(config);
    run_case("same participant", *one, *one, samples);
  }
  {
    auto a = make_transport(config);
    auto b = make_transport(config);
    run_case("two participants (SHM+UDP)", *a, *b, samples);
  }
  config.shared_memory = false;
  {
    auto a = make_transport(config);
    auto b = make_transport(config);
    run_case("two participants (UDP only)", *a, *b, samples);
  }
  return 0;
}
