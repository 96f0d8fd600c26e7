// recorder: writes DDS topics losslessly to MCAP (exact CDR bytes off the wire).
//
// Input ports:
//   topics (any type, optional)  topics bound in the graph are recorded too
// Parameters (names match vacgrasp::mcap::RecorderOptions):
//   output             file (default recording.mcap); with split: output_000.mcap ...
//   topics             list of topic names to record
//   all                record every discovered topic (default false)
//   exclude            ECMAScript regex of topics never recorded
//   compression        none | zstd | lz4 (default none)
//   chunk_size_kib     chunk size (default 4096)
//   flush_interval_ms  a chunk is on disk at most this long after its first message (default 500)
//   split_size_mb      start a new file past this size (default 0: off)
//   split_duration_s   start a new file after this much recorded time (default 0: off)
//   snapshot_s         > 0: snapshot mode, keep the last N seconds in memory and
//                      write them on trigger (VacuumStatus fault, SIGUSR1)
//   snapshot_max_mb    memory cap of the snapshot buffer (default 1024)
//   snapshot_on_fault  trigger on a VacuumStatus fault (default true)
//   attachments        files stored as attachments (the cell config, ...)
//   attach_graph       store the graph this recorder runs in as graph.yaml (default true)
//   stats_period_s     log per-topic counts this often (default 5; 0: only at the end)
//   discovery_period_s look for new topics this often (default 0.5)
//   control_fifo       snapshot mode: the FIFO `vacgrasp bag snapshot OUTPUT` writes to (default:
//                      output + ".ctl"; "" for none). Only a live recorder holds it open, so a
//                      leftover of a killed recorder is detected, and no other process is signalled.
//   pid_file           write the process id here (default: none; `bag snapshot` no longer reads it)
//   shutdown_on_error  a write error (disk full) stops the whole process, not only the recording
//                      (default false; `vacgrasp record` sets it and then exits with status 1)
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstring>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>

#include <vacgrasp/component.hpp>
#include <vacgrasp/config_file.hpp>
#include <vacgrasp/recording/recorder.hpp>

namespace {

using vacgrasp::Bounds;
namespace mcap = vacgrasp::mcap;

// A signal handler can only touch a lock-free atomic of static storage; the
// component polls it from its timer. This is the one global of the plugin.
std::atomic<int> g_snapshot_signals{0};
extern "C" void on_sigusr1(int) { g_snapshot_signals.fetch_add(1, std::memory_order_relaxed); }

// Bounded and regular files only (libs/params): an attached file of
// /dev/zero must not fill memory.
std::string read_file(const std::string& path) { return vacgrasp::read_config_file(path); }

std::string media_type_of(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") return "application/yaml";
  if (ext == ".json") return "application/json";
  if (ext == ".idl" || ext == ".txt" || ext == ".md") return "text/plain";
  return "application/octet-stream";
}

class Recorder : public vacgrasp::Component {
 public:
  explicit Recorder(vacgrasp::Context& ctx) : ctx_(ctx) {
    const auto& p = ctx.params();
    mcap::RecorderOptions o;
    o.output = p.get_string("output", "recording.mcap");
    o.topics = p.get_strings("topics", {});
    o.all = p.get_bool("all", false);
    o.exclude = p.get_string("exclude", "");
    try {
      o.writer.compression = mcap::parse_compression(p.get_string("compression", "none"));
    } catch (const mcap::McapError& e) {
      p.fail("compression", e.what());
    }
    o.writer.chunk_size_bytes = static_cast<std::uint64_t>(p.get_int("chunk_size_kib", 4096, Bounds{1, 1 << 20})) * 1024;
    o.writer.flush_interval_ms = p.get_int("flush_interval_ms", 500, Bounds{0, 60000});
    o.split.max_file_bytes = static_cast<std::uint64_t>(p.get_double("split_size_mb", 0, Bounds::non_negative()) * 1e6);
    o.split.max_duration_ns = static_cast<std::int64_t>(p.get_double("split_duration_s", 0, Bounds::non_negative()) * 1e9);
    o.snapshot_s = p.get_double("snapshot_s", 0, Bounds::non_negative());
    o.snapshot_max_bytes = static_cast<std::uint64_t>(p.get_double("snapshot_max_mb", 1024, Bounds::positive()) * 1e6);
    if (p.get_bool("snapshot_on_fault", true)) {
      // The cell's fault: a gripper status in FAULT or with a fault code
      // (idl/VacuumStatus.idl). The recording library knows no message type.
      o.snapshot_triggers.push_back({"vg::VacuumStatus", "state", "GRIPPER_FAULT", "fault_code", "VacuumStatus fault"});
    }
    stats_period_s_ = p.get_double("stats_period_s", 5, Bounds::non_negative());
    const double discovery_period_s = p.get_double("discovery_period_s", 0.5, Bounds::positive());
    pid_file_ = p.get_string("pid_file", "");
    control_fifo_ = p.get_string("control_fifo", o.snapshot_s > 0 ? o.output + ".ctl" : "");
    bound_ = ctx.bound_topics("topics");
    if (!bound_.empty()) {
      // Topics bound in the graph count as named topics.
      for (const auto& t : bound_) o.topics.push_back(t.name);
    }
    try {
      o.validate();
    } catch (const mcap::McapError& e) {
      const std::string what = e.what();
      const std::string field = what.substr(0, what.find(':'));
      p.fail(field == "topics" || field == "exclude" || field == "output" || field == "snapshot_s" ? field : "output", what);
    }
    std::vector<std::pair<std::string, std::string>> attachments;
    for (const auto& path : p.get_strings("attachments", {})) {
      try {
        attachments.emplace_back(path, read_file(path));
      } catch (const std::exception& e) {
        p.fail("attachments", e.what());
      }
    }
    // The file is created in start(), not here: a graph that is only checked
    // (`vacgrasp graph --check`), or refused for another component's mistake,
    // must not create or truncate a recording.
    const std::filesystem::path folder = std::filesystem::absolute(o.output).parent_path();
    if (std::error_code ec; !std::filesystem::is_directory(folder, ec)) {
      p.fail("output", "folder " + folder.string() + " does not exist");
    } else if (::access(folder.c_str(), W_OK) != 0) {
      p.fail("output", "folder " + folder.string() + " is not writable");
    }
    options_ = o;
    attachments_ = std::move(attachments);
    attach_graph_ = p.get_bool("attach_graph", true);
    shutdown_on_error_ = p.get_bool("shutdown_on_error", false);
    if (!bound_.empty()) {
      ctx.raw_input("topics", [this](const vacgrasp::RawSample& s) { record(s); });
      for (const auto& t : bound_) subscribed_.insert(t.name);
    }
    ctx.every(discovery_period_s, [this] { discover(); });
    ctx.every(0.1, [this] { tick(); });
  }

  void start() override {
    try {
      core_ = std::make_unique<mcap::RecorderCore>(options_, [](const std::string& type) {
        return vacgrasp::message_schema_idl(type);
      });
      for (const auto& [path, data] : attachments_)
        core_->add_attachment(std::filesystem::path(path).filename().string(), media_type_of(path), data);
      if (attach_graph_ && !ctx_.graph_yaml().empty()) core_->add_attachment("graph.yaml", "application/yaml", ctx_.graph_yaml());
      for (const auto& t : bound_) core_->add_topic(t.name, t.type_name, t.qos);
    } catch (const std::exception& e) {
      // Not even the file's start fits (or it cannot be created): nothing will be recorded.
      core_.reset();
      if (shutdown_on_error_) ctx_.request_shutdown(std::string("recording failed: ") + e.what());
      throw;
    }
    if (core_->options().snapshot_s > 0) {
      struct sigaction sa {};
      sa.sa_handler = on_sigusr1;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESTART;
      sigaction(SIGUSR1, &sa, &previous_sigusr1_);
      handler_installed_ = true;
    }
    if (!pid_file_.empty()) std::ofstream(pid_file_) << ::getpid() << "\n";
    if (!control_fifo_.empty()) open_control_fifo();
    discover();
    ctx_.log().info(std::string(core_->options().snapshot_s > 0 ? "snapshot mode (" +
                                                                      std::to_string(core_->options().snapshot_s) + " s)"
                                                                : "recording") +
                    " to " + core_->options().output);
  }

  void stop() override {
    if (!core_) return;  // start() failed
    // The handler lives in this plugin: never leave it installed after it may be unloaded.
    if (handler_installed_) sigaction(SIGUSR1, &previous_sigusr1_, nullptr);
    handler_installed_ = false;
    const bool failed_before = core_->failed();
    try {
      core_->close();
    } catch (const mcap::McapError& e) {
      ctx_.log().error(std::string("recording failed while closing: ") + e.what());
    }
    if (core_->failed()) {
      ctx_.log().error(std::to_string(core_->lost_by_failure()) + " messages lost to the write failure" +
                       (failed_before ? " (those not in a complete chunk, and every one after it)" : ""));
    }
    if (!pid_file_.empty()) std::filesystem::remove(pid_file_);
    if (control_fd_ >= 0) {
      ::close(control_fd_);
      control_fd_ = -1;
      ::unlink(control_fifo_.c_str());
    }
    ctx_.log().info("final counts:\n" + core_->counts_text() + "files: " + join(core_->files()));
    std::uint64_t lost = 0;
    for (const auto& c : core_->counts()) lost += c.lost;
    if (lost) ctx_.log().warn(std::to_string(lost) + " samples lost upstream (gaps in header.seq)");
  }

 private:
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }

  void record(const vacgrasp::RawSample& s) {
    try {
      core_->on_sample(s.topic, s.type_name, s.cdr.data(), s.cdr.size(), s.receive_time_ns, s.source_time_ns);
    } catch (const mcap::McapError& e) {
      failed(e);
    }
  }

  // A write failure (disk full) is said once, loud: the core has closed the
  // file at its last complete chunk and counts what comes after; the runtime
  // logs this throw. With shutdown_on_error the process stops too.
  [[noreturn]] void failed(const mcap::McapError& e) {
    if (core_->failed() && shutdown_on_error_) ctx_.request_shutdown(std::string("recording failed: ") + e.what());
    throw std::runtime_error(std::string("recording failed: ") + e.what());
  }

  void discover() {
    for (const auto& t : ctx_.discovered_topics()) {
      if (subscribed_.count(t.name) || t.type_name.empty() || !core_->options().selects(t.name)) continue;
      subscribed_.insert(t.name);
      try {
        core_->add_topic(t.name, t.type_name, t.qos);
      } catch (const mcap::McapError& e) {
        if (core_->failed()) failed(e);  // the file's write failed: not this topic's fault
        ctx_.log().warn("not recording " + t.name + " (" + t.type_name + "): " + e.what());
        continue;
      } catch (const std::exception& e) {
        ctx_.log().warn("not recording " + t.name + " (" + t.type_name + "): " + e.what());
        continue;
      }
      ctx_.subscribe_raw(t.name, t.type_name, [this](const vacgrasp::RawSample& s) { record(s); });
      ctx_.log().info("recording " + t.name + " (" + t.type_name + ")");
    }
  }

  void tick() {
    try {
      core_->poll();
    } catch (const mcap::McapError& e) {
      failed(e);
    }
    const int signals = g_snapshot_signals.exchange(0);
    if (control_fd_ >= 0) {
      char buf[256];
      ssize_t n;
      bool asked = false;
      while ((n = ::read(control_fd_, buf, sizeof buf)) > 0) {
        asked = asked || std::string(buf, static_cast<std::size_t>(n)).find("snapshot") != std::string::npos;
      }
      if (asked) snapshot("vacgrasp bag snapshot");
    }
    if (signals > 0) snapshot("SIGUSR1");
    if (const std::string reason = core_->take_snapshot_trigger(); !reason.empty()) snapshot(reason);
    if (stats_period_s_ > 0) {
      const auto now = std::chrono::steady_clock::now();
      if (now - last_stats_ >= std::chrono::duration<double>(stats_period_s_)) {
        last_stats_ = now;
        const std::string text = core_->counts_text();
        if (!text.empty()) ctx_.log().info("counts:\n" + text);
      }
    }
  }

  void snapshot(const std::string& reason) {
    std::string file;
    try {
      file = core_->trigger_snapshot(reason);
    } catch (const mcap::McapError& e) {
      failed(e);
    }
    if (!file.empty()) ctx_.log().info("snapshot (" + reason + ") written to " + file);
  }

  vacgrasp::Context& ctx_;
  mcap::RecorderOptions options_;
  std::vector<std::pair<std::string, std::string>> attachments_;  // {path, contents}
  bool attach_graph_ = true;
  bool shutdown_on_error_ = false;
  std::unique_ptr<mcap::RecorderCore> core_;  // from start()
  std::vector<vacgrasp::TopicInfo> bound_;
  std::set<std::string> subscribed_;
  double stats_period_s_ = 5;
  std::chrono::steady_clock::time_point last_stats_ = std::chrono::steady_clock::now();
  std::string pid_file_;
  std::string control_fifo_;
  int control_fd_ = -1;  // the control FIFO, open for reading while recording

  // A FIFO beside the file: `bag snapshot` opens it for writing, which only
  // succeeds while a process has it open for reading (this recorder), so a
  // leftover of a recorder killed with -9 is refused there, and no process is
  // ever signalled by a pid read from a file.
  void open_control_fifo() {
    struct stat st {};
    if (::lstat(control_fifo_.c_str(), &st) == 0) {
      if (!S_ISFIFO(st.st_mode)) {
        throw std::runtime_error("control_fifo: " + control_fifo_ + " exists and is not a FIFO: not touching it");
      }
      const int probe = ::open(control_fifo_.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
      if (probe >= 0) {
        ::close(probe);
        throw std::runtime_error("control_fifo: " + control_fifo_ + " is held by another live recorder");
      }
      ::unlink(control_fifo_.c_str());  // the leftover of a recorder that died
    }
    if (::mkfifo(control_fifo_.c_str(), 0600) != 0) {
      throw std::runtime_error("control_fifo: cannot create " + control_fifo_ + ": " + std::strerror(errno));
    }
    control_fd_ = ::open(control_fifo_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (control_fd_ < 0) {
      throw std::runtime_error("control_fifo: cannot open " + control_fifo_ + ": " + std::strerror(errno));
    }
  }
  struct sigaction previous_sigusr1_ {};
  bool handler_installed_ = false;
};

}  // namespace

VACGRASP_PLUGIN(Recorder, "recorder", "Records DDS topics losslessly to MCAP (exact CDR, QoS, attachments, snapshots)")
