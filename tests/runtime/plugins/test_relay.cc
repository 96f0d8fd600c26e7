// Test plugin: forwards clouds; throws on every `throw_every`-th sequence
// number; appends its lifecycle events to `lifecycle_log` when given.
#include <vacgrasp/component.hpp>

#include <fstream>
#include <stdexcept>

namespace {
class TestRelay : public vacgrasp::Component {
 public:
  explicit TestRelay(vacgrasp::Context& ctx)
      : out_(ctx.output<vg::PointCloud>("out")),
        throw_every_(static_cast<std::uint64_t>(ctx.params().get_int("throw_every", 0, vacgrasp::Bounds::non_negative()))),
        log_path_(ctx.params().get_string("lifecycle_log", "")) {
    if (ctx.params().get_bool("fail_in_constructor", false)) {
      throw std::runtime_error("asked to fail in the constructor");
    }
    ctx.input<vg::PointCloud>("in", [this](const vg::PointCloud& m) {
      event("message");
      if (throw_every_ > 0 && m.header().seq() % throw_every_ == 0) {
        throw std::runtime_error("relay refuses seq " + std::to_string(m.header().seq()));
      }
      out_.publish(m);
    });
    event("construct");
  }
  ~TestRelay() override { event("destroy"); }
  void start() override { event("start"); }
  void stop() override { event("stop"); }

 private:
  void event(const std::string& what) {
    if (log_path_.empty()) return;
    if (what == "message" && logged_message_) return;
    logged_message_ = logged_message_ || what == "message";
    std::ofstream(log_path_, std::ios::app) << what << "\n";
  }
  vacgrasp::Output<vg::PointCloud>& out_;
  std::uint64_t throw_every_;
  std::string log_path_;
  bool logged_message_ = false;
};
}  // namespace

VACGRASP_PLUGIN(TestRelay, "test_relay", "test: forwards clouds, throws on request")
