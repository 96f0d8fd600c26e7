// player: publishes MCAP recordings back onto DDS topics (exact CDR bytes).
//
// Parameters (names match vacgrasp::mcap::PlayerOptions):
//   files / file          recording(s), played in order
//   rate                  playback speed factor (default 1)
//   loop                  start over at the end (default false); max_loops (default 0: forever)
//   topics                recorded topics to play (default all)
//   start_offset_s        skip this much from the start (default 0)
//   remap                 list of "FROM:=TO"
//   as_fast_as_possible   ignore recorded timing (default false)
//   lockstep_reply_topic  lockstep: after each message, wait for one sample on this topic
//   lockstep_reply_type   its type (default: from discovery)
//   lockstep_topics       only these played topics wait for a reply (default all)
//   lockstep_timeout_s    give up waiting after this (default 10)
//   wait_for_readers_s    before playing, wait this long for every output to have a reader (default 2)
//   shutdown_when_done    stop the process when playback ends (default true)
//   linger_s              after the last message, wait this long before stopping, so
//                         downstream components and recorders get the last answers (default 0.5)
//   publish_clock         before each message, publish its recorded log time as a vg::Clock
//                         on clock_topic, so graphs under `clock: replay` follow the
//                         recording's time (default false; `vacgrasp play --clock`)
//   clock_topic           where (default /clock)
#include <atomic>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <vacgrasp/component.hpp>
#include <vacgrasp/recording/player.hpp>

namespace {

using vacgrasp::Bounds;
namespace mcap = vacgrasp::mcap;

class Player : public vacgrasp::Component {
 public:
  explicit Player(vacgrasp::Context& ctx) : ctx_(ctx) {
    const auto& p = ctx.params();
    mcap::PlayerOptions o;
    o.files = p.get_strings("files", {});
    if (p.has("file")) o.files.insert(o.files.begin(), p.require_string("file"));
    o.rate = p.get_double("rate", 1.0, Bounds::positive());
    o.loop = p.get_bool("loop", false);
    o.max_loops = static_cast<std::uint64_t>(p.get_int("max_loops", 0, Bounds::non_negative()));
    o.topics = p.get_strings("topics", {});
    o.start_offset_s = p.get_double("start_offset_s", 0, Bounds::non_negative());
    for (const auto& r : p.get_strings("remap", {})) {
      try {
        o.remap.insert(mcap::PlayerOptions::parse_remap(r));
      } catch (const mcap::McapError& e) {
        p.fail("remap", e.what());
      }
    }
    o.as_fast_as_possible = p.get_bool("as_fast_as_possible", false);
    o.lockstep_reply_topic = p.get_string("lockstep_reply_topic", "");
    reply_type_ = p.get_string("lockstep_reply_type", "");
    o.lockstep_topics = p.get_strings("lockstep_topics", {});
    o.lockstep_timeout_s = p.get_double("lockstep_timeout_s", 10, Bounds::positive());
    wait_for_readers_s_ = p.get_double("wait_for_readers_s", 2, Bounds::non_negative());
    shutdown_when_done_ = p.get_bool("shutdown_when_done", true);
    linger_s_ = p.get_double("linger_s", 0.5, Bounds::non_negative());
    publish_clock_ = p.get_bool("publish_clock", false);
    clock_topic_ = p.get_string("clock_topic", "/clock");
    if (clock_topic_.empty()) p.fail("clock_topic", "expected a topic name, got an empty string");
    if (o.files.empty()) p.fail("files", "give the recording to play (file: or files:)");
    try {
      core_ = std::make_unique<mcap::PlayerCore>(o);
    } catch (const mcap::McapError& e) {
      const std::string what = e.what();
      const auto colon = what.find(':');
      const std::string field = what.substr(0, colon);
      p.fail(field == "rate" || field == "topics" || field == "remap" ? field : "files", what);
    }
    reply_topic_ = o.lockstep_reply_topic;
  }

  ~Player() override { stop(); }

  void start() override {
    for (const auto& t : core_->topics()) {
      if (t.type_name.empty()) {
        ctx_.log().warn("not playing " + t.recorded_topic + ": its channel has no schema (type unknown)");
        continue;
      }
      outputs_[t.recorded_topic] = &ctx_.advertise_raw(t.topic, t.type_name);
    }
    if (publish_clock_) clock_out_ = &ctx_.advertise_raw(clock_topic_, vacgrasp::MessageTraits<vg::Clock>::type_name());
    if (!reply_topic_.empty()) {
      if (reply_type_.empty()) reply_type_ = discover_type(reply_topic_);
      reply_type_ = scoped_type(reply_type_);
      ctx_.subscribe_raw(reply_topic_, reply_type_, [this](const vacgrasp::RawSample&) {
        {
          std::lock_guard<std::mutex> lock(mutex_);
          ++replies_;
        }
        replied_.notify_all();
      });
    }
    worker_ = std::thread([this] { play(); });
  }

  void stop() override {
    stop_requested_ = true;
    replied_.notify_all();
    if (worker_.joinable()) worker_.join();
  }

 private:
  // "PointCloud" (as graphs write it) -> "vg::PointCloud".
  static std::string scoped_type(const std::string& type) {
    if (type.find("::") != std::string::npos) return type;
    for (const auto& known : vacgrasp::known_message_types()) {
      const auto sep = known.rfind("::");
      if (sep != std::string::npos && known.substr(sep + 2) == type) return known;
    }
    return type;
  }

  std::string discover_type(const std::string& topic) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(std::max(wait_for_readers_s_, 1.0));
    while (std::chrono::steady_clock::now() < until) {
      for (const auto& t : ctx_.discovered_topics())
        if (t.name == topic && !t.type_name.empty()) return t.type_name;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    throw vacgrasp::ConfigError("player: lockstep_reply_topic '" + topic +
                                "' was not discovered; give lockstep_reply_type");
  }

  void play() {
    // A reliable volatile topic gives nothing to a reader that matches later.
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(wait_for_readers_s_);
    std::vector<vacgrasp::RawOutput*> waited;
    for (const auto& [name, out] : outputs_) waited.push_back(out);
    if (clock_out_ != nullptr) waited.push_back(clock_out_);
    for (auto* out : waited) {
      while (out->matched_readers() == 0 && std::chrono::steady_clock::now() < until && !stop_requested_)
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    mcap::PlayResult result;
    try {
      result = core_->run(
          [this](const mcap::PlayedTopic& t, const mcap::Message& m) {
            auto it = outputs_.find(t.recorded_topic);
            if (it == outputs_.end()) return;
            {
              std::lock_guard<std::mutex> lock(mutex_);
              awaited_ = replies_ + 1;
            }
            // The clock first: a component that reads the message then reads
            // the recording's time of that message, whatever the rate.
            if (clock_out_ != nullptr) publish_clock(m.log_time_ns);
            it->second->write(m.data);
          },
          [this](double timeout_s) {
            std::unique_lock<std::mutex> lock(mutex_);
            return replied_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                                     [this] { return replies_ >= awaited_ || stop_requested_; }) &&
                   !stop_requested_;
          },
          [this] { return stop_requested_.load(); });
    } catch (const std::exception& e) {
      ctx_.log().error(std::string("playback failed: ") + e.what());
    }
    std::string summary = "played " + std::to_string(result.published) + " messages";
    if (!reply_topic_.empty()) summary += ", " + std::to_string(result.lockstep_timeouts) + " lockstep timeouts";
    ctx_.log().info(summary);
    const auto linger_until = std::chrono::steady_clock::now() + std::chrono::duration<double>(linger_s_);
    while (!stop_requested_ && std::chrono::steady_clock::now() < linger_until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (shutdown_when_done_ && !stop_requested_) ctx_.request_shutdown("playback finished");
  }

  void publish_clock(std::uint64_t log_time_ns) {
    const auto ns = static_cast<std::int64_t>(log_time_ns);
    clock_msg_.now(vacgrasp::Context::to_time(ns));
    vacgrasp::serialize_message(clock_msg_, clock_cdr_);
    clock_out_->write(clock_cdr_);
  }

  vacgrasp::Context& ctx_;
  std::unique_ptr<mcap::PlayerCore> core_;
  std::map<std::string, vacgrasp::RawOutput*> outputs_;
  std::string reply_topic_, reply_type_;
  double wait_for_readers_s_ = 2;
  bool shutdown_when_done_ = true;
  double linger_s_ = 0.5;
  bool publish_clock_ = false;
  std::string clock_topic_;
  vacgrasp::RawOutput* clock_out_ = nullptr;
  vg::Clock clock_msg_;
  std::vector<std::uint8_t> clock_cdr_;
  std::thread worker_;
  std::atomic<bool> stop_requested_{false};
  std::mutex mutex_;
  std::condition_variable replied_;
  std::uint64_t replies_ = 0, awaited_ = 0;
};

}  // namespace

VACGRASP_PLUGIN(Player, "player", "Plays MCAP recordings onto DDS topics (rate, loop, remap, lockstep)")
