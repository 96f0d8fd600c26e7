// End-to-end recording through Fast DDS: a source publishes 640x480 clouds,
// the recorder component writes them; both sides are counted.
//   vacgrasp_mcap_record_bench [--rate HZ] [--frames N] [--dir DIR] [--compression C] [--domain D]
// --rate 0 publishes as fast as the (reliable, keep_all) transport accepts.
#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>

#include <vacgrasp/mcap/reader.hpp>
#include <vacgrasp/runtime/runtime.hpp>

int main(int argc, char** argv) {
  double rate = 30;
  int frames = 1800;  // 60 s at 30 Hz
  int domain = 231;
  std::string dir = std::filesystem::temp_directory_path().string(), compression = "none";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--rate") rate = std::stod(v);
    else if (a == "--frames") frames = std::stoi(v);
    else if (a == "--dir") dir = v;
    else if (a == "--compression") compression = v;
    else if (a == "--domain") domain = std::stoi(v);
    else {
      std::cerr << "unknown option " << a << "\n";
      return 2;
    }
  }
  const std::string out = dir + "/vacgrasp_record_bench.mcap", count_file = dir + "/vacgrasp_record_bench.count";
  const std::string yaml =
      "dds: {domain_id: " + std::to_string(domain) + ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
      "plugin_path: [" VACGRASP_TEST_PLUGIN_DIR "]\n"
      "topics:\n"
      "  - {name: /camera/cloud, type: PointCloud, qos: {reliability: reliable, durability: volatile, history: keep_all}}\n"
      "components:\n"
      "  - {id: src, plugin: bench_cloud_source, params: {frames: " + std::to_string(frames) + ", rate_hz: " + std::to_string(rate) +
      ", count_file: " + count_file + "}, outputs: {out: /camera/cloud}}\n"
      "  - {id: rec, plugin: recorder, params: {output: " + out + ", compression: " + compression +
      ", stats_period_s: 10}, inputs: {topics: [/camera/cloud]}}\n";
  std::uint64_t recorded = 0, bytes = 0, first = 0, last = 0;
  try {
    vacgrasp::Runtime rt(vacgrasp::load_graph_text(yaml, "bench.yaml"), vacgrasp::RuntimeOptions{});
    rt.start();
    std::atomic<bool> interrupted{false};
    vacgrasp::RunLimits limits;
    limits.max_samples = static_cast<std::uint64_t>(frames);
    limits.duration_s = frames / (rate > 0 ? rate : 10.0) + 60;
    rt.run(limits, interrupted);
    rt.stop();
    vacgrasp::mcap::Reader reader(out);
    recorded = reader.statistics()->message_count;
    first = reader.statistics()->message_start_time;
    last = reader.statistics()->message_end_time;
    auto it = reader.messages();
    vacgrasp::mcap::Message m;
    while (it.next(m)) bytes += m.data.size();
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 1;
  }
  std::uint64_t sent = 0;
  double send_s = 0;
  std::ifstream(count_file) >> sent >> send_s;
  const double span_s = (last - first) / 1e9;
  std::cout << std::fixed << std::setprecision(1);
  std::cout << "record through Fast DDS (one process), 640x480 clouds, rate " << (rate > 0 ? std::to_string(rate) + " Hz" : "max")
            << ", compression " << compression << "\n";
  std::cout << "  published " << sent << ", recorded " << recorded << (sent == recorded ? " (no loss)" : " (LOSS)") << "\n";
  std::cout << "  recorded " << bytes / 1e6 << " MB over " << span_s << " s of receive time -> "
            << (span_s > 0 ? bytes / 1e6 / span_s : 0) << " MB/s sustained\n";
  std::filesystem::remove(out);
  std::filesystem::remove(count_file);
  return sent == recorded && sent == static_cast<std::uint64_t>(frames) ? 0 : 1;
}
