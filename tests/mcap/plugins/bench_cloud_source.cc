// Bench plugin: publishes `frames` organised clouds of width x height points
// at rate_hz (0: as fast as the transport takes them), and writes how many it
// published to `count_file`, so the benchmark counts both sides.
#include <vacgrasp/component.hpp>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

namespace {
class BenchCloudSource : public vacgrasp::Component {
 public:
  explicit BenchCloudSource(vacgrasp::Context& ctx) : ctx_(ctx), out_(ctx.output<vg::PointCloud>("out")) {
    const auto& p = ctx.params();
    frames_ = static_cast<std::uint64_t>(p.get_int("frames", 300, vacgrasp::Bounds::at_least(1)));
    rate_hz_ = p.get_double("rate_hz", 30, vacgrasp::Bounds::non_negative());
    count_file_ = p.get_string("count_file", "");
    cloud_.width(static_cast<std::uint32_t>(p.get_int("width", 640, vacgrasp::Bounds::at_least(1))));
    cloud_.height(static_cast<std::uint32_t>(p.get_int("height", 480, vacgrasp::Bounds::at_least(1))));
    cloud_.header().frame_id("ccs");
    cloud_.xyz().resize(std::size_t(cloud_.width()) * cloud_.height() * 3);
    for (std::size_t i = 0; i < cloud_.xyz().size(); ++i) cloud_.xyz()[i] = 0.5f + 1e-4f * float(i % 1000);
  }
  void start() override {
    worker_ = std::thread([this] { run(); });
  }
  void stop() override {
    stop_ = true;
    if (worker_.joinable()) worker_.join();
  }
  ~BenchCloudSource() override { stop(); }

 private:
  void run() {
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (out_.matched_readers() == 0 && std::chrono::steady_clock::now() < until && !stop_)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto t0 = std::chrono::steady_clock::now();
    std::uint64_t sent = 0;
    for (; sent < frames_ && !stop_; ++sent) {
      if (rate_hz_ > 0) std::this_thread::sleep_until(t0 + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                            std::chrono::duration<double>(sent / rate_hz_)));
      cloud_.header().seq(sent);
      out_.publish(cloud_);
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (!count_file_.empty()) std::ofstream(count_file_) << sent << " " << s << "\n";
    ctx_.log().info("published " + std::to_string(sent) + " clouds in " + std::to_string(s) + " s");
  }
  vacgrasp::Context& ctx_;
  vacgrasp::Output<vg::PointCloud>& out_;
  vg::PointCloud cloud_;
  std::uint64_t frames_ = 0;
  double rate_hz_ = 30;
  std::string count_file_;
  std::thread worker_;
  std::atomic<bool> stop_{false};
};
}  // namespace

VACGRASP_PLUGIN(BenchCloudSource, "bench_cloud_source", "Benchmark source of large clouds")
