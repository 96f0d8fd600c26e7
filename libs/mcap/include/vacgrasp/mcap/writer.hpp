// MCAP writer: chunked, indexed, with a summary; and a rotating writer that
// splits a recording into several files without losing a message.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include <vacgrasp/mcap/records.hpp>

namespace vacgrasp::mcap {

struct WriterOptions {
  std::string profile;                    // "" : our schemas are omgidl, not a ROS profile
  std::string library = "vacgrasp-mcap";  // written in the Header record
  Compression compression = Compression::None;
  int compression_level = 1;              // zstd level / lz4 acceleration-free default
  // A chunk is closed when its uncompressed records reach this size...
  std::uint64_t chunk_size_bytes = 4u << 20;
  // ...or when its first message is this old (wall clock), so a killed
  // writer loses at most this much data. 0 disables the time limit.
  std::int64_t flush_interval_ms = 500;
  bool compute_crcs = true;               // chunk, data section, summary, attachment CRCs
  bool write_summary = true;              // schemas, channels, statistics, indexes
};

class Writer {
 public:
  // Creates (truncates) `path` and writes the magic and the Header.
  // Throws McapError when the file cannot be created.
  Writer(const std::string& path, WriterOptions options = {});
  ~Writer();  // closes (writes the summary) if close() was not called; never throws
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Returns the id of the new schema (1, 2, ...). Written to the data section at once.
  std::uint16_t add_schema(const std::string& name, const std::string& encoding,
                           const std::string& data);
  // Same schema or channel with an explicit id (used when rotating or recovering).
  void add_schema(const Schema& schema);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding, const KeyValueMap& metadata = {});
  void add_channel(const Channel& channel);

  // Appends one message to the open chunk. Throws McapError for an unknown
  // channel or on a write failure (disk full).
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  void write_message(const Message& message) {
    write_message(message.channel_id, message.sequence, message.log_time_ns,
                  message.publish_time_ns, message.data.data(), message.data.size());
  }
  void write_attachment(const Attachment& attachment);
  void write_metadata(const Metadata& metadata);

  // Closes the open chunk when it is older than flush_interval_ms. Call it
  // from a timer when messages may stop arriving.
  void poll();
  // Closes the open chunk now and hands everything to the OS.
  void flush();
  // Writes DataEnd, the summary and the Footer. Idempotent.
  void close();

  // Bytes in the file so far plus the open chunk's uncompressed records.
  std::uint64_t size_bytes() const;
  std::uint64_t message_count() const { return stats_.message_count; }
  // Messages in the part of the file the OS has accepted (complete chunks).
  std::uint64_t durable_message_count() const { return durable_messages_; }
  // After a write error (disk full, file size limit): cuts the file back to
  // the end of the last complete chunk the OS accepted, ends it there with
  // DataEnd and a Footer (no summary) and closes it. The file is then
  // complete and readable; what came after is lost. True when the footer
  // fitted (else the file ends at that chunk, as after a power loss).
  bool abandon();
  const std::string& path() const { return path_; }
  const std::vector<Schema>& schemas() const { return schemas_; }
  const std::vector<Channel>& channels() const { return channels_; }

 private:
  void write_raw(const void* data, std::size_t size);
  void write_raw_known_crc(const void* data, std::size_t size, std::uint32_t crc);
  void write_single_message_chunk(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                                  std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  void count_message(std::uint16_t channel_id, std::uint64_t log_time_ns);
  void flush_open_chunk_only();
  void write_record(Opcode opcode, const std::vector<std::uint8_t>& content);
  void close_chunk();
  bool has_channel(std::uint16_t id) const;
  void sync();  // fflush; on success the file is durable up to offset_

  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  bool closed_ = false;
  std::uint64_t offset_ = 0;      // bytes written to the file
  std::uint64_t durable_offset_ = 0;    // bytes the OS accepted (the last successful flush)
  std::uint64_t durable_messages_ = 0;  // messages within them
  std::uint32_t data_crc_ = 0;    // running CRC of the data section
  std::vector<std::uint8_t> scratch_;

  // open chunk
  std::vector<std::uint8_t> chunk_records_;
  std::vector<std::uint8_t> compressed_;
  std::uint64_t chunk_start_time_ = 0;
  std::uint64_t chunk_end_time_ = 0;
  std::uint64_t chunk_message_count_ = 0;
  std::chrono::steady_clock::time_point chunk_opened_at_;
  // channel id -> (log_time, offset in chunk records), for the MessageIndex records
  std::vector<std::pair<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>>> chunk_index_;

  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<ChunkIndex> chunk_indexes_;
  std::vector<AttachmentIndex> attachment_indexes_;
  std::vector<MetadataIndex> metadata_indexes_;
  Statistics stats_;
};

struct SplitOptions {
  std::uint64_t max_file_bytes = 0;     // 0: no size limit
  std::int64_t max_duration_ns = 0;     // 0: no duration limit (by message log time)
};

// Writes base.mcap, or base_000.mcap, base_001.mcap ... when split. Every
// file is complete on its own: all schemas, channels and attachments are
// repeated in each. The split happens between two messages, so none is lost.
class RotatingWriter {
 public:
  RotatingWriter(std::string path, WriterOptions options, SplitOptions split);
  std::uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  std::uint16_t add_channel(std::uint16_t schema_id, const std::string& topic,
                            const std::string& message_encoding, const KeyValueMap& metadata = {});
  void write_attachment(const Attachment& attachment);  // kept and repeated in every file
  void write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                     std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size);
  void poll() { writer_->poll(); }
  void flush() { writer_->flush(); }
  void close() { writer_->close(); }
  // See Writer::abandon (the current file; earlier files are complete).
  bool abandon() { return writer_->abandon(); }
  // Messages in complete chunks of every file so far.
  std::uint64_t durable_message_count() const { return earlier_messages_ + writer_->durable_message_count(); }
  const std::string& current_file() const { return writer_->path(); }
  const std::vector<std::string>& files() const { return files_; }
  Writer& current() { return *writer_; }

 private:
  std::string file_name(std::size_t index) const;
  void rotate();

  std::string path_;
  WriterOptions options_;
  SplitOptions split_;
  std::unique_ptr<Writer> writer_;
  std::uint64_t earlier_messages_ = 0;  // messages of the files closed by rotation
  std::vector<std::string> files_;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::vector<Attachment> attachments_;
  bool file_has_message_ = false;
  std::uint64_t file_first_time_ns_ = 0;
};

}  // namespace vacgrasp::mcap
