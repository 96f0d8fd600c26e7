#include <vacgrasp/runtime/clock.hpp>

#include <chrono>
#include <vector>

namespace vacgrasp {

std::optional<ClockSource> parse_clock_source(const std::string& text) {
  if (text == "system") return ClockSource::system;
  if (text == "replay") return ClockSource::replay;
  return std::nullopt;
}

const char* clock_source_name(ClockSource source) { return source == ClockSource::replay ? "replay" : "system"; }

std::int64_t system_now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

std::int64_t ReplayClock::now_ns() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return now_ns_;
}

bool ReplayClock::is_set() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return set_;
}

bool ReplayClock::advance_to(std::int64_t time_ns) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (set_ && time_ns <= now_ns_) return false;
    set_ = true;
    now_ns_ = time_ns;
  }
  // Called under the watchers' mutex: an executor unwatches in its destructor
  // under the same mutex, so no notify reaches an executor that is gone.
  std::lock_guard<std::mutex> lock(watchers_mutex_);
  for (auto& [id, w] : watchers_) w();
  return true;
}

int ReplayClock::watch(std::function<void()> on_advance) {
  std::lock_guard<std::mutex> lock(watchers_mutex_);
  watchers_[next_id_] = std::move(on_advance);
  return next_id_++;
}

void ReplayClock::unwatch(int id) {
  std::lock_guard<std::mutex> lock(watchers_mutex_);
  watchers_.erase(id);
}

void ReplayTimerSchedule::fired_at(std::int64_t clock_ns) {
  if (!next_ns) {
    next_ns = clock_ns + period_ns;
    return;
  }
  *next_ns += period_ns;
  if (*next_ns <= clock_ns) {
    // Skipped ticks: jump to the first grid point after now, keeping the phase.
    const std::int64_t missed = (clock_ns - *next_ns) / period_ns + 1;
    *next_ns += missed * period_ns;
  }
}

}  // namespace vacgrasp
