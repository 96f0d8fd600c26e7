// Test plugin: on every tick of its timer (`period_s`), publishes a tiny cloud
// stamped with ctx.now() and numbered by header.seq, so a test sees when (in
// the graph's clock) each tick fired.
#include <vacgrasp/component.hpp>

namespace {
class TestTicker : public vacgrasp::Component {
 public:
  explicit TestTicker(vacgrasp::Context& ctx) : ctx_(ctx), out_(ctx.output<vg::PointCloud>("out")) {
    ctx.every(ctx.params().get_double("period_s", 0.1, vacgrasp::Bounds::positive()), [this] { tick(); });
  }

 private:
  void tick() {
    vg::PointCloud m;
    m.header().seq(sent_++);
    m.header().stamp(ctx_.now());
    out_.publish(m);
  }
  vacgrasp::Context& ctx_;
  vacgrasp::Output<vg::PointCloud>& out_;
  std::uint64_t sent_ = 0;
};
}  // namespace

VACGRASP_PLUGIN(TestTicker, "test_ticker", "test: publishes a stamped cloud on every timer tick")
