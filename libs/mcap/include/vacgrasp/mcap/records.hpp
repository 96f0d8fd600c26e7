// MCAP record types (https://mcap.dev/spec, format version 0) and the one
// error type of this module. No DDS, no runtime: plain C++17.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace vacgrasp::mcap {

// "\x89MCAP0\r\n": at the start and at the end of every file.
constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
constexpr std::size_t kMagicSize = 8;
// opcode (1) + record length (8)
constexpr std::size_t kRecordPrefixSize = 9;
// Footer content: summary_start (8) + summary_offset_start (8) + summary_crc (4).
constexpr std::size_t kFooterRecordSize = kRecordPrefixSize + 20;

enum class Opcode : std::uint8_t {
  Header = 0x01,
  Footer = 0x02,
  Schema = 0x03,
  Channel = 0x04,
  Message = 0x05,
  Chunk = 0x06,
  MessageIndex = 0x07,
  ChunkIndex = 0x08,
  Attachment = 0x09,
  AttachmentIndex = 0x0A,
  Statistics = 0x0B,
  Metadata = 0x0C,
  MetadataIndex = 0x0D,
  SummaryOffset = 0x0E,
  DataEnd = 0x0F,
};

const char* opcode_name(std::uint8_t opcode);

enum class Compression { None, Zstd, Lz4 };
// "" / "zstd" / "lz4", as written in the Chunk record.
const char* compression_name(Compression compression);
// Throws McapError for anything else.
Compression parse_compression(const std::string& name);

// Every failure of this module. what() names the file, the byte offset and
// what was wrong there, e.g. "run.mcap: offset 1234: chunk CRC mismatch ...".
class McapError : public std::runtime_error {
 public:
  McapError(const std::string& file, std::uint64_t offset, const std::string& what);
  explicit McapError(const std::string& what);  // no file position (bad argument)
  std::uint64_t offset() const { return offset_; }
  bool has_offset() const { return has_offset_; }

 private:
  std::uint64_t offset_ = 0;
  bool has_offset_ = false;
};

using KeyValueMap = std::map<std::string, std::string>;

struct Header {
  std::string profile;
  std::string library;
};

struct Schema {
  std::uint16_t id = 0;  // 0 is reserved ("no schema")
  std::string name;      // e.g. "vg::PointCloud"
  std::string encoding;  // e.g. "omgidl"
  std::string data;      // e.g. the IDL text
};

struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;
  std::string topic;
  std::string message_encoding;  // e.g. "cdr"
  KeyValueMap metadata;          // we keep the topic's QoS here
};

struct Attachment {
  std::uint64_t log_time_ns = 0;
  std::uint64_t create_time_ns = 0;
  std::string name;
  std::string media_type;
  std::string data;
};

struct Metadata {
  std::string name;
  KeyValueMap metadata;
};

struct ChunkIndex {
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::uint64_t chunk_start_offset = 0;
  std::uint64_t chunk_length = 0;  // whole record, opcode and length included
  std::map<std::uint16_t, std::uint64_t> message_index_offsets;
  std::uint64_t message_index_length = 0;
  std::string compression;
  std::uint64_t compressed_size = 0;
  std::uint64_t uncompressed_size = 0;
};

struct AttachmentIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t create_time_ns = 0;
  std::uint64_t data_size = 0;
  std::string name;
  std::string media_type;
};

struct MetadataIndex {
  std::uint64_t offset = 0;
  std::uint64_t length = 0;
  std::string name;
};

struct Statistics {
  std::uint64_t message_count = 0;
  std::uint16_t schema_count = 0;
  std::uint32_t channel_count = 0;
  std::uint32_t attachment_count = 0;
  std::uint32_t metadata_count = 0;
  std::uint32_t chunk_count = 0;
  std::uint64_t message_start_time = 0;
  std::uint64_t message_end_time = 0;
  std::map<std::uint16_t, std::uint64_t> channel_message_counts;
};

struct SummaryOffset {
  std::uint8_t group_opcode = 0;
  std::uint64_t group_start = 0;
  std::uint64_t group_length = 0;
};

struct Footer {
  std::uint64_t summary_start = 0;
  std::uint64_t summary_offset_start = 0;
  std::uint32_t summary_crc = 0;
};

// A message as read back. `data` is the exact payload (CDR bytes for us).
struct Message {
  std::uint16_t channel_id = 0;
  std::uint32_t sequence = 0;
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;
  std::vector<std::uint8_t> data;
};

// CRC-32 (ISO-HDLC, the zlib one), as MCAP uses. Incremental: pass the
// previous result as `crc` (start with 0).
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace vacgrasp::mcap
