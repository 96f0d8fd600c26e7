#include <vacgrasp/mcap/reader.hpp>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <set>
#include <sstream>

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/mcap/verify.hpp>

#include "bytes.hpp"

namespace vacgrasp::mcap {

using namespace detail;

namespace {

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

std::string hex_bytes(const std::uint8_t* p, std::size_t n) {
  std::string s;
  char b[4];
  for (std::size_t i = 0; i < n; ++i) {
    std::snprintf(b, sizeof b, "%s%02x", i ? " " : "", p[i]);
    s += b;
  }
  return s;
}

// A read-only file with positioned reads that name the offset on failure.
class InFile {
 public:
  explicit InFile(const std::string& path) : path_(path) {
    file_ = std::fopen(path.c_str(), "rb");
    if (!file_) throw McapError(path + ": cannot open: " + std::strerror(errno));
    if (fseeko(file_, 0, SEEK_END) != 0) throw McapError(path + ": cannot seek: " + std::strerror(errno));
    size_ = static_cast<std::uint64_t>(ftello(file_));
  }
  ~InFile() {
    if (file_) std::fclose(file_);
  }
  InFile(const InFile&) = delete;
  InFile& operator=(const InFile&) = delete;
  std::uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }
  void read(std::uint64_t offset, void* out, std::size_t n, const char* what) {
    if (offset > size_ || n > size_ - offset)
      throw McapError(path_, offset, std::string(what) + ": needs " + std::to_string(n) + " bytes, file ends after " +
                                         std::to_string(size_ > offset ? size_ - offset : 0));
    if (n == 0) return;
    if (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(out, 1, n, file_) != n)
      throw McapError(path_, offset, std::string(what) + ": read failed: " + std::strerror(errno));
  }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
};

void check_magic(InFile& file, std::uint64_t offset, const char* where) {
  std::uint8_t magic[kMagicSize] = {};
  if (file.size() < offset + kMagicSize) {
    const std::size_t have = file.size() > offset ? static_cast<std::size_t>(file.size() - offset) : 0;
    file.read(offset, magic, have, where);
    if (std::memcmp(magic, kMagic, have) != 0)
      throw McapError(file.path(), offset, std::string("not an MCAP file: ") + where + " is " + hex_bytes(magic, have) +
                                              ", expected 89 4d 43 41 50 30 0d 0a");
    throw McapError(file.path(), offset, std::string("truncated: ") + where + " has " + std::to_string(have) +
                                            " of 8 bytes (file is " + std::to_string(file.size()) + " bytes)");
  }
  file.read(offset, magic, kMagicSize, where);
  if (std::memcmp(magic, kMagic, kMagicSize) != 0)
    throw McapError(file.path(), offset, std::string("not an MCAP file: ") + where + " is " + hex_bytes(magic, 8) +
                                            ", expected 89 4d 43 41 50 30 0d 0a");
}

struct Record {
  std::uint8_t opcode = 0;
  std::uint64_t offset = 0;  // of the opcode byte
  std::vector<std::uint8_t> content;
  std::uint64_t total_size() const { return kRecordPrefixSize + content.size(); }
};

// Reads one record at `offset`; throws McapError naming the offset when it
// is cut short.
void read_record(InFile& file, std::uint64_t offset, Record& out) {
  std::uint8_t prefix[kRecordPrefixSize];
  if (file.size() - offset < kRecordPrefixSize)
    throw McapError(file.path(), offset, "truncated record header: " + std::to_string(file.size() - offset) +
                                            " bytes left, a record needs at least 9");
  file.read(offset, prefix, kRecordPrefixSize, "record header");
  const std::uint64_t length = get_le(prefix + 1, 8);
  const std::uint64_t left = file.size() - offset - kRecordPrefixSize;
  if (length > left)
    throw McapError(file.path(), offset, std::string("truncated ") + opcode_name(prefix[0]) + " record (opcode 0x" +
                                            hex_bytes(prefix, 1) + "): length " + std::to_string(length) +
                                            " but only " + std::to_string(left) + " bytes left in the file");
  out.opcode = prefix[0];
  out.offset = offset;
  out.content.resize(static_cast<std::size_t>(length));
  file.read(offset + kRecordPrefixSize, out.content.data(), out.content.size(), "record content");
}

Cursor cursor(const Record& r, const std::string& path) {
  return Cursor(r.content.data(), r.content.size(), r.offset + kRecordPrefixSize, &path, opcode_name(r.opcode));
}

Header parse_header(Cursor c) {
  Header h;
  h.profile = c.string("profile");
  h.library = c.string("library");
  return h;
}
Schema parse_schema(Cursor c) {
  Schema s;
  s.id = c.u16("id");
  s.name = c.string("name");
  s.encoding = c.string("encoding");
  s.data = c.bytes32("data");
  return s;
}
Channel parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.u16("id");
  ch.schema_id = c.u16("schema_id");
  ch.topic = c.string("topic");
  ch.message_encoding = c.string("message_encoding");
  ch.metadata = c.string_map("metadata");
  return ch;
}
void parse_message(Cursor c, Message& m) {
  m.channel_id = c.u16("channel_id");
  m.sequence = c.u32("sequence");
  m.log_time_ns = c.u64("log_time");
  m.publish_time_ns = c.u64("publish_time");
  const std::size_t n = c.remaining();
  const auto* p = c.take(n, "data");
  m.data.assign(p, p + n);
}
Attachment parse_attachment(const Record& r, const std::string& path) {
  Cursor c = cursor(r, path);
  Attachment a;
  a.log_time_ns = c.u64("log_time");
  a.create_time_ns = c.u64("create_time");
  a.name = c.string("name");
  a.media_type = c.string("media_type");
  auto [p, n] = c.bytes64("data");
  a.data.assign(reinterpret_cast<const char*>(p), n);
  const std::size_t covered = c.position();
  const std::uint32_t crc = c.u32("crc");
  if (crc != 0) {
    const std::uint32_t actual = crc32(r.content.data(), covered);
    if (actual != crc)
      throw McapError(path, r.offset, "attachment '" + a.name + "' CRC mismatch: record says " + hex32(crc) +
                                          ", data gives " + hex32(actual));
  }
  return a;
}
Metadata parse_metadata(Cursor c) {
  Metadata m;
  m.name = c.string("name");
  m.metadata = c.string_map("metadata");
  return m;
}
Statistics parse_statistics(Cursor c) {
  Statistics s;
  s.message_count = c.u64("message_count");
  s.schema_count = c.u16("schema_count");
  s.channel_count = c.u32("channel_count");
  s.attachment_count = c.u32("attachment_count");
  s.metadata_count = c.u32("metadata_count");
  s.chunk_count = c.u32("chunk_count");
  s.message_start_time = c.u64("message_start_time");
  s.message_end_time = c.u64("message_end_time");
  s.channel_message_counts = c.u16_map<std::uint64_t>("channel_message_counts", 8);
  return s;
}
ChunkIndex parse_chunk_index(Cursor c) {
  ChunkIndex ci;
  ci.message_start_time = c.u64("message_start_time");
  ci.message_end_time = c.u64("message_end_time");
  ci.chunk_start_offset = c.u64("chunk_start_offset");
  ci.chunk_length = c.u64("chunk_length");
  ci.message_index_offsets = c.u16_map<std::uint64_t>("message_index_offsets", 8);
  ci.message_index_length = c.u64("message_index_length");
  ci.compression = c.string("compression");
  ci.compressed_size = c.u64("compressed_size");
  ci.uncompressed_size = c.u64("uncompressed_size");
  return ci;
}
AttachmentIndex parse_attachment_index(Cursor c) {
  AttachmentIndex ai;
  ai.offset = c.u64("offset");
  ai.length = c.u64("length");
  ai.log_time_ns = c.u64("log_time");
  ai.create_time_ns = c.u64("create_time");
  ai.data_size = c.u64("data_size");
  ai.name = c.string("name");
  ai.media_type = c.string("media_type");
  return ai;
}
MetadataIndex parse_metadata_index(Cursor c) {
  MetadataIndex mi;
  mi.offset = c.u64("offset");
  mi.length = c.u64("length");
  mi.name = c.string("name");
  return mi;
}

// The records of one chunk after decompression and CRC check.
// For uncompressed chunks `data` points into the chunk Record's content (no
// copy: keep the Record alive); otherwise into `owned`.
struct DecodedChunk {
  std::string compression;
  std::uint64_t compressed_size = 0;
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
  std::vector<std::uint8_t> owned;
};

void decode_chunk_into(const Record& r, const std::string& path, DecodedChunk& out) {
  Cursor c = cursor(r, path);
  const std::uint64_t start = c.u64("message_start_time");
  const std::uint64_t end = c.u64("message_end_time");
  const std::uint64_t uncompressed_size = c.u64("uncompressed_size");
  const std::uint32_t crc = c.u32("uncompressed_crc");
  out.compression = c.string("compression");
  const std::uint64_t records_offset = c.absolute();
  auto [p, n] = c.bytes64("records");
  if (end < start)
    throw McapError(path, r.offset, "chunk message_end_time " + std::to_string(end) + " < message_start_time " +
                                        std::to_string(start));
  Compression compression;
  try {
    compression = parse_compression(out.compression);
  } catch (const McapError&) {
    throw McapError(path, r.offset, "chunk compression '" + out.compression + "' is not supported (none, zstd, lz4)");
  }
  // A hostile size must not make us allocate gigabytes: no codec here expands
  // more than ~255x, and uncompressed chunks must match exactly.
  if (uncompressed_size > (static_cast<std::uint64_t>(n) + 64) * 256)
    throw McapError(path, r.offset, "chunk uncompressed_size " + std::to_string(uncompressed_size) +
                                        " is implausible for " + std::to_string(n) + " compressed bytes");
  if (compression == Compression::None) {
    if (n != uncompressed_size)
      throw McapError(path, records_offset, "uncompressed chunk holds " + std::to_string(n) +
                                                " bytes but its header says " + std::to_string(uncompressed_size));
    out.data = p;
    out.size = n;
  } else {
    decompress(compression, p, n, static_cast<std::size_t>(uncompressed_size), out.owned, path, records_offset);
    out.data = out.owned.data();
    out.size = out.owned.size();
  }
  out.compressed_size = n;
  if (crc != 0) {
    const std::uint32_t actual = crc32(out.data, out.size);
    if (actual != crc)
      throw McapError(path, r.offset, "chunk CRC mismatch: record says " + hex32(crc) + ", records give " + hex32(actual));
  }
}

DecodedChunk decode_chunk(const Record& r, const std::string& path) {
  DecodedChunk out;
  decode_chunk_into(r, path, out);
  return out;
}

// Walks the records inside a decoded chunk. Offsets in errors are within the
// decompressed records, so they name the chunk's file offset too.
template <class OnRecord>
void for_each_chunk_record(const DecodedChunk& chunk, std::uint64_t chunk_offset, const std::string& path,
                           OnRecord&& on_record) {
  std::size_t pos = 0;
  const std::uint8_t* d = chunk.data;
  const std::size_t d_size = chunk.size;
  while (pos < d_size) {
    if (d_size - pos < kRecordPrefixSize)
      throw McapError(path, chunk_offset, "chunk records: truncated record header at record offset " + std::to_string(pos));
    const std::uint8_t opcode = d[pos];
    const std::uint64_t length = get_le(d + pos + 1, 8);
    if (length > d_size - pos - kRecordPrefixSize)
      throw McapError(path, chunk_offset, std::string("chunk records: ") + opcode_name(opcode) + " at record offset " +
                                              std::to_string(pos) + " has length " + std::to_string(length) +
                                              ", more than the chunk holds");
    // Positions inside a compressed chunk have no file offset: report the
    // chunk's offset plus the position within its records.
    const std::string where = path + ": chunk at offset " + std::to_string(chunk_offset) + ", record offset";
    Cursor c(d + pos + kRecordPrefixSize, static_cast<std::size_t>(length), pos + kRecordPrefixSize, &where,
             opcode_name(opcode));
    on_record(opcode, pos, c);
    pos += kRecordPrefixSize + static_cast<std::size_t>(length);
  }
}

}  // namespace

// ---------------------------------------------------------------------------
// Linear scan

ScanResult scan_file(const std::string& path, const ScanCallbacks& cb, bool tolerant) {
  InFile file(path);
  check_magic(file, 0, "leading magic");
  ScanResult result;
  std::set<std::uint16_t> schema_ids{0};
  std::set<std::uint16_t> channel_ids;
  std::uint64_t pos = kMagicSize;
  Record r;
  bool footer_seen = false;
  auto problem = [&](const McapError& e) {
    if (!tolerant) throw e;
    result.problems.push_back(e.what());
    result.clean = false;
  };
  auto deliver_channel = [&](const Channel& ch, std::uint64_t at) {
    if (!schema_ids.count(ch.schema_id))
      throw McapError(path, at, "channel '" + ch.topic + "' refers to schema " + std::to_string(ch.schema_id) +
                                    " that no earlier Schema record defines");
    channel_ids.insert(ch.id);
    if (cb.on_channel) cb.on_channel(ch);
  };
  Message message;
  while (!footer_seen) {
    if (pos == file.size()) {
      problem(McapError(path, pos, "file ends without a Footer record (the writer did not close it)"));
      break;
    }
    try {
      read_record(file, pos, r);
    } catch (const McapError& e) {
      problem(e);
      break;
    }
    if (cb.on_record) cb.on_record(r.opcode, r.offset, r.total_size());
    try {
      switch (static_cast<Opcode>(r.opcode)) {
        case Opcode::Header:
          if (pos != kMagicSize) throw McapError(path, pos, "Header record not at the start of the file");
          if (cb.on_header) cb.on_header(parse_header(cursor(r, path)));
          break;
        case Opcode::Footer: {
          Cursor c = cursor(r, path);
          c.u64("summary_start");
          c.u64("summary_offset_start");
          c.u32("summary_crc");
          footer_seen = true;
          check_magic(file, pos + r.total_size(), "trailing magic");
          break;
        }
        case Opcode::Schema: {
          if (result.reached_data_end) break;  // summary copy
          Schema s = parse_schema(cursor(r, path));
          schema_ids.insert(s.id);
          if (cb.on_schema) cb.on_schema(s);
          break;
        }
        case Opcode::Channel:
          if (result.reached_data_end) break;
          deliver_channel(parse_channel(cursor(r, path)), pos);
          break;
        case Opcode::Message:
          parse_message(cursor(r, path), message);
          if (!channel_ids.count(message.channel_id)) {
            if (!tolerant)
              throw McapError(path, pos, "message on channel " + std::to_string(message.channel_id) +
                                             " that no earlier Channel record defines");
            ++result.dropped_messages;
            break;
          }
          ++result.messages;
          if (cb.on_message) cb.on_message(message);
          break;
        case Opcode::Chunk: {
          DecodedChunk chunk = decode_chunk(r, path);
          // Parse everything before delivering anything: all or nothing per chunk.
          std::vector<Schema> schemas;
          std::vector<Channel> channels;
          std::vector<Message> messages;
          std::vector<char> kinds;
          for_each_chunk_record(chunk, pos, path, [&](std::uint8_t opcode, std::size_t, Cursor& c) {
            switch (static_cast<Opcode>(opcode)) {
              case Opcode::Schema: schemas.push_back(parse_schema(c)); kinds.push_back('s'); break;
              case Opcode::Channel: channels.push_back(parse_channel(c)); kinds.push_back('c'); break;
              case Opcode::Message:
                messages.emplace_back();
                parse_message(c, messages.back());
                kinds.push_back('m');
                break;
              default:
                throw McapError(path, pos, std::string("chunk holds a ") + opcode_name(opcode) +
                                               " record; only Schema, Channel and Message may be in a chunk");
            }
          });
          std::size_t si = 0, ci = 0, mi = 0;
          for (char k : kinds) {
            if (k == 's') {
              schema_ids.insert(schemas[si].id);
              if (cb.on_schema) cb.on_schema(schemas[si]);
              ++si;
            } else if (k == 'c') {
              deliver_channel(channels[ci++], pos);
            } else {
              const Message& m = messages[mi++];
              if (!channel_ids.count(m.channel_id)) {
                if (!tolerant)
                  throw McapError(path, pos, "chunk holds a message on channel " + std::to_string(m.channel_id) +
                                                 " that no earlier Channel record defines");
                ++result.dropped_messages;
                continue;
              }
              ++result.messages;
              if (cb.on_message) cb.on_message(m);
            }
          }
          ++result.chunks;
          if (cb.on_chunk) cb.on_chunk(chunk.compression, chunk.compressed_size, chunk.size);
          break;
        }
        case Opcode::Attachment: {
          Attachment a = parse_attachment(r, path);
          if (cb.on_attachment) cb.on_attachment(a);
          break;
        }
        case Opcode::Metadata: {
          Metadata m = parse_metadata(cursor(r, path));
          if (cb.on_metadata) cb.on_metadata(m);
          break;
        }
        case Opcode::DataEnd:
          cursor(r, path).u32("data_section_crc");
          result.reached_data_end = true;
          break;
        default:
          break;  // indexes, statistics, summary offsets and unknown opcodes: skipped (spec)
      }
    } catch (const McapError& e) {
      if (r.opcode == static_cast<std::uint8_t>(Opcode::Chunk)) ++result.skipped_chunks;
      problem(e);
      // The record's length was readable, so the next record can still be found.
    }
    pos += r.total_size();
  }
  result.end_offset = pos;
  if (!footer_seen || !result.reached_data_end) result.clean = false;
  return result;
}

// ---------------------------------------------------------------------------
// Reader

namespace {
// The chunk indexes give log-time order only if every message of the data
// section is in an indexed chunk. Statistics, where present, say how many
// chunks there are; a walk over the data section's record headers (9 bytes
// read per record, chunks are skipped unread) checks the rest: no Message
// record outside a chunk, and exactly as many chunks as indexes.
bool chunks_cover_all_messages(InFile& file, std::uint64_t data_end, const std::vector<ChunkIndex>& chunk_indexes_,
                                const std::optional<Statistics>& statistics_) {
  if (chunk_indexes_.empty()) return statistics_ && statistics_->message_count == 0;
  if (statistics_ && statistics_->chunk_count != chunk_indexes_.size()) return false;
  std::set<std::uint64_t> indexed;
  for (const auto& ci : chunk_indexes_) indexed.insert(ci.chunk_start_offset);
  std::uint64_t pos = kMagicSize;
  std::uint64_t chunks = 0;
  std::uint8_t prefix[kRecordPrefixSize];
  while (pos + kRecordPrefixSize <= data_end) {
    file.read(pos, prefix, kRecordPrefixSize, "record header");
    const std::uint64_t length = get_le(prefix + 1, 8);
    const auto opcode = static_cast<Opcode>(prefix[0]);
    if (opcode == Opcode::Message) return false;
    if (opcode == Opcode::Chunk) {
      if (!indexed.count(pos)) return false;
      ++chunks;
    }
    if (opcode == Opcode::DataEnd || length > data_end - pos - kRecordPrefixSize) break;
    pos += kRecordPrefixSize + length;
  }
  return chunks == chunk_indexes_.size();
}

}  // namespace

namespace {
struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f) std::fclose(f);
  }
};
}  // namespace

Reader::Reader(const std::string& path) : path_(path) {
  InFile file(path);
  file_size_ = file.size();
  check_magic(file, 0, "leading magic");
  Record r;
  read_record(file, kMagicSize, r);
  if (r.opcode != static_cast<std::uint8_t>(Opcode::Header))
    throw McapError(path, kMagicSize, std::string("expected a Header record after the magic, found ") +
                                          opcode_name(r.opcode) + " (opcode " + std::to_string(r.opcode) + ")");
  header_ = parse_header(cursor(r, path));

  // A closed file ends in Footer + magic.
  bool has_footer = false;
  Footer footer;
  if (file_size_ >= kMagicSize + kRecordPrefixSize + 4 + kFooterRecordSize + kMagicSize) {
    std::uint8_t tail[kFooterRecordSize + kMagicSize];
    const std::uint64_t footer_offset = file_size_ - sizeof tail;
    file.read(footer_offset, tail, sizeof tail, "footer");
    if (std::memcmp(tail + kFooterRecordSize, kMagic, kMagicSize) == 0 &&
        tail[0] == static_cast<std::uint8_t>(Opcode::Footer) && get_le(tail + 1, 8) == 20) {
      has_footer = true;
      footer.summary_start = get_le(tail + 9, 8);
      footer.summary_offset_start = get_le(tail + 17, 8);
      footer.summary_crc = static_cast<std::uint32_t>(get_le(tail + 25, 4));
    }
  }
  if (has_footer && footer.summary_start != 0) {
    read_summary(footer);
    has_summary_ = true;
  } else {
    // No summary: learn schemas and channels from a strict scan of the data
    // section; a file whose writer died then fails here with the offset.
    ScanCallbacks cb;
    cb.on_schema = [this](const Schema& s) { schemas_[s.id] = s; };
    cb.on_channel = [this](const Channel& c) { channels_[c.id] = c; };
    scan_file(path, cb, /*tolerant=*/false);
  }
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw McapError(path + ": cannot open: " + std::strerror(errno));
}

Reader::~Reader() {
  if (file_) std::fclose(file_);
}

void Reader::read_summary(const Footer& footer) {
  InFile file(path_);
  const std::uint64_t footer_offset = file_size_ - kFooterRecordSize - kMagicSize;
  if (footer.summary_start < kMagicSize || footer.summary_start > footer_offset)
    throw McapError(path_, footer_offset, "footer summary_start " + std::to_string(footer.summary_start) +
                                              " is outside the file (footer at " + std::to_string(footer_offset) + ")");
  if (footer.summary_offset_start != 0 &&
      (footer.summary_offset_start < footer.summary_start || footer.summary_offset_start > footer_offset))
    throw McapError(path_, footer_offset, "footer summary_offset_start " + std::to_string(footer.summary_offset_start) +
                                              " is outside the summary");
  const std::uint64_t size = footer_offset - footer.summary_start;
  // The summary is small (indexes: ~100 bytes per chunk), but a damaged footer
  // could point at most of the file; refuse rather than load gigabytes.
  constexpr std::uint64_t kMaxSummaryBytes = 256ull << 20;
  if (size > kMaxSummaryBytes)
    throw McapError(path_, footer_offset, "footer says the summary starts at " + std::to_string(footer.summary_start) +
                                              ", " + std::to_string(size) + " bytes before the footer: more than the " +
                                              std::to_string(kMaxSummaryBytes >> 20) + " MiB a summary can be (damaged footer?)");
  std::vector<std::uint8_t> summary(static_cast<std::size_t>(size + 1 + 8 + 8 + 8));
  file.read(footer.summary_start, summary.data(), summary.size(), "summary");
  if (footer.summary_crc != 0) {
    const std::uint32_t actual = crc32(summary.data(), summary.size());
    if (actual != footer.summary_crc)
      throw McapError(path_, footer.summary_start, "summary CRC mismatch: footer says " + hex32(footer.summary_crc) +
                                                       ", summary gives " + hex32(actual));
  }
  std::size_t pos = 0;
  while (pos < size) {
    const std::uint64_t at = footer.summary_start + pos;
    if (size - pos < kRecordPrefixSize) throw McapError(path_, at, "truncated record header in the summary");
    Record r;
    r.opcode = summary[pos];
    r.offset = at;
    const std::uint64_t length = get_le(summary.data() + pos + 1, 8);
    if (length > size - pos - kRecordPrefixSize)
      throw McapError(path_, at, std::string(opcode_name(r.opcode)) + " record in the summary has length " +
                                     std::to_string(length) + ", past the footer");
    r.content.assign(summary.begin() + static_cast<std::ptrdiff_t>(pos + kRecordPrefixSize),
                     summary.begin() + static_cast<std::ptrdiff_t>(pos + kRecordPrefixSize + length));
    switch (static_cast<Opcode>(r.opcode)) {
      case Opcode::Schema: {
        Schema s = parse_schema(cursor(r, path_));
        schemas_[s.id] = s;
        break;
      }
      case Opcode::Channel: {
        Channel c = parse_channel(cursor(r, path_));
        channels_[c.id] = c;
        break;
      }
      case Opcode::Statistics: statistics_ = parse_statistics(cursor(r, path_)); break;
      case Opcode::ChunkIndex: {
        ChunkIndex ci = parse_chunk_index(cursor(r, path_));
        if (ci.chunk_start_offset < kMagicSize || ci.chunk_length > file_size_ ||
            ci.chunk_start_offset > file_size_ - ci.chunk_length)
          throw McapError(path_, at, "chunk index points at offset " + std::to_string(ci.chunk_start_offset) +
                                         " length " + std::to_string(ci.chunk_length) + ", outside the file");
        chunk_indexes_.push_back(std::move(ci));
        break;
      }
      case Opcode::AttachmentIndex: attachment_indexes_.push_back(parse_attachment_index(cursor(r, path_))); break;
      case Opcode::MetadataIndex: metadata_indexes_.push_back(parse_metadata_index(cursor(r, path_))); break;
      default: break;
    }
    pos += kRecordPrefixSize + static_cast<std::size_t>(length);
  }
  // The summary may repeat only some of the data section's records (the spec
  // makes every summary group optional): Channels without their Schemas, Schemas
  // without Channels, or neither. Only a summary whose Statistics confirm its
  // counts, and whose channels all find their schema, is taken as complete;
  // otherwise the schemas and channels come from a strict scan of the data, so
  // no message is lost for want of its channel.
  bool complete = statistics_.has_value() && statistics_->channel_count == channels_.size() &&
                  statistics_->schema_count == std::count_if(schemas_.begin(), schemas_.end(),
                                                             [](const auto& e) { return e.first != 0; });
  for (const auto& [id, c] : channels_)
    if (c.schema_id != 0 && !schemas_.count(c.schema_id)) complete = false;
  for (const auto& ci : chunk_indexes_)
    for (const auto& [channel, offset] : ci.message_index_offsets)
      if (!channels_.count(channel)) complete = false;
  if (!complete) {
    ScanCallbacks cb;
    cb.on_schema = [this](const Schema& s) { schemas_[s.id] = s; };
    cb.on_channel = [this](const Channel& c) { channels_[c.id] = c; };
    scan_file(path_, cb, /*tolerant=*/false);
  }
  for (const auto& [id, c] : channels_)
    if (c.schema_id != 0 && !schemas_.count(c.schema_id))
      throw McapError(path_, footer.summary_start, "channel '" + c.topic + "' refers to schema " +
                                                       std::to_string(c.schema_id) + " that the file never defines");
  indexed_ = chunks_cover_all_messages(file, footer.summary_start, chunk_indexes_, statistics_);
}

const Schema* Reader::schema_of(const Channel& channel) const {
  auto it = schemas_.find(channel.schema_id);
  return it == schemas_.end() ? nullptr : &it->second;
}

std::vector<std::uint8_t> Reader::read_at(std::uint64_t offset, std::uint64_t size, const char* what) const {
  if (offset > file_size_ || size > file_size_ - offset)
    throw McapError(path_, offset, std::string(what) + ": " + std::to_string(size) + " bytes run past the end of the file");
  std::vector<std::uint8_t> out(static_cast<std::size_t>(size));
  if (size && (fseeko(file_, static_cast<off_t>(offset), SEEK_SET) != 0 || std::fread(out.data(), 1, out.size(), file_) != out.size()))
    throw McapError(path_, offset, std::string(what) + ": read failed");
  return out;
}

namespace {
Record record_from(const std::vector<std::uint8_t>& bytes, std::uint64_t offset, Opcode expected,
                   const std::string& path) {
  if (bytes.size() < kRecordPrefixSize) throw McapError(path, offset, "index points at a record too short for a header");
  Record r;
  r.opcode = bytes[0];
  r.offset = offset;
  if (r.opcode != static_cast<std::uint8_t>(expected))
    throw McapError(path, offset, std::string("index points at a ") + opcode_name(r.opcode) + " record, expected " +
                                      opcode_name(static_cast<std::uint8_t>(expected)));
  const std::uint64_t length = get_le(bytes.data() + 1, 8);
  if (length != bytes.size() - kRecordPrefixSize)
    throw McapError(path, offset, "record length " + std::to_string(length) + " does not match the index (" +
                                      std::to_string(bytes.size() - kRecordPrefixSize) + ")");
  r.content.assign(bytes.begin() + kRecordPrefixSize, bytes.end());
  return r;
}
}  // namespace

Attachment Reader::read_attachment(const AttachmentIndex& index) const {
  return parse_attachment(record_from(read_at(index.offset, index.length, "attachment"), index.offset,
                                      Opcode::Attachment, path_),
                          path_);
}

Metadata Reader::read_metadata(const MetadataIndex& index) const {
  const Record r = record_from(read_at(index.offset, index.length, "metadata"), index.offset, Opcode::Metadata, path_);
  return parse_metadata(cursor(r, path_));
}

std::vector<std::uint8_t> Reader::read_chunk_records(const ChunkIndex& index) const {
  const Record r = record_from(read_at(index.chunk_start_offset, index.chunk_length, "chunk"),
                               index.chunk_start_offset, Opcode::Chunk, path_);
  const DecodedChunk chunk = decode_chunk(r, path_);
  return std::vector<std::uint8_t>(chunk.data, chunk.data + chunk.size);
}

std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> Reader::read_message_indexes(
    const ChunkIndex& index) const {
  std::map<std::uint16_t, std::vector<std::pair<std::uint64_t, std::uint64_t>>> out;
  const std::uint64_t start = index.chunk_start_offset + index.chunk_length;
  const auto bytes = read_at(start, index.message_index_length, "message indexes");
  std::size_t pos = 0;
  while (pos < bytes.size()) {
    const std::uint64_t at = start + pos;
    if (bytes.size() - pos < kRecordPrefixSize) throw McapError(path_, at, "truncated MessageIndex record");
    const std::uint64_t length = get_le(bytes.data() + pos + 1, 8);
    if (bytes[pos] != static_cast<std::uint8_t>(Opcode::MessageIndex) || length > bytes.size() - pos - kRecordPrefixSize)
      throw McapError(path_, at, std::string("expected a MessageIndex record, found ") + opcode_name(bytes[pos]));
    Cursor c(bytes.data() + pos + kRecordPrefixSize, static_cast<std::size_t>(length), at + kRecordPrefixSize, &path_,
             "MessageIndex");
    const std::uint16_t channel = c.u16("channel_id");
    const std::uint32_t n = c.u32("records");
    if (n % 16 != 0 || n > c.remaining()) c.fail("records", "length " + std::to_string(n) + " is not a whole number of entries");
    auto& entries = out[channel];
    for (std::uint32_t i = 0; i < n; i += 16) {
      const std::uint64_t t = c.u64("timestamp");
      entries.emplace_back(t, c.u64("offset"));
    }
    pos += kRecordPrefixSize + static_cast<std::size_t>(length);
  }
  return out;
}

// ---------------------------------------------------------------------------
// Message iteration

struct MessageIterator::State {
  const Reader* reader = nullptr;
  std::set<std::uint16_t> channels;  // wanted
  ReadOptions options;
  // indexed
  std::vector<ChunkIndex> pending;
  std::size_t next_chunk = 0;
  // A loaded chunk stays alive while the heap holds one of its messages; its
  // buffers are recycled, so big clouds cost no fresh allocation (and no page
  // faults) per message.
  struct LoadedChunk {
    Record raw;
    DecodedChunk decoded;
  };
  struct Entry {
    std::uint64_t log_time;
    std::uint64_t order;
    std::shared_ptr<LoadedChunk> chunk;
    std::uint16_t channel_id;
    std::uint32_t sequence;
    std::uint64_t publish_time;
    std::size_t data_offset, data_size;  // within chunk->decoded
    bool operator>(const Entry& o) const { return log_time != o.log_time ? log_time > o.log_time : order > o.order; }
  };
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  std::uint64_t order = 0;
  std::vector<std::shared_ptr<LoadedChunk>> spare;

  void load_chunk(const ChunkIndex& ci) {
    std::shared_ptr<LoadedChunk> chunk;
    if (!spare.empty()) {
      chunk = std::move(spare.back());
      spare.pop_back();
    } else {
      chunk = std::make_shared<LoadedChunk>();
    }
    if (ci.chunk_length < kRecordPrefixSize || ci.chunk_start_offset > reader->file_size() ||
        ci.chunk_length > reader->file_size() - ci.chunk_start_offset)
      throw McapError(reader->path(), ci.chunk_start_offset, "chunk index points outside the file");
    if (!file) file = std::make_unique<InFile>(reader->path());
    read_record(*file, ci.chunk_start_offset, chunk->raw);
    if (chunk->raw.opcode != static_cast<std::uint8_t>(Opcode::Chunk) || chunk->raw.total_size() != ci.chunk_length)
      throw McapError(reader->path(), ci.chunk_start_offset,
                      std::string("chunk index points at a ") + opcode_name(chunk->raw.opcode) + " record of " +
                          std::to_string(chunk->raw.total_size()) + " bytes, expected a Chunk of " +
                          std::to_string(ci.chunk_length));
    decode_chunk_into(chunk->raw, reader->path(), chunk->decoded);
    const std::uint8_t* base = chunk->decoded.data;
    for_each_chunk_record(chunk->decoded, ci.chunk_start_offset, reader->path(), [&](std::uint8_t opcode, std::size_t, Cursor& c) {
      if (opcode != static_cast<std::uint8_t>(Opcode::Message)) return;
      Entry e;
      e.channel_id = c.u16("channel_id");
      e.sequence = c.u32("sequence");
      e.log_time = c.u64("log_time");
      e.publish_time = c.u64("publish_time");
      e.data_size = c.remaining();
      e.data_offset = static_cast<std::size_t>(c.take(e.data_size, "data") - base);
      if (!channels.count(e.channel_id) || e.log_time < options.start_time_ns || e.log_time > options.end_time_ns) return;
      e.order = order++;
      e.chunk = chunk;
      heap.push(std::move(e));
    });
  }

  bool next_indexed(Message& out) {
    while (next_chunk < pending.size() && (heap.empty() || pending[next_chunk].message_start_time <= heap.top().log_time))
      load_chunk(pending[next_chunk++]);
    if (heap.empty()) return false;
    Entry e = heap.top();
    heap.pop();
    out.channel_id = e.channel_id;
    out.sequence = e.sequence;
    out.log_time_ns = e.log_time;
    out.publish_time_ns = e.publish_time;
    const std::uint8_t* p = e.chunk->decoded.data + e.data_offset;
    out.data.assign(p, p + e.data_size);  // reuses out's capacity
    if (e.chunk.use_count() == 1 && spare.size() < 4) spare.push_back(std::move(e.chunk));
    return true;
  }

  // linear
  bool linear = false;
  std::unique_ptr<InFile> file;
  std::uint64_t pos = kMagicSize;
  bool done = false;
  std::vector<Message> buffered;
  std::size_t buffered_next = 0;

  bool wanted(const Message& m) const {
    return channels.count(m.channel_id) && m.log_time_ns >= options.start_time_ns && m.log_time_ns <= options.end_time_ns;
  }

  bool next_linear(Message& out) {
    const std::string& path = reader->path();
    while (true) {
      while (buffered_next < buffered.size()) {
        Message& m = buffered[buffered_next++];
        if (wanted(m)) {
          out = std::move(m);
          return true;
        }
      }
      buffered.clear();
      buffered_next = 0;
      if (done) return false;
      if (pos >= file->size()) throw McapError(path, pos, "file ends without DataEnd or Footer (writer did not close it)");
      Record r;
      read_record(*file, pos, r);
      if (r.opcode == static_cast<std::uint8_t>(Opcode::Chunk)) {
        const DecodedChunk chunk = decode_chunk(r, path);
        for_each_chunk_record(chunk, pos, path, [&](std::uint8_t opcode, std::size_t, Cursor& c) {
          if (opcode != static_cast<std::uint8_t>(Opcode::Message)) return;
          buffered.emplace_back();
          parse_message(c, buffered.back());
        });
      } else if (r.opcode == static_cast<std::uint8_t>(Opcode::Message)) {
        buffered.emplace_back();
        parse_message(cursor(r, path), buffered.back());
      } else if (r.opcode == static_cast<std::uint8_t>(Opcode::DataEnd) ||
                 r.opcode == static_cast<std::uint8_t>(Opcode::Footer)) {
        done = true;
      }
      pos += r.total_size();
    }
  }
};

MessageIterator::MessageIterator(std::unique_ptr<State> state) : state_(std::move(state)) {}
MessageIterator::MessageIterator(MessageIterator&&) noexcept = default;
MessageIterator& MessageIterator::operator=(MessageIterator&&) noexcept = default;
MessageIterator::~MessageIterator() = default;

bool MessageIterator::next(Message& out) {
  if (!state_) return false;
  return state_->linear ? state_->next_linear(out) : state_->next_indexed(out);
}

MessageIterator Reader::messages(const ReadOptions& options) const {
  auto state = std::make_unique<MessageIterator::State>();
  state->reader = this;
  state->options = options;
  for (const auto& [id, c] : channels_)
    if (options.topics.empty() || std::find(options.topics.begin(), options.topics.end(), c.topic) != options.topics.end())
      state->channels.insert(id);
  if (has_summary_ && indexed_) {
    for (const auto& ci : chunk_indexes_) {
      if (ci.message_end_time < options.start_time_ns || ci.message_start_time > options.end_time_ns) continue;
      const bool has_wanted = std::any_of(ci.message_index_offsets.begin(), ci.message_index_offsets.end(),
                                          [&](const auto& e) { return state->channels.count(e.first) > 0; });
      if (has_wanted || ci.message_index_offsets.empty()) state->pending.push_back(ci);
    }
    std::stable_sort(state->pending.begin(), state->pending.end(), [](const ChunkIndex& a, const ChunkIndex& b) {
      return a.message_start_time != b.message_start_time ? a.message_start_time < b.message_start_time
                                                          : a.chunk_start_offset < b.chunk_start_offset;
    });
  } else {
    state->linear = true;
    state->file = std::make_unique<InFile>(path_);
  }
  return MessageIterator(std::move(state));
}

// ---------------------------------------------------------------------------
// Recovery

RecoverReport recover_file(const std::string& input, const std::string& output, WriterOptions options) {
  if (input == output) throw McapError("recover: output must differ from input '" + input + "'");
  RecoverReport report;
  // Collect messages first into the output writer directly: the writer needs
  // schemas and channels before messages, which the scan guarantees.
  Writer writer(output, options);
  // The output must pass verify_file: an omgidl schema whose text was damaged
  // is left out (its channels are written without a schema, their bytes kept),
  // and a CDR message that does not decode against its schema is dropped.
  std::map<std::uint16_t, Schema> schemas;
  std::set<std::uint16_t> broken_schemas;
  std::map<std::uint16_t, ChannelDecoder> channels;
  auto note = [&](const std::string& problem) {
    if (report.problems.size() < 100) report.problems.push_back(problem);
  };
  ScanCallbacks cb;
  cb.on_schema = [&](const Schema& s) {
    if (s.id == 0 || schemas.count(s.id)) return;
    schemas.emplace(s.id, s);
    if (s.encoding == "omgidl") {
      Channel probe;
      probe.message_encoding = "cdr";
      const ChannelDecoder d = make_decoder(&s, probe);
      if (!d.root) {
        broken_schemas.insert(s.id);
        note("schema " + std::to_string(s.id) + " '" + s.name + "' does not parse (" + d.problem +
             "): left out, its channels are written without a schema");
        return;
      }
    }
    writer.add_schema(s);
  };
  cb.on_channel = [&](const Channel& c) {
    if (channels.count(c.id)) return;
    Channel out = c;
    if (broken_schemas.count(c.schema_id)) out.schema_id = 0;
    const auto it = schemas.find(out.schema_id);
    channels.emplace(c.id, make_decoder(it == schemas.end() ? nullptr : &it->second, out));
    writer.add_channel(out);
  };
  cb.on_message = [&](const Message& m) {
    const auto d = channels.find(m.channel_id);
    if (d != channels.end() && d->second.root) {
      try {
        cdr::count_values(*d->second.root, m.data.data(), m.data.size());
      } catch (const cdr::CdrError& e) {
        ++report.dropped_messages;
        note("message on channel " + std::to_string(m.channel_id) + " at log time " + std::to_string(m.log_time_ns) +
             " does not decode against its schema (" + e.what() + "): dropped");
        return;
      }
    }
    writer.write_message(m);
    ++report.messages;
  };
  cb.on_attachment = [&](const Attachment& a) {
    writer.write_attachment(a);
    ++report.attachments;
  };
  cb.on_metadata = [&](const Metadata& m) {
    writer.write_metadata(m);
    ++report.metadata;
  };
  const ScanResult scan = scan_file(input, cb, /*tolerant=*/true);
  writer.close();
  report.chunks = scan.chunks;
  report.skipped_chunks = scan.skipped_chunks;
  report.dropped_messages += scan.dropped_messages;
  report.input_bytes_used = scan.end_offset;
  report.input_was_clean = scan.clean && report.dropped_messages == 0 && broken_schemas.empty();
  for (const auto& problem : scan.problems) note(problem);
  return report;
}

}  // namespace vacgrasp::mcap
