#include "supervisor.hpp"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <ostream>

namespace vacgrasp::cli {

namespace {
// Children that ran this long before dying start the back-off afresh.
constexpr double kHealthyRunS = 30.0;

std::string status_text(int status) {
  if (WIFSIGNALED(status)) {
    const char* name = ::strsignal(WTERMSIG(status));
    return "was killed by signal " + std::to_string(WTERMSIG(status)) + " (" + (name ? name : "?") + ")";
  }
  return "exited with status " + std::to_string(WEXITSTATUS(status));
}
}  // namespace

Supervisor::Supervisor(std::vector<std::pair<std::string, std::vector<std::string>>> children, std::ostream& err)
    : err_(err) {
  for (auto& [id, argv] : children) {
    Child c;
    c.id = id;
    c.argv = std::move(argv);
    children_.push_back(std::move(c));
  }
}

Supervisor::~Supervisor() { stop(0); }

double Supervisor::backoff_s(int failures) {
  return std::min(30.0, 0.5 * std::pow(2.0, std::max(0, failures - 1)));
}

void Supervisor::say(const std::string& text) { err_ << "vacgrasp run: " << text << std::endl; }

void Supervisor::spawn(Child& c) {
  std::vector<char*> argv;
  for (auto& a : c.argv) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Between fork and exec only async-signal-safe calls. The child dies
    // with its supervisor (a kill -9 of `vacgrasp run` leaves no orphan).
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(1);
    ::execv("/proc/self/exe", argv.data());
    ::_exit(127);
  }
  c.pid = pid;
  c.started = std::chrono::steady_clock::now();
  if (pid < 0) {
    say("isolated component '" + c.id + "': cannot start a process: " + std::strerror(errno));
    c.restart_at = c.started + std::chrono::seconds(1);
    return;
  }
  say("isolated component '" + c.id + "' runs in process " + std::to_string(pid));
}

void Supervisor::start() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto& c : children_) spawn(c);
  thread_ = std::thread([this] { watch(); });
}

void Supervisor::reap(Child& c, int status) {
  const auto now = std::chrono::steady_clock::now();
  const double ran_s = std::chrono::duration<double>(now - c.started).count();
  c.pid = -1;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
    c.finished = true;
    say("isolated component '" + c.id + "' stopped by itself (status 0); not restarted");
    return;
  }
  c.consecutive_failures = ran_s >= kHealthyRunS ? 1 : c.consecutive_failures + 1;
  const double wait_s = backoff_s(c.consecutive_failures);
  char ran[32], wait[32];
  std::snprintf(ran, sizeof ran, "%.1f", ran_s);
  std::snprintf(wait, sizeof wait, "%.1f", wait_s);
  say("isolated component '" + c.id + "' " + status_text(status) + " after " + ran + " s; the others keep running;" +
      " restarting it in " + wait + " s (failure " + std::to_string(c.consecutive_failures) + " in a row)");
  c.restart_at = now + std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(wait_s));
}

void Supervisor::watch() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    for (auto& c : children_) {
      if (c.pid > 0) {
        int status = 0;
        if (::waitpid(c.pid, &status, WNOHANG) == c.pid) reap(c, status);
      } else if (!c.finished && std::chrono::steady_clock::now() >= c.restart_at) {
        c.restarts++;
        spawn(c);
      }
    }
    cv_.wait_for(lock, std::chrono::milliseconds(50), [this] { return stopping_; });
  }
}

bool Supervisor::stop(double timeout_s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) return true;
    stopping_ = true;
  }
  cv_.notify_all();
  if (thread_.joinable()) thread_.join();
  bool clean = true;
  for (auto& c : children_) {
    if (c.pid > 0) ::kill(c.pid, SIGTERM);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  for (auto& c : children_) {
    while (c.pid > 0) {
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) == c.pid) {
        if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0)) {
          say("isolated component '" + c.id + "' " + status_text(status) + " while stopping");
        }
        // Its own stop timeout (a stuck component) makes the whole run's status 4 too.
        if (WIFEXITED(status) && WEXITSTATUS(status) == 4) clean = false;
        c.pid = -1;
      } else if (std::chrono::steady_clock::now() >= deadline) {
        say("isolated component '" + c.id + "' (process " + std::to_string(c.pid) + ") did not exit within " +
            std::to_string(timeout_s) + " s of SIGTERM; killed");
        ::kill(c.pid, SIGKILL);
        ::waitpid(c.pid, &status, 0);
        c.pid = -1;
        clean = false;
      } else {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
    }
  }
  return clean;
}

std::string Supervisor::summary() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string s;
  for (const auto& c : children_) {
    s += "  " + c.id + ": isolated, restarted " + std::to_string(c.restarts) + " time" + (c.restarts == 1 ? "" : "s") + "\n";
  }
  return s;
}

}  // namespace vacgrasp::cli
