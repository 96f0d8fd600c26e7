// MCAP reader: summary-based indexed reading, a linear scan, and recovery of
// files whose writer died. Memory stays bounded: one record, or the chunks
// that overlap in time, at a time. Every error is an McapError naming the
// byte offset and what was wrong.
#pragma once

#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <queue>
#include <string>
#include <vector>

#include <vacgrasp/mcap/records.hpp>
#include <vacgrasp/mcap/writer.hpp>

namespace vacgrasp::mcap {

// What a linear scan saw. Every callback is optional.
struct ScanCallbacks {
  std::function<void(const Header&)> on_header;
  std::function<void(const Schema&)> on_schema;
  std::function<void(const Channel&)> on_channel;
  std::function<void(const Message&)> on_message;
  std::function<void(const Attachment&)> on_attachment;
  std::function<void(const Metadata&)> on_metadata;
  // Every top-level record: opcode, file offset, whole record length.
  std::function<void(std::uint8_t, std::uint64_t, std::uint64_t)> on_record;
  // A complete chunk: compression name, compressed and uncompressed size.
  std::function<void(const std::string&, std::uint64_t, std::uint64_t)> on_chunk;
};

struct ScanResult {
  bool clean = true;              // no error anywhere, DataEnd and Footer seen
  bool reached_data_end = false;
  std::uint64_t end_offset = 0;   // where reading stopped
  std::uint64_t chunks = 0;       // complete chunks whose messages were delivered
  std::uint64_t skipped_chunks = 0;  // corrupt chunks skipped (tolerant mode)
  std::uint64_t messages = 0;
  std::uint64_t dropped_messages = 0;  // messages of an unknown channel (tolerant mode)
  std::vector<std::string> problems;  // each names an offset
};

// Reads every record from the start. Strict: throws McapError at the first
// problem. Tolerant: skips corrupt chunks, stops at the first record that is
// truncated or unreadable, and reports what it did in ScanResult. A chunk's
// messages are delivered only after the whole chunk checked out.
ScanResult scan_file(const std::string& path, const ScanCallbacks& callbacks, bool tolerant = false);

struct ReadOptions {
  std::vector<std::string> topics;  // empty: every topic
  std::uint64_t start_time_ns = 0;
  std::uint64_t end_time_ns = std::numeric_limits<std::uint64_t>::max();  // inclusive
};

class Reader;

// Pull iterator over messages. With chunk indexes that cover every message of
// the file (checked when the Reader opens it): log-time order, loading only
// the chunks needed. Otherwise: every message in file order.
class MessageIterator {
 public:
  MessageIterator(MessageIterator&&) noexcept;
  MessageIterator& operator=(MessageIterator&&) noexcept;
  ~MessageIterator();
  // False at the end. Throws McapError on a bad chunk.
  bool next(Message& out);

 private:
  friend class Reader;
  struct State;
  explicit MessageIterator(std::unique_ptr<State> state);
  std::unique_ptr<State> state_;
};

class Reader {
 public:
  // Checks the magic and reads the footer and the summary when present.
  explicit Reader(const std::string& path);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& path() const { return path_; }
  std::uint64_t file_size() const { return file_size_; }
  const Header& header() const { return header_; }
  // False for a file whose writer died (no footer) or that was written
  // without one; the schemas and channels then come from a linear scan (as
  // they do when a summary holds only some of them).
  bool has_summary() const { return has_summary_; }
  // True when messages() gives log-time order (chunk indexes cover every message).
  bool log_time_ordered() const { return indexed_; }
  const std::map<std::uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<std::uint16_t, Channel>& channels() const { return channels_; }
  const std::optional<Statistics>& statistics() const { return statistics_; }
  const std::vector<ChunkIndex>& chunk_indexes() const { return chunk_indexes_; }
  const std::vector<AttachmentIndex>& attachment_indexes() const { return attachment_indexes_; }
  const std::vector<MetadataIndex>& metadata_indexes() const { return metadata_indexes_; }
  // Schema of a channel, or nullptr (schema id 0 or unknown).
  const Schema* schema_of(const Channel& channel) const;

  MessageIterator messages(const ReadOptions& options = {}) const;
  Attachment read_attachment(const AttachmentIndex& index) const;
  Metadata read_metadata(const MetadataIndex& index) const;
  // The chunk's records, decompressed and CRC-checked.
  std::vector<std::uint8_t> read_chunk_records(const ChunkIndex& index) const;
  // The MessageIndex records after a chunk: channel -> (log time, offset in the chunk records).
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> read_message_indexes(
      const ChunkIndex& index) const;
  // `size` bytes at `offset`, bounds-checked against the file size.
  std::vector<std::uint8_t> read_at(std::uint64_t offset, std::uint64_t size, const char* what) const;

 private:
  void read_summary(const Footer& footer);

  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t file_size_ = 0;
  Header header_;
  bool has_summary_ = false;
  bool indexed_ = false;  // log-time order through the chunk indexes is complete
  std::map<std::uint16_t, Schema> schemas_;
  std::map<std::uint16_t, Channel> channels_;
  std::optional<Statistics> statistics_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
};

struct RecoverReport {
  std::uint64_t messages = 0;
  std::uint64_t chunks = 0;
  std::uint64_t skipped_chunks = 0;
  std::uint64_t dropped_messages = 0;  // of unknown channels, or not decoding against their schema
  std::uint64_t attachments = 0;
  std::uint64_t metadata = 0;
  std::uint64_t input_bytes_used = 0;  // where the readable data ended
  bool input_was_clean = false;
  std::vector<std::string> problems;  // the first 100
};

// Reads `input` tolerantly (see scan_file) and writes every schema, channel,
// attachment, metadata and every message of every complete chunk to a new,
// valid file `output` (with summary). Throws McapError only when `input` is
// not an MCAP file at all or `output` cannot be written.
RecoverReport recover_file(const std::string& input, const std::string& output, WriterOptions options = {});

}  // namespace vacgrasp::mcap
