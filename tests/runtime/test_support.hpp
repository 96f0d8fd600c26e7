// Helpers shared by the runtime tests: temporary folders, graph files, and
// running the real `vacgrasp` executable as a separate process.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace vacgrasp {
namespace testing {

namespace fs = std::filesystem;

// A fresh folder under the build tree's tmp, removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = fs::path(VACGRASP_TEST_TMP) / (name + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name)) << text;
    return file(name);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

inline std::string read_file(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::vector<std::string> read_lines(const std::string& path) {
  std::vector<std::string> lines;
  std::ifstream in(path);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

// A CDR-looking sample of `bytes` bytes (little-endian encapsulation header)
// whose 5th byte is `tag`, so that a reader can tell samples apart.
inline std::vector<std::uint8_t> tagged_cdr_sample(std::size_t bytes, std::uint8_t tag) {
  std::vector<std::uint8_t> cdr(bytes, 0x5a);
  cdr[0] = 0;
  cdr[1] = 1;  // CDR little endian
  cdr[2] = cdr[3] = 0;
  cdr[4] = tag;
  return cdr;
}

// Polls `done` every 10 ms until it holds (true) or `timeout` passes (false).
template <class Done>
bool wait_until(Done done, std::chrono::milliseconds timeout = std::chrono::seconds(20)) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

// The DDS header of a test graph: a private domain, loopback only.
inline std::string dds_header(int domain_id) {
  return "dds: {domain_id: " + std::to_string(domain_id) +
         ", interfaces: [127.0.0.1], initial_peers: [127.0.0.1]}\n"
         "plugin_path: [" VACGRASP_TEST_PLUGIN_DIR "]\n";
}

// test_source -> /raw -> test_relay -> /relayed -> test_sink (which writes the
// sequence numbers it gets to `seq_file`), for running halves in processes.
inline std::string pipeline_graph(int domain, const std::string& seq_file, int count, double rate_hz = 50,
                                  const std::string& durability = "volatile") {
  const std::string qos = "qos: {reliability: reliable, durability: " + durability + ", depth: 10}";
  return dds_header(domain) +
         "topics:\n"
         "  - {name: /raw, type: PointCloud, " + qos + "}\n"
         "  - {name: /relayed, type: PointCloud, " + qos + "}\n"
         "components:\n"
         "  - {id: src, plugin: test_source, params: {count: " + std::to_string(count) +
         ", rate_hz: " + std::to_string(rate_hz) + "}, outputs: {out: /raw}}\n"
         "  - {id: relay, plugin: test_relay, inputs: {in: /raw}, outputs: {out: /relayed}}\n"
         "  - {id: sink, plugin: test_sink, params: {output_file: " + seq_file + "}, inputs: {in: /relayed}}\n";
}

struct ProcessResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};

// Runs a command line through the shell, capturing its output.
inline ProcessResult run_process(const std::string& command) {
  ProcessResult r;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.output.append(buf, n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

struct SplitProcessResult {
  int exit_code = -1;
  std::string out;  // stdout alone
  std::string err;  // stderr alone
};

// Runs a command line through the shell with stdout and stderr captured apart.
// For parsing what a process prints on stdout: with `2>&1` a log line written
// on another thread can land in the middle of a printed line.
inline SplitProcessResult run_process_split(const std::string& command) {
  SplitProcessResult r;
  char err_path[] = "/tmp/vacgrasp_stderr_XXXXXX";
  const int err_fd = ::mkstemp(err_path);
  if (err_fd < 0) return r;
  ::close(err_fd);
  FILE* pipe = ::popen((command + " 2>" + err_path).c_str(), "r");
  if (pipe != nullptr) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, pipe)) > 0) r.out.append(buf, n);
    const int status = ::pclose(pipe);
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }
  r.err = read_file(err_path);
  ::unlink(err_path);
  return r;
}

// A process started in the background; its output goes to a file.
class BackgroundProcess {
 public:
  BackgroundProcess(const std::string& command, const std::string& log_file) : log_(log_file) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const std::string full = "exec " + command + " > " + log_file + " 2>&1";
      ::execl("/bin/sh", "sh", "-c", full.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
  }
  ~BackgroundProcess() {
    if (pid_ > 0 && !waited_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  void signal(int sig) { ::kill(pid_, sig); }
  // Waits up to `timeout_s`; returns the exit code, or -1 if it had to be killed.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    int status = 0;
    while (std::chrono::steady_clock::now() < end) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        waited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    ::kill(pid_, SIGKILL);
    ::waitpid(pid_, &status, 0);
    waited_ = true;
    return -1;
  }
  std::string output() const { return read_file(log_); }

 private:
  pid_t pid_ = -1;
  bool waited_ = false;
  std::string log_;
};

// The executable under test. VACGRASP_TEST_EXE, when set, names another one, so that a
// test can be run against an older build's binary (docs/reliability.md: how each fix of
// issue 14 was shown failing before it); unset, the build's own.
inline std::string vacgrasp_exe() {
  const char* other = std::getenv("VACGRASP_TEST_EXE");
  return other != nullptr && *other != '\0' ? std::string(other) : std::string(VACGRASP_EXE);
}

}  // namespace testing
}  // namespace vacgrasp
