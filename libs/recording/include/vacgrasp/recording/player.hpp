// The player's logic without DDS: reads recordings in log-time order and
// releases each message at its recorded time (scaled by rate), or as fast as
// possible, or in lockstep with a component under test. The player component
// (components/player) publishes what this hands it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include <vacgrasp/mcap/records.hpp>

namespace vacgrasp::mcap {

struct PlayerOptions {
  std::vector<std::string> files;          // played one after the other (e.g. split pieces)
  double rate = 1.0;                       // 2 = twice as fast
  bool loop = false;                       // start over after the end
  std::vector<std::string> topics;         // recorded topic names; empty = all
  double start_offset_s = 0;               // skip this much from the first message
  std::map<std::string, std::string> remap;  // recorded topic -> published topic
  bool as_fast_as_possible = false;
  // Lockstep: after each message on a `lockstep_topics` topic (default: all
  // played), wait until the component under test answered on reply_topic.
  std::string lockstep_reply_topic;        // empty: lockstep off
  std::vector<std::string> lockstep_topics;
  double lockstep_timeout_s = 10;          // then give up on that message, count it, go on
  std::uint64_t max_loops = 0;             // with loop: 0 = until stopped

  // Throws McapError naming the bad field.
  void validate() const;
  // "FROM:=TO" -> {FROM, TO}; throws McapError for anything else.
  static std::pair<std::string, std::string> parse_remap(const std::string& text);
};

struct PlayedTopic {
  std::string recorded_topic;
  std::string topic;      // after remap
  std::string type_name;  // schema name, e.g. vg::PointCloud
};

struct PlayResult {
  std::uint64_t published = 0;
  std::uint64_t lockstep_timeouts = 0;
  std::uint64_t loops = 0;
  bool stopped = false;  // should_stop() ended it
  // Publish time minus scheduled time of each message (timed mode only), ns.
  std::vector<std::int64_t> timing_error_ns;
};

class PlayerCore {
 public:
  // Opens every file (they must be valid: `bag recover` a crashed one first).
  explicit PlayerCore(PlayerOptions options);

  const std::vector<PlayedTopic>& topics() const { return topics_; }
  // Recorded duration of what will be played, seconds (after start offset).
  double duration_s() const { return duration_s_; }

  // Plays until the end (or should_stop()). `publish(played_topic, message)`
  // sends one message; `wait_reply(timeout_s)` blocks until the component
  // under test answered the last lockstep message (false on timeout).
  PlayResult run(const std::function<void(const PlayedTopic&, const Message&)>& publish,
                 const std::function<bool(double)>& wait_reply, const std::function<bool()>& should_stop);

 private:
  PlayerOptions options_;
  std::vector<PlayedTopic> topics_;
  std::uint64_t first_time_ns_ = 0;
  double duration_s_ = 0;
};

}  // namespace vacgrasp::mcap
