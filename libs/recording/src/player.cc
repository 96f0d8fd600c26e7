#include <vacgrasp/recording/player.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <set>
#include <thread>

#include <vacgrasp/mcap/reader.hpp>

namespace vacgrasp::mcap {

void PlayerOptions::validate() const {
  if (files.empty()) throw McapError("files: expected at least one recording");
  if (!(rate > 0) || !std::isfinite(rate)) throw McapError("rate: expected > 0, got " + std::to_string(rate));
  if (!(start_offset_s >= 0)) throw McapError("start_offset_s: expected >= 0, got " + std::to_string(start_offset_s));
  if (!(lockstep_timeout_s > 0)) throw McapError("lockstep_timeout_s: expected > 0, got " + std::to_string(lockstep_timeout_s));
  for (const auto& [from, to] : remap)
    if (from.empty() || to.empty()) throw McapError("remap: empty topic in '" + from + ":=" + to + "'");
}

std::pair<std::string, std::string> PlayerOptions::parse_remap(const std::string& text) {
  const auto sep = text.find(":=");
  if (sep == std::string::npos || sep == 0 || sep + 2 >= text.size())
    throw McapError("remap: expected FROM:=TO, got '" + text + "'");
  return {text.substr(0, sep), text.substr(sep + 2)};
}

PlayerCore::PlayerCore(PlayerOptions options) : options_(std::move(options)) {
  options_.validate();
  std::set<std::string> seen;
  std::uint64_t first = std::numeric_limits<std::uint64_t>::max(), last = 0;
  for (const auto& f : options_.files) {
    Reader reader(f);
    if (!reader.has_summary())
      throw McapError(f + ": has no summary (was the recorder killed?): run `vacgrasp bag recover " + f + "` first");
    for (const auto& [id, c] : reader.channels()) {
      if (!options_.topics.empty() &&
          std::find(options_.topics.begin(), options_.topics.end(), c.topic) == options_.topics.end())
        continue;
      if (!seen.insert(c.topic).second) continue;
      const Schema* s = reader.schema_of(c);
      auto r = options_.remap.find(c.topic);
      topics_.push_back({c.topic, r == options_.remap.end() ? c.topic : r->second, s ? s->name : ""});
    }
    if (reader.statistics() && reader.statistics()->message_count > 0) {
      first = std::min(first, reader.statistics()->message_start_time);
      last = std::max(last, reader.statistics()->message_end_time);
    }
  }
  for (const auto& t : options_.topics)
    if (!seen.count(t)) throw McapError("topics: '" + t + "' is not in the recording");
  for (const auto& [from, to] : options_.remap)
    if (!seen.count(from)) throw McapError("remap: '" + from + "' is not a played topic");
  first_time_ns_ = first == std::numeric_limits<std::uint64_t>::max() ? 0 : first;
  const double span = last > first_time_ns_ ? (last - first_time_ns_) / 1e9 : 0.0;
  duration_s_ = std::max(0.0, span - options_.start_offset_s);
}

PlayResult PlayerCore::run(const std::function<void(const PlayedTopic&, const Message&)>& publish,
                           const std::function<bool(double)>& wait_reply, const std::function<bool()>& should_stop) {
  using Clock = std::chrono::steady_clock;
  PlayResult result;
  const bool lockstep = !options_.lockstep_reply_topic.empty();
  const bool timed = !options_.as_fast_as_possible && !lockstep;
  const std::uint64_t start_ns = first_time_ns_ + static_cast<std::uint64_t>(options_.start_offset_s * 1e9);
  std::map<std::string, const PlayedTopic*> by_topic;
  for (const auto& t : topics_) by_topic[t.recorded_topic] = &t;
  std::vector<std::string> names;
  for (const auto& t : topics_) names.push_back(t.recorded_topic);

  while (true) {
    bool anchored = false;
    Clock::time_point wall_start;
    std::uint64_t anchor_ns = 0;
    for (const auto& f : options_.files) {
      Reader reader(f);
      std::map<std::uint16_t, const PlayedTopic*> channels;
      for (const auto& [id, c] : reader.channels()) {
        auto it = by_topic.find(c.topic);
        if (it != by_topic.end()) channels[id] = it->second;
      }
      ReadOptions ro;
      ro.topics = names;
      ro.start_time_ns = start_ns;
      MessageIterator it = reader.messages(ro);
      Message m;
      while (it.next(m)) {
        if (should_stop()) {
          result.stopped = true;
          return result;
        }
        auto c = channels.find(m.channel_id);
        if (c == channels.end()) continue;
        if (timed) {
          if (!anchored) {
            anchored = true;
            wall_start = Clock::now();
            anchor_ns = m.log_time_ns;
          }
          const double offset_s = (m.log_time_ns - anchor_ns) / 1e9 / options_.rate;
          const auto target = wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(offset_s));
          // Sleep most of the way, then spin: the OS wakes us up to ~0.1 ms late.
          while (true) {
            const auto now = Clock::now();
            if (now >= target) break;
            if (should_stop()) {
              result.stopped = true;
              return result;
            }
            const auto left = target - now;
            if (left > std::chrono::milliseconds(50)) std::this_thread::sleep_for(std::chrono::milliseconds(20));
            else if (left > std::chrono::microseconds(300)) std::this_thread::sleep_until(target - std::chrono::microseconds(200));
            else std::this_thread::yield();
          }
          result.timing_error_ns.push_back(
              std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - target).count());
        }
        publish(*c->second, m);
        ++result.published;
        if (lockstep) {
          const auto& lt = options_.lockstep_topics;
          const bool gated = lt.empty() || std::find(lt.begin(), lt.end(), c->second->recorded_topic) != lt.end();
          if (gated && !wait_reply(options_.lockstep_timeout_s)) ++result.lockstep_timeouts;
        }
      }
    }
    ++result.loops;
    if (!options_.loop || (options_.max_loops && result.loops >= options_.max_loops)) break;
  }
  return result;
}

}  // namespace vacgrasp::mcap
