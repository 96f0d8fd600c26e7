// hmi_web: the operator's page of a cell, served over HTTP (libs/hmi): the
// live camera frame with each object's outline, id and cup marks, the ranked
// grasps, the cup pressures over the last minute, the cycle and its outcomes,
// and the health of every process. Pushed as server-sent events; read-only
// unless `controls: true`.
//
// Input ports:
//   cloud   (vg::PointCloud)     the camera frame drawn (colour when it has rgb, else depth)
//   objects (vg::ObjectEstimate) outlines, ids, unsure marks
//   grasps  (vg::GraspCommand)   the ranked grasps and their cups
//   gripper (vg::VacuumStatus)   pressure trace, seal and part lamps, fault text
//   cell    (vg::CellStatus)     cycle state, outcomes, counts
//   health  (vg::ProcessHealth)  per-component figures and drops (/vacgrasp/health)
// Output ports:
//   trigger (vg::CellTrigger)    what the Trigger and Reset buttons publish; bind it when controls: true
// Parameters:
//   address         IPv4 address to listen on (default 127.0.0.1: this host only)
//   port            TCP port (default 8080)
//   controls        offer Trigger and Reset (default false: every POST is refused with 403)
//   image_rate_hz   at most this many frames a second are rendered for the page (default 10)
//   cup_radius_m    radius of the drawn cups (default 0.008, the paper gripper's)
//   stats_window_s  window of the p50/p99 timings (default 60)
//   max_clients     pages connected at once (default 8)
#include <vacgrasp/component.hpp>
#include <vacgrasp/hmi/cell_view.hpp>
#include <vacgrasp/hmi/web_server.hpp>

#include <deque>
#include <memory>
#include <mutex>

namespace {

using vacgrasp::Bounds;
namespace hmi = vacgrasp::hmi;

class HmiWeb : public vacgrasp::Component {
 public:
  explicit HmiWeb(vacgrasp::Context& ctx) : ctx_(ctx), trigger_(ctx.output<vg::CellTrigger>("trigger")) {
    const auto& p = ctx.params();
    hmi::WebServerOptions o;
    o.host = p.get_string("address", "127.0.0.1");
    o.port = static_cast<int>(p.get_int("port", 8080, Bounds{1, 65535}));
    o.controls = p.get_bool("controls", false);
    o.max_clients = static_cast<std::size_t>(p.get_int("max_clients", 8, Bounds{1, 256}));
    image_period_ns_ = static_cast<std::int64_t>(1e9 / p.get_double("image_rate_hz", 10, Bounds{0.0, 1000.0, true, false}));
    hmi::ViewOptions v;
    v.cup_radius_m = p.get_double("cup_radius_m", 0.008, Bounds::positive());
    v.stats_window_s = p.get_double("stats_window_s", 60, Bounds{1, 3600});
    view_ = hmi::CellView(v);
    if (o.controls && ctx.bound_topics("trigger").empty()) {
      p.fail("controls", "controls: true needs the trigger output bound: `outputs: {trigger: /cell/trigger}`");
    }
    try {
      server_ = std::make_unique<hmi::WebServer>(o, [this](const std::string& command) {
        std::lock_guard<std::mutex> lock(commands_mutex_);
        commands_.push_back(command);
      });
    } catch (const std::exception& e) {
      p.fail("port", e.what());
    }
    // The graph's name and whether the buttons show: the page's first event.
    hello_ = {{"graph", graph_name(ctx.graph_yaml())}, {"controls", o.controls}};

    ctx.input<vg::PointCloud>("cloud", [this](const vg::PointCloud& c) {
      const std::int64_t now = ctx_.now_ns();
      view_.count("cloud", now);
      if (now - last_image_ns_ < image_period_ns_) return;  // the page gets at most image_rate_hz frames
      last_image_ns_ = now;
      hmi::FrameImage image;
      auto event = view_.on_cloud(c, now, image);
      if (!image.rgb.empty()) server_->set_frame(hmi::encode_bmp(image));
      push(event);
    });
    ctx.input<vg::ObjectEstimate>("objects", [this](const vg::ObjectEstimate& m) { push(view_.on_objects(m, ctx_.now_ns())); });
    ctx.input<vg::GraspCommand>("grasps", [this](const vg::GraspCommand& m) { push(view_.on_grasps(m, ctx_.now_ns())); });
    ctx.input<vg::VacuumStatus>("gripper", [this](const vg::VacuumStatus& m) { push(view_.on_vacuum(m, ctx_.now_ns())); });
    ctx.input<vg::CellStatus>("cell", [this](const vg::CellStatus& m) { push(view_.on_cell(m, ctx_.now_ns())); });
    ctx.input<vg::ProcessHealth>("health", [this](const vg::ProcessHealth& m) { push(view_.on_health(m, ctx_.now_ns())); });
    // Health ages (rates fall, silent processes go) even when no report comes;
    // button presses are published from here, on the component's thread.
    ctx.every(1.0, [this] { push(view_.health(ctx_.now_ns())); });
    ctx.every(0.05, [this] { publish_commands(); });
  }

  void start() override {
    server_->hub().publish("hello", hello_.dump());
    server_->start();
    ctx_.log().info("operator page at " + server_->url());
  }
  void stop() override { server_->stop(); }

 private:
  static std::string graph_name(const std::string& yaml) {
    // The `name:` line of the graph, without a YAML parser in the plugin.
    const auto at = yaml.find("\nname:");
    const std::size_t start = yaml.rfind("name:", 0) == 0 ? 5 : (at == std::string::npos ? std::string::npos : at + 6);
    if (start == std::string::npos) return {};
    std::string s = yaml.substr(start, yaml.find('\n', start) - start);
    s = s.substr(0, s.find('#'));
    const auto b = s.find_first_not_of(" \t\"'"), e = s.find_last_not_of(" \t\"'\r");
    return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
  }

  void push(const hmi::CellView::Event& e) { server_->hub().publish(e.first, e.second.dump()); }
  void push(const std::vector<hmi::CellView::Event>& events) {
    for (const auto& e : events) push(e);
  }

  void publish_commands() {
    std::deque<std::string> commands;
    {
      std::lock_guard<std::mutex> lock(commands_mutex_);
      commands.swap(commands_);
    }
    for (const auto& c : commands) {
      vg::CellTrigger t;
      t.header().stamp(ctx_.now());
      t.header().seq(seq_);
      t.header().frame_id("hmi");
      t.command(c == "reset" ? vg::CELL_CMD_RESET : vg::CELL_CMD_TRIGGER);
      t.request_id(static_cast<std::uint32_t>(++seq_));
      trigger_.publish(t);
      ctx_.log().info("operator " + c + " (request " + std::to_string(t.request_id()) + ")");
    }
  }

  vacgrasp::Context& ctx_;
  vacgrasp::Output<vg::CellTrigger>& trigger_;
  hmi::CellView view_;
  std::unique_ptr<hmi::WebServer> server_;
  nlohmann::json hello_;
  std::int64_t image_period_ns_ = 0;
  std::int64_t last_image_ns_ = 0;
  std::mutex commands_mutex_;  // the HTTP thread queues, the component's thread publishes
  std::deque<std::string> commands_;
  std::uint64_t seq_ = 0;
};

}  // namespace

VACGRASP_PLUGIN(HmiWeb, "hmi_web", "The operator's web page: live frame with objects and cups, grasps, vacuum, cycle, health")
