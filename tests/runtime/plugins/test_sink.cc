// Test plugin: writes the sequence number of every cloud it gets to `output_file`.
#include <vacgrasp/component.hpp>

#include <fstream>

namespace {
class TestSink : public vacgrasp::Component {
 public:
  explicit TestSink(vacgrasp::Context& ctx) : out_(ctx.params().require_string("output_file"), std::ios::app) {
    ctx.input<vg::PointCloud>("in", [this](const vg::PointCloud& m) { out_ << m.header().seq() << std::endl; });
  }

 private:
  std::ofstream out_;
};
}  // namespace

VACGRASP_PLUGIN(TestSink, "test_sink", "test: logs the sequence numbers it receives")
