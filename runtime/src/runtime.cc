#include <vacgrasp/runtime/runtime.hpp>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/runtime/clock.hpp>
#include <vacgrasp/runtime/plugin_loader.hpp>

#include "thread_priority.hpp"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <cctype>
#include <deque>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <set>
#include <sstream>
#include <thread>

namespace vacgrasp {
namespace {

using Clock = std::chrono::steady_clock;

std::string timestamp_text() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t t = std::chrono::system_clock::to_time_t(now);
  const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
  char out[48];
  std::snprintf(out, sizeof out, "%s.%03d", buf, static_cast<int>(ms));
  return out;
}

// One sink for every log line of the process, so lines never interleave.
// Warnings and errors go through one rate limiter (limited()): a failure that
// repeats at the sample rate (a disk full, a component throwing on every
// cloud, a write the transport refuses) prints its first kBurst lines per
// window, then one line saying how many like it were suppressed.
class LogSink {
 public:
  explicit LogSink(std::ostream& out) : out_(out) {}
  void line(const char* level, const std::string& who, const std::string& text) {
    std::lock_guard<std::mutex> lock(mutex_);
    write(level, who, text);
  }
  void limited(const char* level, const std::string& who, const std::string& text) {
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex_);
    if (kinds_.size() > kMaxKinds) {
      flush_locked();
      kinds_.clear();
    }
    Kind& k = kinds_[std::string(level) + "|" + who + "|" + kind_of(text)];
    if (k.count == 0 || now - k.window_start >= kWindow) {
      if (k.suppressed > 0) write(level, who, suppressed_text(k.suppressed, now - k.window_start));
      k.window_start = now;
      k.count = 0;
      k.suppressed = 0;
    }
    if (++k.count <= kBurst) {
      write(level, who, k.count == kBurst ? text + " (repeats of this message are counted, not printed, for " +
                                                std::to_string(kWindowSeconds) + " s)"
                                          : text);
    } else {
      k.suppressed++;
    }
  }
  // Prints the counts of what is still suppressed (at shutdown).
  void flush_suppressed() {
    std::lock_guard<std::mutex> lock(mutex_);
    flush_locked();
  }
  std::ostream& stream() { return out_; }

 private:
  static constexpr int kBurst = 5;
  static constexpr int kWindowSeconds = 10;
  static constexpr std::chrono::seconds kWindow{kWindowSeconds};
  static constexpr std::size_t kMaxKinds = 1000;
  struct Kind {
    Clock::time_point window_start;
    std::uint64_t count = 0;
    std::uint64_t suppressed = 0;
  };
  // Messages that differ only in their numbers (a sequence number, a byte
  // count) are of one kind.
  static std::string kind_of(const std::string& text) {
    std::string k;
    for (std::size_t i = 0; i < text.size() && k.size() < 160; ++i) {
      if (std::isdigit(static_cast<unsigned char>(text[i]))) {
        if (k.empty() || k.back() != '#') k.push_back('#');
      } else {
        k.push_back(text[i]);
      }
    }
    return k;
  }
  static std::string suppressed_text(std::uint64_t n, Clock::duration over) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "... %llu more like the above suppressed in the last %.1f s",
                  static_cast<unsigned long long>(n), std::chrono::duration<double>(over).count());
    return buf;
  }
  void flush_locked() {
    const auto now = Clock::now();
    for (auto& [key, k] : kinds_) {
      if (k.suppressed == 0) continue;
      const auto bar1 = key.find('|'), bar2 = key.find('|', bar1 + 1);
      write(key.substr(0, bar1).c_str(), key.substr(bar1 + 1, bar2 - bar1 - 1),
            suppressed_text(k.suppressed, now - k.window_start));
      k.suppressed = 0;
    }
  }
  void write(const char* level, const std::string& who, const std::string& text) {
    out_ << timestamp_text() << " " << level << " [" << who << "] " << text << std::endl;
  }

  std::ostream& out_;
  std::mutex mutex_;
  std::map<std::string, Kind> kinds_;
};

class ComponentLogger : public Logger {
 public:
  ComponentLogger(LogSink& sink, std::string who) : sink_(sink), who_(std::move(who)) {}
  void info(const std::string& text) override { sink_.line("INFO ", who_, text); }
  void warn(const std::string& text) override { sink_.limited("WARN ", who_, text); }
  void error(const std::string& text) override { sink_.limited("ERROR", who_, text); }

 private:
  LogSink& sink_;
  std::string who_;
};

std::string qos_text(const QosSpec& q) {
  std::ostringstream s;
  s << "reliability=" << (q.reliable ? "reliable" : "best_effort")
    << " durability=" << (q.transient_local ? "transient_local" : "volatile")
    << " history=" << (q.keep_all ? "keep_all" : "keep_last") << " depth=" << q.depth;
  if (q.max_sample_bytes > 0) s << " max_sample_bytes=" << q.max_sample_bytes;
  return s.str();
}

// Pending samples an input lane keeps: the port's queue policy, else (no
// `queue:` in the graph) what the topic's QoS history keeps.
std::size_t lane_capacity(const InputQueue& queue, const QosSpec& q) {
  switch (queue.policy) {
    case InputQueue::Policy::latest: return queue.depth;
    case InputQueue::Policy::all: return SIZE_MAX;
    case InputQueue::Policy::topic_qos: break;
  }
  return q.keep_all ? SIZE_MAX : static_cast<std::size_t>(q.depth);
}

struct CallbackTimes {
  std::vector<double> ms;   // a uniform sample of the window's callback times
  std::uint64_t count = 0;  // callbacks that ran in the window
};

// Collects callback durations for the health report: a reservoir of at most
// kKept per window, so a component with very many short callbacks costs
// bounded memory and the percentiles stay unbiased.
class CallbackTimer {
 public:
  void add(double ms) {
    std::lock_guard<std::mutex> lock(mutex_);
    window_.count++;
    if (window_.ms.size() < kKept) {
      window_.ms.push_back(ms);
    } else {
      const std::uint64_t j = rng_() % window_.count;
      if (j < kKept) window_.ms[j] = ms;
    }
  }
  CallbackTimes take() {
    std::lock_guard<std::mutex> lock(mutex_);
    CallbackTimes out = std::move(window_);
    window_ = CallbackTimes{};
    return out;
  }

 private:
  static constexpr std::size_t kKept = 4096;
  std::mutex mutex_;
  CallbackTimes window_;
  std::minstd_rand rng_;
};

// Times one callback (exception or not) into a CallbackTimer.
class TimedCall {
 public:
  explicit TimedCall(CallbackTimer& timer) : timer_(timer), begin_(std::chrono::steady_clock::now()) {}
  ~TimedCall() {
    timer_.add(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - begin_).count());
  }
  TimedCall(const TimedCall&) = delete;
  TimedCall& operator=(const TimedCall&) = delete;

 private:
  CallbackTimer& timer_;
  std::chrono::steady_clock::time_point begin_;
};

// header.seq of a sample of any vg type but Clock: every message starts with
// a vg::Header {Time stamp; string frame_id; uint64 seq; ...} (idl/Common.idl),
// read from the CDR without decoding the rest. nullopt when too short.
std::optional<std::uint64_t> header_seq(const std::vector<std::uint8_t>& cdr) {
  constexpr std::size_t kEncapsulation = 4;
  if (cdr.size() < kEncapsulation + 12) return std::nullopt;
  const bool little = (cdr[1] & 1) != 0;
  auto read = [&](std::size_t at, int bytes) {
    std::uint64_t v = 0;
    for (int i = 0; i < bytes; ++i) {
      const std::uint64_t b = cdr[kEncapsulation + at + static_cast<std::size_t>(little ? i : bytes - 1 - i)];
      v |= b << (8 * i);
    }
    return v;
  };
  const std::uint64_t frame_id_length = read(8, 4);  // after Time stamp (8 bytes)
  const std::uint64_t body = cdr.size() - kEncapsulation;
  if (frame_id_length > body) return std::nullopt;
  const std::size_t seq_at = static_cast<std::size_t>((12 + frame_id_length + 7) / 8 * 8);
  if (seq_at + 8 > body) return std::nullopt;
  return read(seq_at, 8);
}

// What the fatal-signal handler says about the thread that crashed. Each
// executor thread points t_crash at its own; the text is written before each
// callback (not in the handler, which may only call async-signal-safe code).
struct CrashContext {
  char component[200] = {0};  // "component 'perception' (plugin perception)"
  char callback[400] = {0};   // "input 'cloud' (topic /camera/cloud), sample header.seq 12"
  volatile sig_atomic_t in_callback = 0;
};
thread_local CrashContext* t_crash = nullptr;

const char* signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV (segmentation fault)";
    case SIGBUS: return "SIGBUS (bus error)";
    case SIGFPE: return "SIGFPE (arithmetic error)";
    case SIGILL: return "SIGILL (illegal instruction)";
    case SIGABRT: return "SIGABRT (abort)";
    default: return "a fatal signal";
  }
}

constexpr int kFatalSignals[] = {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};
struct sigaction g_previous_actions[std::size(kFatalSignals)];  // restored before the signal is re-raised

void write_all(const char* text) {
  std::size_t n = std::strlen(text);
  while (n > 0) {
    const ssize_t w = ::write(STDERR_FILENO, text, n);
    if (w <= 0) return;
    text += w;
    n -= static_cast<std::size_t>(w);
  }
}

// Names the component whose thread got the signal and what it was doing,
// then lets the previous disposition (the default: core dump and death, or a
// sanitizer's report) handle the re-raised signal.
extern "C" void on_fatal_signal(int sig) {
  write_all("vacgrasp: fatal signal ");
  write_all(signal_name(sig));
  const CrashContext* c = t_crash;
  if (c == nullptr) {
    write_all(" on a thread of no component (main, middleware or health thread)\n");
  } else {
    write_all(" in ");
    write_all(c->component);
    write_all(c->in_callback ? " while handling " : " between callbacks; its last callback: ");
    write_all(c->callback[0] != 0 ? c->callback : "(none yet)");
    write_all("\n");
  }
  for (std::size_t i = 0; i < std::size(kFatalSignals); ++i) {
    if (kFatalSignals[i] == sig) ::sigaction(sig, &g_previous_actions[i], nullptr);
  }
  ::raise(sig);  // pending until this handler returns, then handled the previous way
}

void install_fatal_signal_handler() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (std::size_t i = 0; i < std::size(kFatalSignals); ++i) {
      struct sigaction sa {};
      sa.sa_handler = on_fatal_signal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_ONSTACK;  // a stack overflow still gets its report (each executor has an alternate stack)
      ::sigaction(kFatalSignals[i], &sa, &g_previous_actions[i]);
    }
  });
}

// Runs one component's callbacks, one at a time, on its own thread.
class Executor {
 public:
  struct Task {
    int lane;                      // input port index (-1 for timers and control)
    std::function<void()> run;
    std::string what;              // "input 'cloud' (topic /camera/cloud)"
    std::optional<std::uint64_t> seq = std::nullopt;  // the sample's header.seq, when it has one
  };

  // `who`: the component id; `description`: "component 'x' (plugin p)" for crash reports;
  // `priority`: the component's cpu_priority, applied to the executor thread.
  Executor(std::string who, Logger& log, const std::string& description, CpuPriority priority)
      : who_(std::move(who)), log_(log), priority_(priority) {
    std::snprintf(crash_.component, sizeof crash_.component, "%s", description.c_str());
  }
  ~Executor() {
    if (replay_) replay_->unwatch(replay_watch_);
    stop();
  }

  // Under `clock: replay`: timers follow `clock` instead of the steady clock
  // (fire_due_replay_timer), and each callback runs at its own replay time
  // (callback_time_ns). Call before start().
  void use_replay_clock(ReplayClock& clock) {
    replay_ = &clock;
    replay_watch_ = clock.watch([this] {
      { std::lock_guard<std::mutex> lock(mutex_); }  // no lost wake-up between the due check and the wait
      cv_.notify_all();
    });
  }
  // The replay time of the callback running now, when asked from this
  // executor's thread inside a callback that has one; nullopt otherwise.
  std::optional<std::int64_t> callback_time_ns() const {
    if (std::this_thread::get_id() != thread_id_.load()) return std::nullopt;
    return callback_time_ns_;
  }
  // From inside a callback: the replay time it runs at (an input's: the time
  // its writer stamped the sample with).
  void set_callback_time(std::int64_t time_ns) { callback_time_ns_ = time_ns; }

  // `max_pending` per lane: when a lane is full its oldest task is dropped.
  int add_lane(std::size_t max_pending) {
    std::lock_guard<std::mutex> lock(mutex_);  // lanes may be added while running (dynamic subscriptions)
    lanes_.push_back(max_pending);
    return static_cast<int>(lanes_.size()) - 1;
  }

  // True when the task's lane was full and its oldest task was dropped (and counted).
  bool post(Task task) {
    bool dropped = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return false;
      if (task.lane >= 0) {
        std::size_t pending = 0;
        for (const auto& t : queue_) pending += t.lane == task.lane;
        if (pending >= lanes_[task.lane]) {
          auto oldest = std::find_if(queue_.begin(), queue_.end(), [&](const Task& t) { return t.lane == task.lane; });
          queue_.erase(oldest);
          dropped_++;
          dropped = true;
        }
      }
      queue_.push_back(std::move(task));
    }
    cv_.notify_one();
    return dropped;
  }

  // From inside an input's callback that took its sample itself (a pull
  // reader's): the sample's header.seq for a crash report, as post() gives it.
  void set_callback_seq(const std::string& what, std::uint64_t seq) {
    std::snprintf(crash_.callback, sizeof crash_.callback, "%s, sample header.seq %llu", what.c_str(),
                  static_cast<unsigned long long>(seq));
    std::lock_guard<std::mutex> lock(busy_mutex_);
    busy_what_ = crash_.callback;  // the stop watchdog's "stuck in its callback on ..."
  }

  void every(double period_s, std::function<void()> tick, std::string what) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period_s));
      timers_.push_back(Timer{period, started_ ? Clock::now() : Clock::now() + period, std::move(tick), std::move(what), {}});
      if (replay_) {
        auto& schedule = timers_.back().replay;
        schedule.period_ns = std::max<std::int64_t>(1, std::chrono::duration_cast<std::chrono::nanoseconds>(period).count());
        // Like the system clock: a timer added while running first fires one period from now.
        if (started_ && replay_->is_set()) schedule.next_ns = replay_->now_ns() + schedule.period_ns;
      }
    }
    cv_.notify_one();
  }

  void start() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto now = Clock::now();
      for (auto& t : timers_) t.next = now;  // first tick right away
      for (auto& t : timers_) t.replay.next_ns.reset();  // replay: first tick at the first clock time
      started_ = true;
    }
    thread_ = std::thread([this] { loop(); });
  }

  void stop() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
      queue_.clear();
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

  std::uint64_t errors() const { return errors_.load(); }
  std::uint64_t dropped() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return dropped_;
  }
  // Input samples waiting now.
  std::size_t pending() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return queue_.size();
  }
  // The callback times (ms) since the last call, and how many callbacks ran.
  CallbackTimes take_callback_times() { return times_.take(); }
  // The callback running now and for how long, or nullopt when idle.
  std::optional<std::pair<std::string, double>> busy() const {
    std::lock_guard<std::mutex> lock(busy_mutex_);
    if (busy_what_.empty()) return std::nullopt;
    return std::make_pair(busy_what_, std::chrono::duration<double>(Clock::now() - busy_since_).count());
  }

 private:
  struct Timer {
    Clock::duration period;
    Clock::time_point next;
    std::function<void()> tick;
    std::string what;
    ReplayTimerSchedule replay;  // used under clock: replay only
  };

  // Fires the earliest due timer at the current replay time; false when none
  // is due (the clock is unset, or stands before every deadline).
  bool fire_due_replay_timer(std::unique_lock<std::mutex>& lock) {
    if (!replay_->is_set()) return false;
    const std::int64_t now_ns = replay_->now_ns();
    auto earlier = [](const Timer& a, const Timer& b) {
      return !a.replay.next_ns || (b.replay.next_ns && *a.replay.next_ns < *b.replay.next_ns);
    };
    Timer* due = nullptr;
    for (auto& t : timers_) {
      if (t.replay.due(now_ns) && (due == nullptr || earlier(t, *due))) due = &t;
    }
    if (due == nullptr) return false;
    due->replay.fired_at(now_ns);
    auto tick = due->tick;
    auto what = due->what;
    callback_time_ns_ = now_ns;
    lock.unlock();
    invoke(tick, what);
    lock.lock();
    callback_time_ns_.reset();
    return true;
  }

  void loop() {
    thread_id_.store(std::this_thread::get_id());
    // The component's id as the thread's name (Linux keeps 15 characters): top -H,
    // gdb and /proc/PID/task/*/comm then say whose CPU time it is (bench/e2e reads it).
    pthread_setname_np(pthread_self(), who_.substr(0, 15).c_str());
    // cpu_priority: the callbacks, and every thread a callback starts, yield to the pipeline.
    if (const std::string failed = lower_this_thread(priority_); !failed.empty()) {
      log_.warn(std::string("cpu_priority ") + cpu_priority_name(priority_) + ": the callback thread runs at normal priority: " + failed);
    }
    t_crash = &crash_;
    // An alternate signal stack, so a stack overflow in a callback is still reported.
    std::vector<char> signal_stack(std::max<std::size_t>(65536, static_cast<std::size_t>(SIGSTKSZ)));
    stack_t alt{};
    alt.ss_sp = signal_stack.data();
    alt.ss_size = signal_stack.size();
    ::sigaltstack(&alt, nullptr);
    run_loop();
    alt.ss_flags = SS_DISABLE;
    ::sigaltstack(&alt, nullptr);
    t_crash = nullptr;
  }

  void run_loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopping_) {
      auto next_timer = std::min_element(timers_.begin(), timers_.end(),
                                         [](const Timer& a, const Timer& b) { return a.next < b.next; });
      if (!queue_.empty()) {
        Task task = std::move(queue_.front());
        queue_.pop_front();
        lock.unlock();
        invoke(task.run, task.what, task.seq);
        lock.lock();
        callback_time_ns_.reset();
        continue;
      }
      if (replay_) {  // timers follow the replay clock: woken by its advances
        if (!fire_due_replay_timer(lock)) cv_.wait(lock);
        continue;
      }
      if (next_timer != timers_.end() && next_timer->next <= Clock::now()) {
        const std::size_t index = static_cast<std::size_t>(next_timer - timers_.begin());
        // Keep the cadence; after a long stall, skip missed ticks instead of bursting.
        next_timer->next += next_timer->period;
        if (next_timer->next < Clock::now()) next_timer->next = Clock::now() + next_timer->period;
        auto tick = timers_[index].tick;
        auto what = timers_[index].what;
        lock.unlock();
        invoke(tick, what);
        lock.lock();
        continue;
      }
      if (next_timer != timers_.end()) {
        const Clock::time_point wake = next_timer->next;  // a copy: timers_ may grow while we wait
        cv_.wait_until(lock, wake);
      } else {
        cv_.wait(lock);
      }
    }
  }

  void invoke(const std::function<void()>& fn, const std::string& what,
              std::optional<std::uint64_t> seq = std::nullopt) {
    const TimedCall timed(times_);
    if (seq) {
      std::snprintf(crash_.callback, sizeof crash_.callback, "%s, sample header.seq %llu", what.c_str(),
                    static_cast<unsigned long long>(*seq));
    } else {
      std::snprintf(crash_.callback, sizeof crash_.callback, "%s", what.c_str());
    }
    {
      std::lock_guard<std::mutex> lock(busy_mutex_);
      busy_what_ = crash_.callback;
      busy_since_ = Clock::now();
    }
    crash_.in_callback = 1;
    struct Done {
      Executor& e;
      ~Done() {
        e.crash_.in_callback = 0;
        std::lock_guard<std::mutex> lock(e.busy_mutex_);
        e.busy_what_.clear();
      }
    } done{*this};
    try {
      fn();
    } catch (const std::exception& e) {
      errors_++;
      log_.error("component '" + who_ + "' threw on " + what + ": " + e.what() + " (contained; it keeps running)");
    } catch (...) {
      errors_++;
      log_.error("component '" + who_ + "' threw a non-standard exception on " + what + " (contained)");
    }
  }

  std::string who_;
  Logger& log_;
  CpuPriority priority_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<Task> queue_;
  std::vector<std::size_t> lanes_;
  std::vector<Timer> timers_;
  std::thread thread_;
  bool stopping_ = false;
  bool started_ = false;
  std::uint64_t dropped_ = 0;
  std::atomic<std::uint64_t> errors_{0};
  ReplayClock* replay_ = nullptr;           // set under clock: replay
  int replay_watch_ = -1;
  std::atomic<std::thread::id> thread_id_{};  // the executor thread, once running
  std::optional<std::int64_t> callback_time_ns_;  // executor thread only
  CallbackTimer times_;
  CrashContext crash_;
  mutable std::mutex busy_mutex_;
  std::string busy_what_;  // "" when idle
  Clock::time_point busy_since_;
};

// The component's output before wiring: the DDS writer is attached at start(),
// after every check passed.
class ProxyOutput : public RawOutput {
 public:
  ProxyOutput(std::string component, std::string port, std::string type_name)
      : component_(std::move(component)), port_(std::move(port)), type_name_(std::move(type_name)) {}
  void write(const std::vector<std::uint8_t>& cdr) override {
    if (writers_.empty()) {
      if (!bound_) return;  // an unbound optional output: publishing is a no-op
      throw std::logic_error("output '" + port_ + "' of component '" + component_ +
                             "' was written before start(): publish from start() or callbacks only");
    }
    if (before_write) before_write(cdr);
    if (source_time_ns) {
      const std::int64_t t = source_time_ns();
      for (auto& w : writers_) w->write_at(cdr, t);
    } else {
      for (auto& w : writers_) w->write(cdr);
    }
  }
  const std::string& topic() const override { return topics_.empty() ? empty_ : topics_.front(); }
  const std::string& type_name() const override { return type_name_; }
  int matched_readers() const override {
    int n = 0;
    for (const auto& w : writers_) n += w->matched_readers();
    return n;
  }

  std::string component_;
  std::string port_;
  std::string type_name_;        // empty for raw ports until resolved
  std::vector<std::string> topics_;
  bool bound_ = false;
  bool raw_ = false;
  std::vector<std::unique_ptr<TransportWriter>> writers_;
  std::string empty_;
  // Under clock: replay (ContextImpl::attach_clock): the source timestamp of
  // each write, and for the clock topic, the process clock set from the sample.
  std::function<std::int64_t()> source_time_ns;
  std::function<void(const std::vector<std::uint8_t>&)> before_write;
};

struct InputDecl {
  std::string port;
  std::string type_name;  // empty for raw ports until resolved
  bool raw = false;
  std::function<void(const RawSample&)> handler;
};

}  // namespace

struct Runtime::Impl {
  Graph graph;
  RuntimeOptions options;
  std::unique_ptr<LogSink> sink;
  PluginCatalog catalog;
  std::unique_ptr<Transport> transport;  // declared before instances: destroyed after them
  std::unique_ptr<ReplayClock> replay_clock;  // set under clock: replay; outlives the executors that watch it
  std::unique_ptr<TransportReader> clock_reader;  // clock: replay: the clock topic
  std::atomic<bool> warned_bad_clock{false};
  std::atomic<std::uint64_t> sink_samples{0};
  std::atomic<bool> shutdown_requested{false};
  std::mutex shutdown_mutex;
  std::string shutdown_reason;
  bool started = false;
  bool stopped = false;
  std::mutex stop_phase_mutex;
  std::string stop_phase;  // what stop() is doing now, for the stop-timeout report
  void set_stop_phase(std::string phase) {
    std::lock_guard<std::mutex> lock(stop_phase_mutex);
    stop_phase = std::move(phase);
  }
  class StopWatchdog;

  struct Instance;
  std::vector<std::unique_ptr<Instance>> instances;
  class HealthPublisher;
  std::unique_ptr<HealthPublisher> health;  // after instances: stopped (explicitly) before them

  explicit Impl(Graph g, RuntimeOptions o)
      : graph(std::move(g)), options(std::move(o)), catalog(graph.plugin_path) {}

  // The graph's clock (see Context::now_ns), outside any callback.
  std::int64_t now_ns() const { return replay_clock ? replay_clock->now_ns() : system_now_ns(); }

  // Under clock: replay, a vg::Clock sample (from the clock topic, or written
  // by a player of this process) moves the process clock.
  void advance_clock_from(const std::vector<std::uint8_t>& cdr) {
    vg::Clock sample;
    try {
      deserialize_message(cdr, sample);
    } catch (const std::exception& e) {
      if (!warned_bad_clock.exchange(true)) {
        sink->line("WARN ", "runtime", "clock topic '" + graph.clock.topic + "': ignored a sample that is not a vg::Clock (" +
                                           e.what() + "); further ones are ignored silently");
      }
      return;
    }
    replay_clock->advance_to(static_cast<std::int64_t>(sample.now().sec()) * 1000000000 + sample.now().nanosec());
  }

  QosSpec qos_for(const std::string& topic) const {
    if (const TopicConfig* t = graph.find_topic(topic)) return t->qos;
    QosSpec q;
    return q;
  }
  std::string stuck_report(double timeout_s);
  void request_shutdown(const std::string& who, const std::string& why) {
    std::lock_guard<std::mutex> lock(shutdown_mutex);
    if (!shutdown_requested.exchange(true)) shutdown_reason = "component '" + who + "' asked to stop: " + why;
  }
};

namespace {

class ContextImpl : public Context {
 public:
  ContextImpl(Runtime::Impl& rt, const ComponentConfig& config, LogSink& sink)
      : rt_(rt), config_(config), params_(config.params), logger_(sink, config.id), executor_(config.id, logger_, "component '" + config.id + "' (plugin " + config.plugin + ")", config.cpu_priority) {
    if (rt_.replay_clock) executor_.use_replay_clock(*rt_.replay_clock);
  }
  // The executor stops before the readers its callbacks take from are destroyed.
  ~ContextImpl() override { executor_.stop(); }

  const std::string& name() const override { return config_.id; }
  const std::string& graph_yaml() const override { return rt_.graph.yaml_text; }
  Params& params() override { return params_; }
  Logger& log() override { return logger_; }
  // Under clock: replay, a callback sees its own time (an input's: the replay
  // time its writer stamped the sample with; a timer's: the replay time it
  // fired at), so a slow component stamps what it read, not what came since.
  std::int64_t now_ns() const override {
    if (rt_.replay_clock) {
      if (auto t = executor_.callback_time_ns()) return *t;
    }
    return rt_.now_ns();
  }

  RawOutput& raw_output(const std::string& port) override {
    auto& out = add_output(port, "");
    out.raw_ = true;
    return out;
  }
  void raw_input(const std::string& port, std::function<void(const RawSample&)> on_sample) override {
    inputs_.push_back(InputDecl{port, "", true, std::move(on_sample)});
  }
  std::vector<TopicInfo> bound_topics(const std::string& port) const override {
    std::vector<TopicInfo> out;
    for (const auto* list : {&config_.inputs, &config_.outputs}) {
      for (const auto& b : *list) {
        if (b.port != port) continue;
        for (const auto& t : b.topics) {
          const TopicConfig* tc = rt_.graph.find_topic(t);
          out.push_back(TopicInfo{t, tc ? tc->type_name : resolved_type(t), qos_text(rt_.qos_for(t))});
        }
      }
    }
    return out;
  }
  std::vector<TopicInfo> discovered_topics() const override {
    std::vector<TopicInfo> out;
    if (!rt_.transport) return out;
    for (const auto& d : rt_.transport->discovered_topics()) {
      out.push_back(TopicInfo{d.name, d.type_name, qos_text(rt_.qos_for(d.name))});
    }
    return out;
  }
  void subscribe_raw(const std::string& topic, const std::string& type_name,
                     std::function<void(const RawSample&)> on_sample) override {
    if (!rt_.transport) throw std::logic_error("subscribe_raw before start()");
    QosSpec q = rt_.qos_for(topic);
    if (!rt_.graph.find_topic(topic)) {
      q.keep_all = true;  // a generic tool must not lose what it did not ask to lose
    }
    const std::size_t capacity = q.keep_all ? SIZE_MAX : static_cast<std::size_t>(q.depth);
    const int lane = executor_.add_lane(capacity);
    dynamic_readers_.push_back(make_reader(topic, type_name, q, lane, capacity, std::move(on_sample), "topic " + topic));
  }
  RawOutput& advertise_raw(const std::string& topic, const std::string& type_name) override {
    if (!rt_.transport) throw std::logic_error("advertise_raw before start()");
    auto out = std::make_unique<ProxyOutput>(config_.id, topic, type_name);
    out->bound_ = true;
    out->topics_.push_back(topic);
    out->writers_.push_back(rt_.transport->create_writer(topic, type_name, rt_.qos_for(topic)));
    attach_clock(*out);
    dynamic_outputs_.push_back(std::move(out));
    return *dynamic_outputs_.back();
  }
  void every(double period_s, std::function<void()> tick) override {
    if (!(period_s > 0)) throw error("", "every(): period must be > 0");
    executor_.every(period_s, std::move(tick), "timer");
  }
  void request_shutdown(const std::string& why) override { rt_.request_shutdown(config_.id, why); }
  void report_health(const std::string& key, double value) override {
    std::lock_guard<std::mutex> lock(health_mutex_);
    health_values_[key] = value;
  }
  std::map<std::string, double> health_values() const {
    std::lock_guard<std::mutex> lock(health_mutex_);
    return health_values_;
  }

  // --- runtime side ---
  // Under clock: replay: every write carries this component's time as its
  // source timestamp, and a write on the clock topic moves the process clock
  // first (a player in this process drives it directly, in order).
  void attach_clock(ProxyOutput& out) {
    if (!rt_.replay_clock) return;
    out.source_time_ns = [this] { return now_ns(); };
    if (std::find(out.topics_.begin(), out.topics_.end(), rt_.graph.clock.topic) != out.topics_.end()) {
      out.before_write = [this](const std::vector<std::uint8_t>& cdr) { rt_.advance_clock_from(cdr); };
    }
  }

  // A mistake of the component's code or configuration, located at its graph entry.
  ConfigError error(const std::string& key, const std::string& message) const {
    return ConfigError(config_.location, key, message,
                       config_.location + ": component '" + config_.id + "': " + message);
  }

  ProxyOutput& add_output(const std::string& port, const std::string& type_name) {
    for (auto& o : outputs_) {
      if (o->port_ == port) throw error(port, "output '" + port + "' declared twice");
    }
    outputs_.push_back(std::make_unique<ProxyOutput>(config_.id, port, type_name));
    return *outputs_.back();
  }

  std::string resolved_type(const std::string& topic) const {
    auto it = topic_types_.find(topic);
    return it == topic_types_.end() ? "" : it->second;
  }

  // `lane_capacity`: what the input's lane keeps (SIZE_MAX: no bound).
  std::unique_ptr<TransportReader> make_reader(const std::string& topic, const std::string& type_name,
                                               const QosSpec& q, int lane, std::size_t lane_capacity,
                                               std::function<void(const RawSample&)> handler,
                                               const std::string& what) {
    auto shared_handler = std::make_shared<std::function<void(const RawSample&)>>(std::move(handler));
    const bool is_sink = is_sink_;
    if (lane_capacity <= kMaxPullQueueCapacity) {
      // A bounded lane: the sample stays in the middleware until this
      // component's thread takes it (the copy is the component's CPU, at its
      // cpu_priority). The lane holds notices; one it drops makes the reader
      // drop its oldest waiting sample (SampleNotice), so what the component
      // gets and the dropped count are what a lane of samples would give.
      return rt_.transport->create_pull_reader(
          topic, type_name, q, lane_capacity, [this, lane, shared_handler, what, is_sink](TransportReader& reader) {
            return executor_.post(Executor::Task{lane,
                                                 [this, &reader, shared_handler, what, is_sink] {
                                                   std::optional<RawSample> s = reader.take_next();
                                                   if (!s) return;
                                                   if (s->type_name != MessageTraits<vg::Clock>::type_name()) {
                                                     if (auto seq = header_seq(s->cdr)) executor_.set_callback_seq(what, *seq);
                                                   }
                                                   if (rt_.replay_clock) executor_.set_callback_time(s->source_time_ns);
                                                   delivered_++;
                                                   (*shared_handler)(*s);
                                                   if (is_sink) rt_.sink_samples++;
                                                 },
                                                 what, std::nullopt});
          });
    }
    // No bound (or a very long one): a middleware history cannot stand in for
    // the lane without holding up the writer once full (KEEP_ALL is bounded),
    // so the sample is copied where it arrives, as before.
    return rt_.transport->create_reader(
        topic, type_name, q, [this, lane, shared_handler, what, is_sink](RawSample&& sample) {
          auto s = std::make_shared<RawSample>(std::move(sample));
          const std::optional<std::uint64_t> seq =
              s->type_name == MessageTraits<vg::Clock>::type_name() ? std::nullopt : header_seq(s->cdr);
          executor_.post(Executor::Task{lane,
                                        [this, shared_handler, s, is_sink] {
                                          if (rt_.replay_clock) executor_.set_callback_time(s->source_time_ns);
                                          delivered_++;
                                          (*shared_handler)(*s);
                                          if (is_sink) rt_.sink_samples++;
                                        },
                                        what, seq});
        });
  }

  Runtime::Impl& rt_;
  const ComponentConfig& config_;
  Params params_;
  ComponentLogger logger_;
  Executor executor_;
  std::vector<std::unique_ptr<ProxyOutput>> outputs_;
  std::vector<InputDecl> inputs_;
  std::map<std::string, std::string> topic_types_;  // resolved by the runtime
  std::vector<std::unique_ptr<TransportReader>> readers_;
  std::vector<std::unique_ptr<TransportReader>> dynamic_readers_;
  std::vector<std::unique_ptr<ProxyOutput>> dynamic_outputs_;
  std::atomic<std::uint64_t> delivered_{0};
  mutable std::mutex health_mutex_;  // report_health() from any thread, read by the health thread
  std::map<std::string, double> health_values_;
  bool is_sink_ = false;

 protected:
  RawOutput& declare_output(const std::string& port, const std::string& type_name) override {
    return add_output(port, type_name);
  }
  void declare_input(const std::string& port, const std::string& type_name,
                     std::function<void(const RawSample&)> on_sample) override {
    for (const auto& i : inputs_) {
      if (i.port == port) throw error(port, "input '" + port + "' declared twice");
    }
    inputs_.push_back(InputDecl{port, type_name, false, std::move(on_sample)});
  }
};

// A component whose threads could not be lowered still runs, at normal
// priority, and says so.
void warn_priority(ContextImpl& ctx, const std::string& where, const std::string& failed) {
  ctx.logger_.warn(std::string("cpu_priority ") + cpu_priority_name(ctx.config_.cpu_priority) + ": " + where +
                   " ran at normal priority, so the threads it started do too: " + failed);
}

}  // namespace

struct Runtime::Impl::Instance {
  const ComponentConfig* config = nullptr;
  std::shared_ptr<PluginLibrary> library;  // outlives `component`
  std::unique_ptr<ContextImpl> context;
  Component* component = nullptr;

  ~Instance() {
    if (component != nullptr) library->info().destroy(component);
  }
};

// Publishes vg::ProcessHealth on the graph's health topic every period_s from
// its own thread, through the process's transport like any writer.
class Runtime::Impl::HealthPublisher {
 public:
  HealthPublisher(Runtime::Impl& rt, std::unique_ptr<TransportWriter> writer)
      : rt_(rt), writer_(std::move(writer)), thread_([this] { loop(); }) {}
  ~HealthPublisher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  HealthPublisher(const HealthPublisher&) = delete;
  HealthPublisher& operator=(const HealthPublisher&) = delete;

 private:
  void loop() {
    const auto period = std::chrono::duration_cast<Clock::duration>(
        std::chrono::duration<double>(rt_.graph.health.period_s));
    auto next = Clock::now() + period;
    std::unique_lock<std::mutex> lock(mutex_);
    while (!cv_.wait_until(lock, next, [this] { return stopping_; })) {
      next += period;
      if (next < Clock::now()) next = Clock::now() + period;  // after a stall, no burst
      lock.unlock();
      try {
        publish();
      } catch (const std::exception& e) {
        // The report is a diagnostic: a failure to send it never stops the graph.
        if (!warned_) rt_.sink->line("WARN ", "runtime", std::string("health report not sent: ") + e.what());
        warned_ = true;
      }
      lock.lock();
    }
  }

  void publish();

  Runtime::Impl& rt_;
  std::unique_ptr<TransportWriter> writer_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  bool warned_ = false;
  std::uint64_t seq_ = 0;
  std::vector<std::uint8_t> buffer_;
  std::thread thread_;  // last: starts after every other member exists
};

namespace {

// Nearest-rank percentile of an unsorted sample; 0 for an empty one.
double percentile(std::vector<double>& v, double fraction) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const auto rank = static_cast<std::size_t>(std::ceil(fraction * static_cast<double>(v.size())));
  return v[std::min(v.size() - 1, rank == 0 ? 0 : rank - 1)];
}

std::string host_name() {
  char buf[256] = {0};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

}  // namespace

void Runtime::Impl::HealthPublisher::publish() {
  vg::ProcessHealth m;
  m.header().stamp(Context::to_time(rt_.now_ns()));
  m.header().seq(seq_++);
  m.host(host_name());
  m.pid(static_cast<std::int32_t>(::getpid()));
  m.process(m.host() + ":" + std::to_string(m.pid()));
  m.graph(rt_.graph.name);
  m.window_s(rt_.graph.health.period_s);
  for (const auto& inst : rt_.instances) {
    auto& ctx = *inst->context;
    vg::ComponentHealth c;
    c.id(inst->config->id);
    c.plugin(inst->config->plugin);
    c.samples_in(ctx.delivered_.load());
    c.dropped(ctx.executor_.dropped());
    c.errors(ctx.executor_.errors());
    c.queue_depth(static_cast<std::uint32_t>(ctx.executor_.pending()));
    CallbackTimes times = ctx.executor_.take_callback_times();
    c.callbacks(static_cast<std::uint32_t>(times.count));
    c.callback_max_ms(times.ms.empty() ? 0.0 : *std::max_element(times.ms.begin(), times.ms.end()));
    c.callback_p50_ms(percentile(times.ms, 0.50));
    c.callback_p99_ms(percentile(times.ms, 0.99));
    for (const auto& [key, value] : ctx.health_values()) {
      vg::HealthValue v;
      v.key(key);
      v.value(value);
      c.values().push_back(std::move(v));
    }
    m.components().push_back(std::move(c));
  }
  serialize_message(m, buffer_);
  writer_->write(buffer_);
}

// Gives stop() `timeout_s`: a component stuck in a callback (or in its stop())
// would otherwise keep the process from ever exiting. On expiry it names what
// is stuck and ends the process with kStopTimeoutExitCode: the stuck thread
// cannot be stopped, and nothing it uses may be destroyed under it.
class Runtime::Impl::StopWatchdog {
 public:
  StopWatchdog(Runtime::Impl& rt, double timeout_s) : rt_(rt), timeout_s_(timeout_s), thread_([this] { watch(); }) {}
  ~StopWatchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  StopWatchdog(const StopWatchdog&) = delete;
  StopWatchdog& operator=(const StopWatchdog&) = delete;

 private:
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    if (cv_.wait_for(lock, std::chrono::duration<double>(timeout_s_), [this] { return done_; })) return;
    const std::string report = rt_.stuck_report(timeout_s_);
    if (rt_.options.on_stop_timeout) {
      rt_.options.on_stop_timeout(report);
    } else {
      rt_.sink->line("ERROR", "runtime", report);
    }
    rt_.sink->stream().flush();
    std::_Exit(kStopTimeoutExitCode);
  }

  Runtime::Impl& rt_;
  double timeout_s_;
  std::mutex mutex_;
  std::condition_variable cv_;
  bool done_ = false;
  std::thread thread_;  // last: starts after the other members exist
};

std::string Runtime::Impl::stuck_report(double timeout_s) {
  char head[160];
  std::snprintf(head, sizeof head, "stop timeout: not stopped after %g s (stop_timeout_s, --stop-timeout)", timeout_s);
  std::string text = head;
  bool named = false;
  for (const auto& inst : instances) {
    if (auto busy = inst->context->executor_.busy()) {
      char took[48];
      std::snprintf(took, sizeof took, "%.1f s", busy->second);
      text += "; component '" + inst->config->id + "' (plugin " + inst->config->plugin +
              ") is stuck in its callback on " + busy->first + " (running for " + took + ")";
      named = true;
    }
  }
  {
    std::lock_guard<std::mutex> lock(stop_phase_mutex);
    if (!named || stop_phase.rfind("calling stop()", 0) == 0) text += "; stop() was " + stop_phase;
  }
  return text + "; exiting with status " + std::to_string(kStopTimeoutExitCode) + " without finishing the shutdown";
}

Runtime::Runtime(Graph graph, RuntimeOptions options)
    : impl_(std::make_unique<Impl>(std::move(graph), std::move(options))) {
  Impl& rt = *impl_;
  rt.sink = std::make_unique<LogSink>(rt.options.log ? *rt.options.log : std::cerr);
  if (rt.options.domain_id) rt.graph.transport.domain_id = *rt.options.domain_id;
  if (rt.options.clock) rt.graph.clock.source = *rt.options.clock;
  if (rt.graph.clock.source == ClockSource::replay) rt.replay_clock = std::make_unique<ReplayClock>();
  std::vector<std::string> problems;

  // Which components run here.
  std::set<std::string> only(rt.options.only.begin(), rt.options.only.end());
  for (const auto& id : only) {
    if (!rt.graph.find_component(id)) {
      std::string ids;
      for (const auto& c : rt.graph.components) ids += (ids.empty() ? "" : ", ") + c.id;
      problems.push_back(rt.graph.source + ": --only: no component '" + id + "' in the graph (components: " + ids + ")");
    }
  }
  for (auto& [name, value] : rt.options.param_overrides) {
    const auto dot = name.find('.');
    const std::string id = name.substr(0, dot);
    auto it = std::find_if(rt.graph.components.begin(), rt.graph.components.end(),
                           [&](const ComponentConfig& c) { return c.id == id; });
    if (dot == std::string::npos || it == rt.graph.components.end()) {
      problems.push_back("--set " + name + ": expected COMPONENT.PARAM with a component id of the graph");
      continue;
    }
    try {
      it->params.set_from_text(name.substr(dot + 1), value);
    } catch (const ConfigError& e) {
      problems.push_back(std::string("--set: ") + e.what());
    }
  }

  // Every plugin must exist and match the ABI, also those run elsewhere.
  std::map<std::string, std::shared_ptr<PluginLibrary>> libraries;
  for (const auto& c : rt.graph.components) {
    try {
      libraries[c.id] = rt.catalog.load(c.plugin);
    } catch (const ConfigError& e) {
      problems.push_back(c.location + ": component '" + c.id + "': " + e.what());
    }
  }

  // Build the components of this process; each reads its parameters and declares its ports.
  for (const auto& c : rt.graph.components) {
    if (!only.empty() && !only.count(c.id)) continue;
    if (!libraries.count(c.id)) continue;
    auto inst = std::make_unique<Impl::Instance>();
    inst->config = &c;
    inst->library = libraries[c.id];
    inst->context = std::make_unique<ContextImpl>(rt, c, *rt.sink);
    try {
      // On a lowered thread for cpu_priority: threads the constructor starts inherit it.
      run_at_priority(
          c.cpu_priority, [&] { inst->component = inst->library->info().create(*inst->context); },
          [&](const std::string& failed) { warn_priority(*inst->context, "its constructor", failed); });
      if (inst->component == nullptr) throw ConfigError("the plugin returned no component");
    } catch (const ConfigError& e) {
      // Located errors (Params, the context, the component's own files) read
      // as they are; the others get the component's location and name.
      problems.push_back(!e.location().empty() ? std::string(e.what())
                                               : c.location + ": component '" + c.id + "': " + e.message());
      continue;
    } catch (const std::exception& e) {
      problems.push_back(c.location + ": component '" + c.id + "' (plugin " + c.plugin +
                         ") failed to construct: " + e.what());
      continue;
    }
    for (const auto& key : inst->context->params_.unread_keys()) {
      problems.push_back(inst->context->params_.location(key.substr(0, key.find_first_of(".["))) +
                         ": component '" + c.id + "': unknown parameter '" + key + "' for plugin " + c.plugin +
                         " (check the spelling; see the plugin's documentation)");
    }
    rt.instances.push_back(std::move(inst));
  }

  // Topic types: declared in `topics:`, else implied by the typed ports bound to them.
  std::map<std::string, std::pair<std::string, std::string>> topic_type;  // topic -> {type, where}
  for (const auto& t : rt.graph.topics) {
    if (!t.type_name.empty()) topic_type[t.name] = {t.type_name, t.location + " (topics:)"};
  }
  auto bind_check = [&](Impl::Instance& inst, const std::string& port, const std::string& type_name, bool raw,
                        bool is_input) {
    const auto& bindings = is_input ? inst.config->inputs : inst.config->outputs;
    auto b = std::find_if(bindings.begin(), bindings.end(), [&](const PortBinding& pb) { return pb.port == port; });
    if (b == bindings.end()) return;
    for (const auto& topic : b->topics) {
      if (raw || type_name.empty()) continue;
      auto it = topic_type.find(topic);
      if (it == topic_type.end()) {
        topic_type[topic] = {type_name, b->location + " (component '" + inst.config->id + "' port '" + port + "')"};
      } else if (it->second.first != type_name) {
        problems.push_back(b->location + ": component '" + inst.config->id + "': " + (is_input ? "input" : "output") +
                           " port '" + port + "' carries " + type_name + " but topic '" + topic + "' is " +
                           it->second.first + " (set at " + it->second.second +
                           "): bind the port to a topic of its type");
      }
    }
  };
  for (auto& inst : rt.instances) {
    for (const auto& o : inst->context->outputs_) bind_check(*inst, o->port_, o->type_name_, o->raw_, false);
    for (const auto& i : inst->context->inputs_) bind_check(*inst, i.port, i.type_name, i.raw, true);
  }

  // Every binding names a declared port; every declared input is bound.
  for (auto& inst : rt.instances) {
    auto& ctx = *inst->context;
    std::string in_ports, out_ports;
    for (const auto& i : ctx.inputs_) in_ports += (in_ports.empty() ? "" : ", ") + i.port;
    for (const auto& o : ctx.outputs_) out_ports += (out_ports.empty() ? "" : ", ") + o->port_;
    for (const auto& b : inst->config->inputs) {
      if (std::none_of(ctx.inputs_.begin(), ctx.inputs_.end(), [&](const InputDecl& i) { return i.port == b.port; })) {
        problems.push_back(b.location + ": component '" + inst->config->id + "' (plugin " + inst->config->plugin +
                           ") has no input port '" + b.port + "' (its inputs: " +
                           (in_ports.empty() ? "none" : in_ports) + ")");
      }
    }
    for (const auto& b : inst->config->outputs) {
      if (std::none_of(ctx.outputs_.begin(), ctx.outputs_.end(),
                       [&](const std::unique_ptr<ProxyOutput>& o) { return o->port_ == b.port; })) {
        problems.push_back(b.location + ": component '" + inst->config->id + "' (plugin " + inst->config->plugin +
                           ") has no output port '" + b.port + "' (its outputs: " +
                           (out_ports.empty() ? "none" : out_ports) + ")");
      }
    }
    for (const auto& i : ctx.inputs_) {
      if (std::none_of(inst->config->inputs.begin(), inst->config->inputs.end(),
                       [&](const PortBinding& b) { return b.port == i.port; })) {
        problems.push_back(inst->config->location + ": component '" + inst->config->id + "': input port '" + i.port +
                           "' is not bound: add `inputs: {" + i.port + ": TOPIC}`");
      }
    }
    for (auto& o : ctx.outputs_) {
      auto b = std::find_if(inst->config->outputs.begin(), inst->config->outputs.end(),
                            [&](const PortBinding& pb) { return pb.port == o->port_; });
      if (b != inst->config->outputs.end()) {
        o->topics_ = b->topics;
        o->bound_ = true;
      }
    }
    // Raw ports take their type from the topic.
    for (const auto* list : {&inst->config->inputs, &inst->config->outputs}) {
      for (const auto& b : *list) {
        for (const auto& topic : b.topics) {
          auto it = topic_type.find(topic);
          if (it != topic_type.end()) ctx.topic_types_[topic] = it->second.first;
        }
      }
    }
    auto raw_needs_type = [&](const std::string& port, const std::vector<PortBinding>& bindings) {
      for (const auto& b : bindings) {
        if (b.port != port) continue;
        for (const auto& topic : b.topics) {
          if (!ctx.topic_types_.count(topic)) {
            problems.push_back(b.location + ": component '" + inst->config->id + "': port '" + port +
                               "' is untyped and nothing gives topic '" + topic +
                               "' a type: declare it under topics: with a type");
          }
        }
      }
    };
    for (const auto& i : ctx.inputs_) {
      if (i.raw) raw_needs_type(i.port, inst->config->inputs);
    }
    for (const auto& o : ctx.outputs_) {
      if (o->raw_) raw_needs_type(o->port_, inst->config->outputs);
    }
    ctx.is_sink_ = ctx.outputs_.empty() && !ctx.inputs_.empty();
  }

  if (rt.graph.health.enabled) {
    const TopicConfig* t = rt.graph.find_topic(rt.graph.health.topic);
    if (t != nullptr && !t->type_name.empty() && t->type_name != "vg::ProcessHealth") {
      problems.push_back(t->location + ": topic '" + t->name + "' is the health topic (health.topic) and carries " +
                         "vg::ProcessHealth, not " + t->type_name +
                         ": give health another topic or switch it off (health: {enabled: false})");
    }
  }

  if (!problems.empty()) {
    std::string all;
    for (const auto& p : problems) all += (all.empty() ? "" : "\n") + p;
    rt.instances.clear();
    throw ConfigError(all);
  }
}

Runtime::~Runtime() { stop(); }

void Runtime::start() {
  Impl& rt = *impl_;
  if (rt.started) return;
  rt.started = true;
  install_fatal_signal_handler();
  rt.graph.transport.participant_name = "vacgrasp";
  rt.transport = make_transport(rt.graph.transport);
  // Writers first, so nothing a component publishes from start() is lost locally.
  for (auto& inst : rt.instances) {
    auto& ctx = *inst->context;
    for (auto& o : ctx.outputs_) {
      for (const auto& topic : o->topics_) {
        const std::string type = o->raw_ ? ctx.topic_types_[topic] : o->type_name_;
        o->writers_.push_back(rt.transport->create_writer(topic, type, rt.qos_for(topic)));
      }
      ctx.attach_clock(*o);
    }
  }
  if (rt.replay_clock) {
    rt.clock_reader = rt.transport->create_reader(rt.graph.clock.topic, MessageTraits<vg::Clock>::type_name(),
                                                  rt.qos_for(rt.graph.clock.topic),
                                                  [&rt](RawSample&& s) { rt.advance_clock_from(s.cdr); });
  }
  for (auto& inst : rt.instances) {
    auto& ctx = *inst->context;
    try {
      // As the constructor: threads start() starts (servers, sockets) inherit cpu_priority.
      run_at_priority(
          inst->config->cpu_priority, [&] { inst->component->start(); },
          [&](const std::string& failed) { warn_priority(ctx, "start()", failed); });
    } catch (const std::exception& e) {
      ctx.logger_.error("start() failed: " + std::string(e.what()) + " (contained; the component gets no samples)");
      continue;
    }
    ctx.executor_.start();
    for (auto& i : ctx.inputs_) {
      auto b = std::find_if(inst->config->inputs.begin(), inst->config->inputs.end(),
                            [&](const PortBinding& pb) { return pb.port == i.port; });
      for (const auto& topic : b->topics) {
        const QosSpec q = rt.qos_for(topic);
        const std::size_t capacity = lane_capacity(b->queue, q);
        const int lane = ctx.executor_.add_lane(capacity);
        const std::string type = i.raw ? ctx.topic_types_[topic] : i.type_name;
        ctx.readers_.push_back(ctx.make_reader(topic, type, q, lane, capacity, i.handler,
                                               "input '" + i.port + "' (topic " + topic + ")"));
      }
    }
  }
  if (rt.graph.health.enabled && !rt.instances.empty()) {
    try {
      rt.health = std::make_unique<Impl::HealthPublisher>(
          rt, rt.transport->create_writer(rt.graph.health.topic, "vg::ProcessHealth", rt.qos_for(rt.graph.health.topic)));
    } catch (const std::exception& e) {
      rt.sink->line("WARN ", "runtime", "no health reports on " + rt.graph.health.topic + ": " + e.what());
    }
  }
}

void Runtime::stop() {
  Impl& rt = *impl_;
  if (!rt.started || rt.stopped) return;
  rt.stopped = true;
  const Impl::StopWatchdog watchdog(rt, rt.options.stop_timeout_s.value_or(rt.graph.stop_timeout_s));
  rt.set_stop_phase("closing the health reports");
  rt.health.reset();  // its thread reads the instances
  rt.clock_reader.reset();
  // Executors before readers: a queued or running input callback takes its
  // sample from its reader (pull readers); a stopped executor refuses notices.
  for (auto& inst : rt.instances) {
    rt.set_stop_phase("waiting for the callback of component '" + inst->config->id + "' to return");
    inst->context->executor_.stop();
  }
  rt.set_stop_phase("closing the readers");
  for (auto& inst : rt.instances) {
    inst->context->readers_.clear();
    inst->context->dynamic_readers_.clear();
  }
  for (auto& inst : rt.instances) {
    rt.set_stop_phase("calling stop() of component '" + inst->config->id + "' (plugin " + inst->config->plugin + ")");
    try {
      inst->component->stop();
    } catch (const std::exception& e) {
      inst->context->logger_.error(std::string("stop() failed: ") + e.what());
    }
  }
  rt.set_stop_phase("destroying the components");
  rt.instances.clear();
  rt.set_stop_phase("closing the transport");
  rt.transport.reset();
  rt.sink->flush_suppressed();
}

std::string Runtime::run(const RunLimits& limits, const std::atomic<bool>& interrupted) {
  Impl& rt = *impl_;
  const auto begin = Clock::now();
  for (;;) {
    if (interrupted.load()) return "interrupted";
    if (rt.shutdown_requested.load()) {
      std::lock_guard<std::mutex> lock(rt.shutdown_mutex);
      return rt.shutdown_reason;
    }
    if (limits.max_samples > 0 && rt.sink_samples.load() >= limits.max_samples) {
      return "received " + std::to_string(rt.sink_samples.load()) + " samples (--max-samples)";
    }
    if (limits.duration_s > 0 &&
        std::chrono::duration<double>(Clock::now() - begin).count() >= limits.duration_s) {
      return "ran " + std::to_string(limits.duration_s) + " s (--duration)";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

std::uint64_t Runtime::sink_samples() const { return impl_->sink_samples.load(); }

std::vector<ComponentStats> Runtime::stats() const {
  std::vector<ComponentStats> out;
  for (const auto& inst : impl_->instances) {
    ComponentStats s;
    s.id = inst->config->id;
    s.delivered = inst->context->delivered_.load();
    s.dropped = inst->context->executor_.dropped();
    s.errors = inst->context->executor_.errors();
    out.push_back(s);
  }
  return out;
}

const Graph& Runtime::graph() const { return impl_->graph; }

}  // namespace vacgrasp
