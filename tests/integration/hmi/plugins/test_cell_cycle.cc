// Test plugin: a stand-in for the cell controller (issue 10) so the HMI
// tests have a cycle to show. On every GraspCommand it publishes the
// transitions of one pick job on `status` (PLANNED, GRASPING, then DONE, or
// FAILED with CELL_CODE_NO_SEAL every `fail_every`-th job) with the
// picks_ok / picks_failed counters; every CellTrigger on `trigger` is
// answered with a WAIT_FRAME status carrying its request_id (RESET: IDLE,
// CELL_CODE_ABORTED), so a test sees what a button published.
#include <vacgrasp/component.hpp>

namespace {
class TestCellCycle : public vacgrasp::Component {
 public:
  explicit TestCellCycle(vacgrasp::Context& ctx)
      : ctx_(ctx), out_(ctx.output<vg::CellStatus>("status")),
        fail_every_(static_cast<std::uint32_t>(ctx.params().get_int("fail_every", 3, vacgrasp::Bounds{1, 1000}))) {
    ctx.input<vg::GraspCommand>("grasps", [this](const vg::GraspCommand& g) { job(g); });
    ctx.input<vg::CellTrigger>("trigger", [this](const vg::CellTrigger& t) {
      const bool reset = t.command() == vg::CELL_CMD_RESET;
      send(reset ? vg::CELL_IDLE : vg::CELL_WAIT_FRAME, reset ? vg::CELL_CODE_ABORTED : vg::CELL_CODE_OK,
           reset ? "reset by operator" : "triggered", t.request_id(), 0);
    });
  }

 private:
  void job(const vg::GraspCommand& g) {
    ++job_id_;
    const std::uint32_t object = g.grasps().empty() ? 0 : g.grasps()[0].object_id();
    send(vg::CELL_PLANNED, vg::CELL_CODE_OK, "", 0, object);
    send(vg::CELL_GRASPING, vg::CELL_CODE_OK, "", 0, object);
    if (job_id_ % fail_every_ == 0) {
      ++failed_;
      send(vg::CELL_FAILED, vg::CELL_CODE_NO_SEAL, "cup B did not seal within 0.5 s (0.12 bar)", 0, object);
    } else {
      ++ok_;
      send(vg::CELL_DONE, vg::CELL_CODE_OK, "placed", 0, object);
    }
  }
  void send(vg::CellState state, std::int32_t code, const std::string& text, std::uint32_t request, std::uint32_t object) {
    vg::CellStatus s;
    s.header().stamp(ctx_.now());
    s.header().seq(seq_++);
    s.state(state);
    s.job_id(job_id_);
    s.request_id(request);
    s.attempt(state == vg::CELL_PLANNED ? 0 : 1);
    s.object_id(object);
    s.code(code);
    s.text(text);
    s.picks_ok(ok_);
    s.picks_failed(failed_);
    out_.publish(s);
  }
  vacgrasp::Context& ctx_;
  vacgrasp::Output<vg::CellStatus>& out_;
  std::uint32_t fail_every_;
  std::uint32_t job_id_ = 0, ok_ = 0, failed_ = 0;
  std::uint64_t seq_ = 0;
};
}  // namespace

VACGRASP_PLUGIN(TestCellCycle, "test_cell_cycle", "test: a pick cycle per GraspCommand on CellStatus, answers CellTrigger")
