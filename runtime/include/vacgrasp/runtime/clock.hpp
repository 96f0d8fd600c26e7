// The graph's clock (`clock:` in the graph, docs/graph.md "Clock"): what
// Context::now_ns() returns and what Context::every() timers follow.
//
//   system  the system clock (std::chrono::system_clock), timers on the
//           steady clock. The default.
//   replay  the recording's time, set from outside (the player publishes it
//           on the clock topic, default /clock, before each message it plays).
//           Non-decreasing: a sample older than the current time is ignored.
//           Unset until the first clock sample: now_ns() is 0 then, and no
//           timer fires before it.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>

namespace vacgrasp {

enum class ClockSource { system, replay };

struct ClockConfig {
  ClockSource source = ClockSource::system;
  std::string topic = "/clock";  // replay: where the time comes from (vg::Clock)
  std::string location;          // file:line of `clock:` in the graph, "" when absent
};

// "system" / "replay" -> ClockSource; nullopt for anything else.
std::optional<ClockSource> parse_clock_source(const std::string& text);
const char* clock_source_name(ClockSource source);

// Nanoseconds since the Unix epoch from the system clock.
std::int64_t system_now_ns();

// The replay clock of one process. Thread-safe: set from a middleware thread
// (the clock topic) or a player's thread, read from every component thread.
class ReplayClock {
 public:
  ReplayClock() = default;
  ReplayClock(const ReplayClock&) = delete;
  ReplayClock& operator=(const ReplayClock&) = delete;

  // 0 until the first advance_to().
  std::int64_t now_ns() const;
  bool is_set() const;
  // Moves the clock to `time_ns` when that is later than now (or the clock is
  // unset) and wakes every watcher; returns whether it moved. An earlier time
  // is ignored: the clock never goes back (a looped recording holds it).
  bool advance_to(std::int64_t time_ns);

  // `on_advance` runs on the advancing thread after each move (keep it short:
  // a notify). The returned id removes it again.
  int watch(std::function<void()> on_advance);
  void unwatch(int id);

 private:
  mutable std::mutex mutex_;
  bool set_ = false;
  std::int64_t now_ns_ = 0;
  std::mutex watchers_mutex_;  // separate: watchers may read now_ns()
  std::map<int, std::function<void()>> watchers_;
  int next_id_ = 0;
};

// The deadline grid of a replay timer: when replay time reaches `next_ns` the
// timer fires once, then its next deadline is the first point of the grid
// first_tick + k * period after the current time. So after a jump over several
// periods the timer fires once (not once per missed period) and keeps its
// phase; while replay time stands still it does not fire.
struct ReplayTimerSchedule {
  std::int64_t period_ns = 0;
  std::optional<std::int64_t> next_ns;  // unset: fire at the first clock sample (its time starts the grid)

  bool due(std::int64_t clock_ns) const { return !next_ns || clock_ns >= *next_ns; }
  // Call after firing at replay time `clock_ns`.
  void fired_at(std::int64_t clock_ns);
};

}  // namespace vacgrasp
