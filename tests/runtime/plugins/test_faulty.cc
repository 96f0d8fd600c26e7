// Test plugin that misbehaves on request, for the runtime's failure handling:
// on the input sample whose header.seq reaches `after`, `fault` decides what
// happens (logged first: `fault hang on sample N`): `hang` blocks the callback for good (ignoring stop), `segv` writes
// through a null pointer, `abort` calls std::abort, `none` does nothing.
#include <vacgrasp/component.hpp>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

namespace {
class TestFaulty : public vacgrasp::Component {
 public:
  explicit TestFaulty(vacgrasp::Context& ctx)
      : ctx_(ctx),
        fault_(ctx.params().get_string("fault", "none", {"none", "hang", "segv", "abort"})),
        after_(static_cast<std::uint64_t>(ctx.params().get_int("after", 0, vacgrasp::Bounds::non_negative()))) {
    ctx.input<vg::PointCloud>("in", [this](const vg::PointCloud& m) {
      if (m.header().seq() < after_) return;
      if (fault_ != "none") ctx_.log().warn("fault " + fault_ + " on sample " + std::to_string(m.header().seq()));
      if (fault_ == "hang") {
        for (;;) std::this_thread::sleep_for(std::chrono::seconds(1));
      } else if (fault_ == "segv") {
        std::raise(SIGSEGV);  // what a write through a wild pointer ends in, without UB the compiler could drop
      } else if (fault_ == "abort") {
        std::abort();
      }
    });
  }

 private:
  vacgrasp::Context& ctx_;
  std::string fault_;
  std::uint64_t after_;
};
}  // namespace

VACGRASP_PLUGIN(TestFaulty, "test_faulty", "test: hangs, segfaults or aborts on a chosen input sample")
