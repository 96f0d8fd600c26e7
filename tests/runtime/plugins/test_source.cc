// Test plugin: publishes `count` tiny clouds whose header.seq counts from 0.
#include <vacgrasp/component.hpp>

#include <chrono>
#include <thread>

namespace {
class TestSource : public vacgrasp::Component {
 public:
  explicit TestSource(vacgrasp::Context& ctx)
      : out_(ctx.output<vg::PointCloud>("out")),
        count_(static_cast<std::uint64_t>(ctx.params().get_int("count", 10, vacgrasp::Bounds::at_least(1)))),
        wait_s_(ctx.params().get_double("wait_for_readers_s", 5.0, vacgrasp::Bounds::non_negative())) {
    ctx.every(1.0 / ctx.params().get_double("rate_hz", 50.0, vacgrasp::Bounds::positive()), [this] { tick(); });
  }

 private:
  void tick() {
    if (sent_ >= count_) return;
    if (sent_ == 0) {
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_s_);
      while (out_.matched_readers() == 0 && std::chrono::steady_clock::now() < until) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
      }
      // Matching is reported before the reader is fully ready to receive; give it a moment.
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    vg::PointCloud m;
    m.header().seq(sent_++);
    m.width(1);
    m.height(1);
    m.xyz({0.1f, 0.2f, 0.5f});
    out_.publish(m);
  }
  vacgrasp::Output<vg::PointCloud>& out_;
  std::uint64_t count_;
  double wait_s_;
  std::uint64_t sent_ = 0;
};
}  // namespace

VACGRASP_PLUGIN(TestSource, "test_source", "test: publishes numbered clouds")
