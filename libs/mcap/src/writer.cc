#include <vacgrasp/mcap/writer.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <map>

#include "bytes.hpp"

#include <unistd.h>

namespace vacgrasp::mcap {

using namespace detail;

Writer::Writer(const std::string& path, WriterOptions options) : path_(path), options_(std::move(options)) {
  if (options_.chunk_size_bytes == 0) throw McapError("chunk_size_bytes: expected > 0, got 0");
  if (options_.flush_interval_ms < 0)
    throw McapError("flush_interval_ms: expected >= 0, got " + std::to_string(options_.flush_interval_ms));
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw McapError(path + ": cannot create: " + std::strerror(errno));
  std::setvbuf(file_, nullptr, _IOFBF, 1 << 20);
  write_raw(kMagic, kMagicSize);
  std::vector<std::uint8_t> header;
  put_string(header, options_.profile);
  put_string(header, options_.library);
  write_record(Opcode::Header, header);
  flush();
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() explicitly to see the error.
  }
  if (file_) std::fclose(file_);
}

void Writer::sync() {
  if (std::fflush(file_) != 0) throw McapError(path_, offset_, std::string("flush failed: ") + std::strerror(errno));
  // Everything up to here is with the OS: a write error later cuts back to this point.
  durable_offset_ = offset_;
  durable_messages_ = stats_.message_count - chunk_message_count_;
}

bool Writer::abandon() {
  if (closed_ || !file_) return false;
  closed_ = true;
  std::fclose(file_);  // its buffer may hold part of a record: cut off below
  file_ = nullptr;
  if (::truncate(path_.c_str(), static_cast<off_t>(durable_offset_)) != 0) return false;
  std::FILE* f = std::fopen(path_.c_str(), "r+b");
  if (!f) return false;
  // DataEnd (CRC 0: not computed), a Footer with no summary, the magic: a
  // complete file that every reader reads in order.
  std::vector<std::uint8_t> tail;
  put_u8(tail, static_cast<std::uint8_t>(Opcode::DataEnd));
  put_u64(tail, 4);
  put_u32(tail, 0);
  put_u8(tail, static_cast<std::uint8_t>(Opcode::Footer));
  put_u64(tail, 20);
  put_u64(tail, 0);
  put_u64(tail, 0);
  put_u32(tail, 0);
  tail.insert(tail.end(), kMagic, kMagic + kMagicSize);
  bool ok = std::fseek(f, 0, SEEK_END) == 0 && std::fwrite(tail.data(), 1, tail.size(), f) == tail.size();
  ok = std::fflush(f) == 0 && ok;
  std::fclose(f);
  if (!ok) {
    if (::truncate(path_.c_str(), static_cast<off_t>(durable_offset_)) != 0) return false;  // no half a footer
  }
  return ok;
}

void Writer::write_raw(const void* data, std::size_t size) {
  if (size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size)
    throw McapError(path_, offset_, std::string("write failed: ") + std::strerror(errno));
  if (options_.compute_crcs) data_crc_ = crc32(data, size, data_crc_);
  offset_ += size;
}

void Writer::write_raw_known_crc(const void* data, std::size_t size, std::uint32_t crc) {
  if (size == 0) return;
  if (std::fwrite(data, 1, size, file_) != size)
    throw McapError(path_, offset_, std::string("write failed: ") + std::strerror(errno));
  if (options_.compute_crcs) data_crc_ = crc32_combine(data_crc_, crc, size);
  offset_ += size;
}

void Writer::write_record(Opcode opcode, const std::vector<std::uint8_t>& content) {
  std::uint8_t prefix[kRecordPrefixSize];
  prefix[0] = static_cast<std::uint8_t>(opcode);
  set_u64(prefix + 1, content.size());
  write_raw(prefix, sizeof prefix);
  write_raw(content.data(), content.size());
}

bool Writer::has_channel(std::uint16_t id) const {
  return std::any_of(channels_.begin(), channels_.end(), [id](const Channel& c) { return c.id == id; });
}

std::uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  Schema schema;
  schema.id = static_cast<std::uint16_t>(schemas_.size() + 1);
  schema.name = name;
  schema.encoding = encoding;
  schema.data = data;
  add_schema(schema);
  return schema.id;
}

void Writer::add_schema(const Schema& schema) {
  if (closed_) throw McapError(path_ + ": add_schema after close");
  if (schema.id == 0) throw McapError("schema id: 0 is reserved for 'no schema'");
  for (const auto& s : schemas_)
    if (s.id == schema.id) throw McapError("schema id " + std::to_string(schema.id) + " added twice");
  std::vector<std::uint8_t> content;
  put_u16(content, schema.id);
  put_string(content, schema.name);
  put_string(content, schema.encoding);
  put_string(content, schema.data);  // uint32 length-prefixed bytes
  write_record(Opcode::Schema, content);
  schemas_.push_back(schema);
  stats_.schema_count = static_cast<std::uint16_t>(schemas_.size());
}

std::uint16_t Writer::add_channel(std::uint16_t schema_id, const std::string& topic,
                                  const std::string& message_encoding, const KeyValueMap& metadata) {
  Channel channel;
  channel.id = static_cast<std::uint16_t>(channels_.size() + 1);
  channel.schema_id = schema_id;
  channel.topic = topic;
  channel.message_encoding = message_encoding;
  channel.metadata = metadata;
  add_channel(channel);
  return channel.id;
}

void Writer::add_channel(const Channel& channel) {
  if (closed_) throw McapError(path_ + ": add_channel after close");
  if (has_channel(channel.id)) throw McapError("channel id " + std::to_string(channel.id) + " added twice");
  if (channel.schema_id != 0 &&
      std::none_of(schemas_.begin(), schemas_.end(), [&](const Schema& s) { return s.id == channel.schema_id; }))
    throw McapError("channel '" + channel.topic + "': unknown schema id " + std::to_string(channel.schema_id));
  std::vector<std::uint8_t> content;
  put_u16(content, channel.id);
  put_u16(content, channel.schema_id);
  put_string(content, channel.topic);
  put_string(content, channel.message_encoding);
  put_map(content, channel.metadata);
  write_record(Opcode::Channel, content);
  channels_.push_back(channel);
  stats_.channel_count = static_cast<std::uint32_t>(channels_.size());
  // The record reaches the OS now, so a recovered file knows the channel.
  sync();
}

void Writer::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                           std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size) {
  if (closed_) throw McapError(path_ + ": write_message after close");
  if (!has_channel(channel_id)) throw McapError("write_message: unknown channel id " + std::to_string(channel_id));
  if (size + kRecordPrefixSize + 22 >= options_.chunk_size_bytes && options_.compression == Compression::None) {
    write_single_message_chunk(channel_id, sequence, log_time_ns, publish_time_ns, data, size);
    return;
  }
  if (chunk_message_count_ == 0) {
    chunk_opened_at_ = std::chrono::steady_clock::now();
    chunk_start_time_ = log_time_ns;
    chunk_end_time_ = log_time_ns;
  }
  chunk_start_time_ = std::min(chunk_start_time_, log_time_ns);
  chunk_end_time_ = std::max(chunk_end_time_, log_time_ns);

  const std::uint64_t offset_in_chunk = chunk_records_.size();
  const std::uint64_t content_size = 2 + 4 + 8 + 8 + size;
  const std::size_t old = chunk_records_.size();
  chunk_records_.resize(old + kRecordPrefixSize + 22 + size);
  std::uint8_t* p = chunk_records_.data() + old;
  p[0] = static_cast<std::uint8_t>(Opcode::Message);
  set_u64(p + 1, content_size);
  p[9] = static_cast<std::uint8_t>(channel_id);
  p[10] = static_cast<std::uint8_t>(channel_id >> 8);
  for (int i = 0; i < 4; ++i) p[11 + i] = static_cast<std::uint8_t>(sequence >> (8 * i));
  set_u64(p + 15, log_time_ns);
  set_u64(p + 23, publish_time_ns);
  if (size) std::memcpy(p + 31, data, size);

  auto it = std::find_if(chunk_index_.begin(), chunk_index_.end(), [&](const auto& e) { return e.first == channel_id; });
  if (it == chunk_index_.end()) {
    chunk_index_.emplace_back(channel_id, std::vector<std::pair<std::uint64_t, std::uint64_t>>{});
    it = chunk_index_.end() - 1;
  }
  it->second.emplace_back(log_time_ns, offset_in_chunk);
  ++chunk_message_count_;
  count_message(channel_id, log_time_ns);

  if (chunk_records_.size() >= options_.chunk_size_bytes) {
    flush();
  } else {
    poll();
  }
}

// A message as large as a chunk gets a chunk of its own, written straight
// from the caller's buffer: no copy, and each byte is CRC'd once.
void Writer::write_single_message_chunk(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                                        std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size) {
  flush_open_chunk_only();
  std::uint8_t record[kRecordPrefixSize + 22];
  record[0] = static_cast<std::uint8_t>(Opcode::Message);
  set_u64(record + 1, 22 + size);
  record[9] = static_cast<std::uint8_t>(channel_id);
  record[10] = static_cast<std::uint8_t>(channel_id >> 8);
  for (int i = 0; i < 4; ++i) record[11 + i] = static_cast<std::uint8_t>(sequence >> (8 * i));
  set_u64(record + 15, log_time_ns);
  set_u64(record + 23, publish_time_ns);
  const std::uint64_t records_size = sizeof record + size;
  const std::uint32_t data_crc = options_.compute_crcs ? crc32(data, size) : 0;
  const std::uint32_t header_crc = options_.compute_crcs ? crc32(record, sizeof record) : 0;
  const std::uint32_t records_crc = options_.compute_crcs ? crc32_combine(header_crc, data_crc, size) : 0;

  ChunkIndex index;
  index.message_start_time = log_time_ns;
  index.message_end_time = log_time_ns;
  index.chunk_start_offset = offset_;
  index.compressed_size = records_size;
  index.uncompressed_size = records_size;
  scratch_.clear();
  put_u8(scratch_, static_cast<std::uint8_t>(Opcode::Chunk));
  put_u64(scratch_, 8 + 8 + 8 + 4 + 4 + 8 + records_size);
  put_u64(scratch_, log_time_ns);
  put_u64(scratch_, log_time_ns);
  put_u64(scratch_, records_size);
  put_u32(scratch_, records_crc);
  put_string(scratch_, "");
  put_u64(scratch_, records_size);
  write_raw(scratch_.data(), scratch_.size());
  write_raw_known_crc(record, sizeof record, header_crc);
  write_raw_known_crc(data, size, data_crc);
  index.chunk_length = offset_ - index.chunk_start_offset;
  index.message_index_offsets[channel_id] = offset_;
  scratch_.clear();
  put_u16(scratch_, channel_id);
  put_u32(scratch_, 16);
  put_u64(scratch_, log_time_ns);
  put_u64(scratch_, 0);
  const std::uint64_t message_index_start = offset_;
  write_record(Opcode::MessageIndex, scratch_);
  index.message_index_length = offset_ - message_index_start;
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;
  count_message(channel_id, log_time_ns);
  sync();
}

void Writer::count_message(std::uint16_t channel_id, std::uint64_t log_time_ns) {
  if (stats_.message_count == 0) {
    stats_.message_start_time = log_time_ns;
    stats_.message_end_time = log_time_ns;
  }
  stats_.message_start_time = std::min(stats_.message_start_time, log_time_ns);
  stats_.message_end_time = std::max(stats_.message_end_time, log_time_ns);
  ++stats_.message_count;
  ++stats_.channel_message_counts[channel_id];
}

void Writer::flush_open_chunk_only() {
  if (chunk_message_count_ > 0) close_chunk();
}

void Writer::poll() {
  if (closed_ || chunk_message_count_ == 0 || options_.flush_interval_ms == 0) return;
  const auto age = std::chrono::steady_clock::now() - chunk_opened_at_;
  if (age >= std::chrono::milliseconds(options_.flush_interval_ms)) flush();
}

void Writer::close_chunk() {
  if (chunk_message_count_ == 0 && chunk_records_.empty()) return;
  const std::uint32_t crc = options_.compute_crcs ? crc32(chunk_records_.data(), chunk_records_.size()) : 0;
  const std::vector<std::uint8_t>* payload = &chunk_records_;
  if (options_.compression != Compression::None) {
    compress(options_.compression, options_.compression_level, chunk_records_, compressed_);
    payload = &compressed_;
  }
  const std::string compression = compression_name(options_.compression);
  ChunkIndex index;
  index.message_start_time = chunk_start_time_;
  index.message_end_time = chunk_end_time_;
  index.chunk_start_offset = offset_;
  index.compression = compression;
  index.compressed_size = payload->size();
  index.uncompressed_size = chunk_records_.size();

  scratch_.clear();
  put_u8(scratch_, static_cast<std::uint8_t>(Opcode::Chunk));
  const std::uint64_t content_size = 8 + 8 + 8 + 4 + 4 + compression.size() + 8 + payload->size();
  put_u64(scratch_, content_size);
  put_u64(scratch_, chunk_start_time_);
  put_u64(scratch_, chunk_end_time_);
  put_u64(scratch_, chunk_records_.size());
  put_u32(scratch_, crc);
  put_string(scratch_, compression);
  put_u64(scratch_, payload->size());
  write_raw(scratch_.data(), scratch_.size());
  if (payload == &chunk_records_) {
    write_raw_known_crc(payload->data(), payload->size(), crc);  // CRC'd once
  } else {
    write_raw(payload->data(), payload->size());
  }
  index.chunk_length = offset_ - index.chunk_start_offset;

  const std::uint64_t message_index_start = offset_;
  std::sort(chunk_index_.begin(), chunk_index_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [channel_id, entries] : chunk_index_) {
    // Readers want each index in log-time order (stable: equal times keep file order).
    std::stable_sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    index.message_index_offsets[channel_id] = offset_;
    scratch_.clear();
    put_u16(scratch_, channel_id);
    put_u32(scratch_, static_cast<std::uint32_t>(entries.size() * 16));
    for (const auto& [time, off] : entries) {
      put_u64(scratch_, time);
      put_u64(scratch_, off);
    }
    write_record(Opcode::MessageIndex, scratch_);
  }
  index.message_index_length = offset_ - message_index_start;
  chunk_indexes_.push_back(std::move(index));
  ++stats_.chunk_count;

  chunk_records_.clear();
  chunk_index_.clear();
  chunk_message_count_ = 0;
  // Big one-message chunks must not pin a huge buffer forever.
  if (chunk_records_.capacity() > 4 * options_.chunk_size_bytes + (64u << 20)) chunk_records_.shrink_to_fit();
}

void Writer::flush() {
  if (closed_) return;
  close_chunk();
  sync();
}

void Writer::write_attachment(const Attachment& attachment) {
  if (closed_) throw McapError(path_ + ": write_attachment after close");
  std::vector<std::uint8_t> content;
  put_u64(content, attachment.log_time_ns);
  put_u64(content, attachment.create_time_ns);
  put_string(content, attachment.name);
  put_string(content, attachment.media_type);
  put_u64(content, attachment.data.size());
  put_bytes(content, attachment.data.data(), attachment.data.size());
  put_u32(content, options_.compute_crcs ? crc32(content.data(), content.size()) : 0);
  AttachmentIndex index;
  index.offset = offset_;
  write_record(Opcode::Attachment, content);
  index.length = offset_ - index.offset;
  index.log_time_ns = attachment.log_time_ns;
  index.create_time_ns = attachment.create_time_ns;
  index.data_size = attachment.data.size();
  index.name = attachment.name;
  index.media_type = attachment.media_type;
  attachment_indexes_.push_back(index);
  ++stats_.attachment_count;
}

void Writer::write_metadata(const Metadata& metadata) {
  if (closed_) throw McapError(path_ + ": write_metadata after close");
  std::vector<std::uint8_t> content;
  put_string(content, metadata.name);
  put_map(content, metadata.metadata);
  MetadataIndex index;
  index.offset = offset_;
  write_record(Opcode::Metadata, content);
  index.length = offset_ - index.offset;
  index.name = metadata.name;
  metadata_indexes_.push_back(index);
  ++stats_.metadata_count;
}

std::uint64_t Writer::size_bytes() const { return offset_ + chunk_records_.size(); }

void Writer::close() {
  if (closed_ || !file_) return;
  close_chunk();
  std::vector<std::uint8_t> content;
  put_u32(content, options_.compute_crcs ? data_crc_ : 0);
  write_record(Opcode::DataEnd, content);

  // From here on data_crc_ accumulates the summary CRC instead.
  data_crc_ = 0;
  const std::uint64_t summary_start = offset_;
  std::vector<SummaryOffset> groups;
  auto group = [&](Opcode opcode, auto&& write_all) {
    const std::uint64_t start = offset_;
    write_all();
    if (offset_ > start) groups.push_back({static_cast<std::uint8_t>(opcode), start, offset_ - start});
  };
  if (options_.write_summary) {
    group(Opcode::Schema, [&] {
      for (const auto& s : schemas_) {
        content.clear();
        put_u16(content, s.id);
        put_string(content, s.name);
        put_string(content, s.encoding);
        put_string(content, s.data);
        write_record(Opcode::Schema, content);
      }
    });
    group(Opcode::Channel, [&] {
      for (const auto& c : channels_) {
        content.clear();
        put_u16(content, c.id);
        put_u16(content, c.schema_id);
        put_string(content, c.topic);
        put_string(content, c.message_encoding);
        put_map(content, c.metadata);
        write_record(Opcode::Channel, content);
      }
    });
    group(Opcode::Statistics, [&] {
      content.clear();
      put_u64(content, stats_.message_count);
      put_u16(content, stats_.schema_count);
      put_u32(content, stats_.channel_count);
      put_u32(content, stats_.attachment_count);
      put_u32(content, stats_.metadata_count);
      put_u32(content, stats_.chunk_count);
      put_u64(content, stats_.message_start_time);
      put_u64(content, stats_.message_end_time);
      put_u32(content, static_cast<std::uint32_t>(stats_.channel_message_counts.size() * 10));
      for (const auto& [id, count] : stats_.channel_message_counts) {
        put_u16(content, id);
        put_u64(content, count);
      }
      write_record(Opcode::Statistics, content);
    });
    group(Opcode::ChunkIndex, [&] {
      for (const auto& ci : chunk_indexes_) {
        content.clear();
        put_u64(content, ci.message_start_time);
        put_u64(content, ci.message_end_time);
        put_u64(content, ci.chunk_start_offset);
        put_u64(content, ci.chunk_length);
        put_u32(content, static_cast<std::uint32_t>(ci.message_index_offsets.size() * 10));
        for (const auto& [id, off] : ci.message_index_offsets) {
          put_u16(content, id);
          put_u64(content, off);
        }
        put_u64(content, ci.message_index_length);
        put_string(content, ci.compression);
        put_u64(content, ci.compressed_size);
        put_u64(content, ci.uncompressed_size);
        write_record(Opcode::ChunkIndex, content);
      }
    });
    group(Opcode::AttachmentIndex, [&] {
      for (const auto& ai : attachment_indexes_) {
        content.clear();
        put_u64(content, ai.offset);
        put_u64(content, ai.length);
        put_u64(content, ai.log_time_ns);
        put_u64(content, ai.create_time_ns);
        put_u64(content, ai.data_size);
        put_string(content, ai.name);
        put_string(content, ai.media_type);
        write_record(Opcode::AttachmentIndex, content);
      }
    });
    group(Opcode::MetadataIndex, [&] {
      for (const auto& mi : metadata_indexes_) {
        content.clear();
        put_u64(content, mi.offset);
        put_u64(content, mi.length);
        put_string(content, mi.name);
        write_record(Opcode::MetadataIndex, content);
      }
    });
  }
  const std::uint64_t summary_offset_start = offset_;
  for (const auto& g : groups) {
    content.clear();
    put_u8(content, g.group_opcode);
    put_u64(content, g.group_start);
    put_u64(content, g.group_length);
    write_record(Opcode::SummaryOffset, content);
  }
  const bool has_summary = summary_offset_start > summary_start;
  std::vector<std::uint8_t> footer;
  put_u8(footer, static_cast<std::uint8_t>(Opcode::Footer));
  put_u64(footer, 20);
  put_u64(footer, has_summary ? summary_start : 0);
  put_u64(footer, groups.empty() ? 0 : summary_offset_start);
  write_raw(footer.data(), footer.size());
  const std::uint32_t summary_crc = options_.compute_crcs && has_summary ? data_crc_ : 0;
  footer.clear();
  put_u32(footer, summary_crc);
  write_raw(footer.data(), footer.size());
  write_raw(kMagic, kMagicSize);
  closed_ = true;
  const bool flushed = std::fflush(file_) == 0;
  if (flushed) {
    durable_offset_ = offset_;
    durable_messages_ = stats_.message_count;
  }
  const bool closed_ok = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed_ok) throw McapError(path_, offset_, std::string("closing failed: ") + std::strerror(errno));
}

// ---------------------------------------------------------------------------

RotatingWriter::RotatingWriter(std::string path, WriterOptions options, SplitOptions split)
    : path_(std::move(path)), options_(std::move(options)), split_(split) {
  if (split_.max_duration_ns < 0)
    throw McapError("max_duration: expected >= 0, got " + std::to_string(split_.max_duration_ns) + " ns");
  files_.push_back(file_name(0));
  writer_ = std::make_unique<Writer>(files_.back(), options_);
}

std::string RotatingWriter::file_name(std::size_t index) const {
  if (split_.max_file_bytes == 0 && split_.max_duration_ns == 0) return path_;
  std::string stem = path_;
  std::string ext;
  const auto dot = path_.rfind('.');
  const auto slash = path_.rfind('/');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    stem = path_.substr(0, dot);
    ext = path_.substr(dot);
  }
  char number[16];
  std::snprintf(number, sizeof number, "_%03zu", index);
  return stem + number + ext;
}

std::uint16_t RotatingWriter::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  const std::uint16_t id = writer_->add_schema(name, encoding, data);
  schemas_.push_back(writer_->schemas().back());
  return id;
}

std::uint16_t RotatingWriter::add_channel(std::uint16_t schema_id, const std::string& topic,
                                          const std::string& message_encoding, const KeyValueMap& metadata) {
  const std::uint16_t id = writer_->add_channel(schema_id, topic, message_encoding, metadata);
  channels_.push_back(writer_->channels().back());
  return id;
}

void RotatingWriter::write_attachment(const Attachment& attachment) {
  writer_->write_attachment(attachment);
  attachments_.push_back(attachment);
}

void RotatingWriter::rotate() {
  writer_->close();
  earlier_messages_ += writer_->message_count();
  files_.push_back(file_name(files_.size()));
  writer_ = std::make_unique<Writer>(files_.back(), options_);
  for (const auto& s : schemas_) writer_->add_schema(s);
  for (const auto& c : channels_) writer_->add_channel(c);
  for (const auto& a : attachments_) writer_->write_attachment(a);
  file_has_message_ = false;
}

void RotatingWriter::write_message(std::uint16_t channel_id, std::uint32_t sequence, std::uint64_t log_time_ns,
                                   std::uint64_t publish_time_ns, const std::uint8_t* data, std::size_t size) {
  if (file_has_message_) {
    const bool too_big = split_.max_file_bytes > 0 && writer_->size_bytes() + size + 31 > split_.max_file_bytes;
    const bool too_long = split_.max_duration_ns > 0 && log_time_ns >= file_first_time_ns_ &&
                          log_time_ns - file_first_time_ns_ >= static_cast<std::uint64_t>(split_.max_duration_ns);
    if (too_big || too_long) rotate();
  }
  if (!file_has_message_) {
    file_has_message_ = true;
    file_first_time_ns_ = log_time_ns;
  }
  writer_->write_message(channel_id, sequence, log_time_ns, publish_time_ns, data, size);
}

}  // namespace vacgrasp::mcap
