// Isolated components (`isolate: true` in the graph): `vacgrasp run` starts
// each in a child process of its own (`vacgrasp run GRAPH --only ID
// --isolated-child`, the same options) and restarts it with a back-off when it
// dies, so a crash (segfault, abort) takes no other component down. The
// children reach the rest of the graph over its DDS transport.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <iosfwd>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace vacgrasp::cli {

class Supervisor {
 public:
  // `argv_for(id)`: the child's command line (argv[0] is the executable).
  Supervisor(std::vector<std::pair<std::string, std::vector<std::string>>> children, std::ostream& err);
  ~Supervisor();
  Supervisor(const Supervisor&) = delete;
  Supervisor& operator=(const Supervisor&) = delete;

  // Starts every child and the thread that watches them.
  void start();
  // SIGTERM to every child, then up to `timeout_s` for them to exit; the rest
  // are killed (SIGKILL) and named. Returns false when one had to be killed
  // or reported its own stop timeout (status 4); a child that crashed while
  // stopping is named but does not make the stop unclean.
  bool stop(double timeout_s);

  // Restarts so far, per child (for the stop summary).
  std::string summary() const;

  // The back-off before restart number `failures` (1, 2, ...): 0.5 s doubling, at most 30 s.
  static double backoff_s(int failures);

 private:
  struct Child {
    std::string id;
    std::vector<std::string> argv;
    pid_t pid = -1;
    std::chrono::steady_clock::time_point started;
    std::chrono::steady_clock::time_point restart_at;
    int consecutive_failures = 0;
    int restarts = 0;
    bool finished = false;  // exited with status 0 (it stopped by itself): not restarted
  };
  void spawn(Child& c);
  void watch();
  void reap(Child& c, int status);
  void say(const std::string& text);

  std::vector<Child> children_;
  std::ostream& err_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  bool stopping_ = false;
  std::thread thread_;
};

}  // namespace vacgrasp::cli
