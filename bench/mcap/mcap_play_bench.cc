// Playback timing: how far from the recorded schedule the player releases
// messages. First the player core alone (release instant vs schedule), then
// through Fast DDS (player -> recorder: receive intervals vs recorded ones).
//   vacgrasp_mcap_play_bench [--messages N] [--period-ms P] [--dir DIR]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <vector>

#include <vacgrasp/recording/player.hpp>
#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/mcap/writer.hpp>
#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/runtime.hpp>

namespace {
void report(const std::string& what, std::vector<double> errors_ms) {
  std::sort(errors_ms.begin(), errors_ms.end());
  auto q = [&](double p) { return errors_ms[std::min(errors_ms.size() - 1, static_cast<std::size_t>(p * errors_ms.size()))]; };
  std::cout << std::fixed << std::setprecision(3) << "  " << what << ": n " << errors_ms.size() << ", median " << q(0.5)
            << " ms, p90 " << q(0.9) << " ms, p99 " << q(0.99) << " ms, max " << errors_ms.back() << " ms\n";
}
}  // namespace

int main(int argc, char** argv) {
  using namespace vacgrasp::mcap;
  int messages = 300;
  double period_ms = 33.333;
  std::string dir = std::filesystem::temp_directory_path().string();
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--messages") messages = std::stoi(v);
    else if (a == "--period-ms") period_ms = std::stod(v);
    else if (a == "--dir") dir = v;
  }
  const std::string in = dir + "/vacgrasp_play_bench_in.mcap", out = dir + "/vacgrasp_play_bench_out.mcap";
  {
    // 640x480 clouds, the real payload size.
    Writer w(in);
    const auto s = w.add_schema("vg::PointCloud", "omgidl", vacgrasp::message_schema_idl("vg::PointCloud"));
    const auto c = w.add_channel(s, "/camera/cloud", "cdr");
    vg::PointCloud cloud;
    cloud.width(640);
    cloud.height(480);
    cloud.xyz().resize(640 * 480 * 3, 0.5f);
    std::vector<std::uint8_t> bytes;
    for (int i = 0; i < messages; ++i) {
      cloud.header().seq(static_cast<std::uint64_t>(i));
      vacgrasp::serialize_message(cloud, bytes);
      const auto t = static_cast<std::uint64_t>(1e18 + i * period_ms * 1e6);
      w.write_message(c, i, t, t, bytes.data(), bytes.size());
    }
  }
  std::cout << "playback of " << messages << " 640x480 clouds recorded " << period_ms << " ms apart\n";
  {
    PlayerOptions o;
    o.files = {in};
    PlayerCore player(o);
    const PlayResult r = player.run([](const PlayedTopic&, const Message&) {}, [](double) { return true; }, [] { return false; });
    std::vector<double> e;
    for (auto ns : r.timing_error_ns) e.push_back(std::fabs(ns / 1e6));
    report("player core, release time - schedule", e);
  }
  const std::string yaml =
      "dds: {domain_id: 232, interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
      "topics:\n"
      "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, durability: volatile, history: keep_all}}\n"
      "components:\n"
      "  - {id: play, plugin: player, params: {file: " + in + "}}\n"
      "  - {id: rec, plugin: recorder, params: {output: " + out + ", stats_period_s: 0}, inputs: {topics: [/camera/cloud]}}\n";
  try {
    vacgrasp::Runtime rt(vacgrasp::load_graph_text(yaml, "bench.yaml"), vacgrasp::RuntimeOptions{});
    rt.start();
    std::atomic<bool> interrupted{false};
    vacgrasp::RunLimits limits;
    limits.duration_s = messages * period_ms / 1e3 + 30;
    rt.run(limits, interrupted);
    rt.stop();
    Reader reader(out);
    auto it = reader.messages();
    Message m;
    std::vector<std::uint64_t> times;
    while (it.next(m)) times.push_back(m.log_time_ns);
    std::cout << "  through Fast DDS: received " << times.size() << " of " << messages << "\n";
    std::vector<double> interval, offset;
    for (std::size_t i = 1; i < times.size(); ++i) interval.push_back(std::fabs((times[i] - times[i - 1]) / 1e6 - period_ms));
    // Schedule error with the constant transport latency removed: receive
    // time minus recorded time, minus the median of that difference.
    for (std::size_t i = 0; i < times.size(); ++i) offset.push_back((times[i] - times[0]) / 1e6 - i * period_ms);
    std::vector<double> sorted = offset;
    std::sort(sorted.begin(), sorted.end());
    const double median_offset = sorted[sorted.size() / 2];
    for (auto& o : offset) o = std::fabs(o - median_offset);
    report("through Fast DDS, |receive interval - recorded interval|", interval);
    report("through Fast DDS, |receive time - schedule - median latency|", offset);
  } catch (const std::exception& ex) {
    std::cerr << ex.what() << "\n";
    return 1;
  }
  std::filesystem::remove(in);
  std::filesystem::remove(out);
  return 0;
}
