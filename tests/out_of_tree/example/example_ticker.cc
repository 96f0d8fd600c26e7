// An out-of-tree component: publishes a one-point cloud per tick, with the
// point at `height_m`.
#include <vacgrasp/component.hpp>

class ExampleTicker : public vacgrasp::Component {
 public:
  explicit ExampleTicker(vacgrasp::Context& ctx)
      : out_(ctx.output<vg::PointCloud>("cloud")),
        height_m_(ctx.params().get_double("height_m", 0.5, vacgrasp::Bounds::positive())) {
    ctx.every(0.1, [this] {
      vg::PointCloud m;
      m.header().seq(seq_++);
      m.width(1);
      m.height(1);
      m.xyz({0.0f, 0.0f, static_cast<float>(height_m_)});
      out_.publish(m);
    });
  }

 private:
  vacgrasp::Output<vg::PointCloud>& out_;
  double height_m_;
  std::uint64_t seq_ = 0;
};

VACGRASP_PLUGIN(ExampleTicker, "example_ticker", "out-of-tree example: one point per tick")
