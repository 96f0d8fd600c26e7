// The recorder's logic without DDS: topic selection, lossless writing of the
// exact CDR bytes, per-topic counts, file splitting and snapshot mode. The
// recorder component (components/recorder) feeds it samples from DDS; tests
// and the `vacgrasp record` CLI use the same option struct.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include <vacgrasp/mcap/writer.hpp>

namespace vacgrasp::idl {
class Definitions;
struct StructDef;
}  // namespace vacgrasp::idl

namespace vacgrasp::mcap {

// A condition on the samples of one message type, checked through its schema
// (no type is known to this library): the enum field `enum_field` reads the
// enumerator `enum_value`, or the integer field `nonzero_field` is not 0.
// Either field may be empty; dotted names reach nested fields ("header.seq").
struct SnapshotTrigger {
  std::string type_name;      // e.g. "vg::VacuumStatus"
  std::string enum_field;     // e.g. "state"
  std::string enum_value;     // e.g. "GRIPPER_FAULT"
  std::string nonzero_field;  // e.g. "fault_code"
  std::string reason;         // written with the snapshot, e.g. "VacuumStatus fault"
};

struct RecorderOptions {
  std::string output = "recording.mcap";  // with split: output_000.mcap, output_001.mcap ...
  std::vector<std::string> topics;        // exact topic names
  bool all = false;                       // every discovered topic
  std::string exclude;                    // ECMAScript regex; matching topics are never recorded
  WriterOptions writer;                   // compression, chunk size, flush interval (crash safety)
  SplitOptions split;                     // by size and/or duration
  // Snapshot mode (> 0): keep the last snapshot_s seconds in memory only and
  // write them to output_snapshot_<time>.mcap when triggered.
  double snapshot_s = 0;
  std::uint64_t snapshot_max_bytes = 1ull << 30;
  // In snapshot mode, the samples that write a snapshot (none by default: the
  // recorder component adds the gripper-fault trigger). A trigger fires when
  // its condition begins: the first matching sample on its topic, or one whose
  // watched fields differ from the topic's previous sample (a gripper
  // publishing a held FAULT periodically triggers once, not at every sample).
  std::vector<SnapshotTrigger> snapshot_triggers;

  // Throws McapError naming the bad field (`exclude: invalid regex ...`).
  void validate() const;
  bool selects(const std::string& topic) const;  // name list / all, minus exclude
};

struct TopicCounts {
  std::string topic;
  std::string type_name;
  std::uint64_t received = 0;  // samples handed to the recorder
  std::uint64_t written = 0;   // messages in the output file(s)
  std::uint64_t lost = 0;      // gaps in header.seq: samples the recorder never saw
};

class RecorderCore {
 public:
  // `schema_for(type_name)` returns the omgidl text of a type (with its
  // includes inlined); it may throw for an unknown type.
  RecorderCore(RecorderOptions options, std::function<std::string(const std::string&)> schema_for);
  ~RecorderCore();
  RecorderCore(const RecorderCore&) = delete;
  RecorderCore& operator=(const RecorderCore&) = delete;

  // Attachments (graph YAML, cell config) go into every output file.
  void add_attachment(const std::string& name, const std::string& media_type, const std::string& data);
  // Declares a topic before its first sample (so its channel exists even if
  // nothing arrives). `qos` is "key=value key=value", stored in channel metadata.
  void add_topic(const std::string& topic, const std::string& type_name, const std::string& qos);
  // One sample as it came off the wire. Times in ns since the epoch
  // (receive time is the MCAP log time). Returns false when not selected.
  bool on_sample(const std::string& topic, const std::string& type_name, const std::uint8_t* cdr, std::size_t size,
                 std::int64_t receive_time_ns, std::int64_t source_time_ns);
  // Closes chunks older than the flush interval; call it periodically.
  void poll();
  // Snapshot mode: writes the buffer to a new file and returns its path
  // ("" when the buffer is empty). Continuous mode: flushes, returns "".
  std::string trigger_snapshot(const std::string& reason);
  // The reason of the first trigger that fired since the last call, in snapshot
  // mode ("" when none fired); clears it.
  std::string take_snapshot_trigger();
  void close();
  // A write error (disk full, file size limit) stops the recording for good:
  // on_sample, poll, trigger_snapshot and close throw McapError once with
  // failure(); the file is cut back to its last complete chunk and closed
  // there (Writer::abandon); later samples are counted, not written.
  bool failed() const { return failed_; }
  const std::string& failure() const { return failure_; }
  // Messages lost to the failure: handed to the writer but not in a complete
  // chunk, plus every selected sample that came after it.
  std::uint64_t lost_by_failure() const;

  std::vector<TopicCounts> counts() const;
  std::string counts_text() const;  // one line per topic
  std::vector<std::string> files() const;
  const RecorderOptions& options() const { return options_; }

 private:
  struct Topic;
  bool selected(const std::string& topic);
  Topic& topic_for(const std::string& topic, const std::string& type_name, const std::string& qos);
  void write_snapshot_file(const std::string& path);
  static KeyValueMap qos_metadata(const std::string& qos);

  RecorderOptions options_;
  std::function<std::string(const std::string&)> schema_for_;
  std::optional<std::regex> exclude_;
  std::unique_ptr<RotatingWriter> writer_;
  std::map<std::string, std::unique_ptr<Topic>> topics_;
  std::map<std::string, std::string> topic_qos_;
  std::map<std::string, bool> selection_;
  std::map<std::string, std::uint16_t> schema_ids_;
  std::vector<Attachment> attachments_;
  std::vector<std::string> snapshot_files_;
  std::string trigger_pending_;  // reason of a fired trigger, "" when none
  bool closed_ = false;
  std::string fail(const McapError& e);  // returns failure()
  bool failed_ = false;
  std::string failure_;
  std::uint64_t accepted_ = 0;               // messages handed to the writer
  std::uint64_t kept_ = 0;                   // of them, in complete chunks when it failed
  std::uint64_t refused_after_failure_ = 0;  // selected samples that came after
  std::uint32_t next_channel_id_ = 1;
  std::uint32_t next_schema_id_ = 1;

  struct Buffered {
    std::uint16_t channel_id;
    std::uint32_t sequence;
    std::uint64_t log_time_ns;
    std::uint64_t publish_time_ns;
    std::vector<std::uint8_t> data;
  };
  std::deque<Buffered> ring_;
  std::uint64_t ring_bytes_ = 0;
};

}  // namespace vacgrasp::mcap
