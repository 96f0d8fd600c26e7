#include <zlib.h>

#include <limits>

#include <algorithm>

#include <vacgrasp/mcap/records.hpp>

namespace vacgrasp::mcap {

const char* opcode_name(std::uint8_t opcode) {
  switch (opcode) {
    case 0x01: return "Header";
    case 0x02: return "Footer";
    case 0x03: return "Schema";
    case 0x04: return "Channel";
    case 0x05: return "Message";
    case 0x06: return "Chunk";
    case 0x07: return "MessageIndex";
    case 0x08: return "ChunkIndex";
    case 0x09: return "Attachment";
    case 0x0A: return "AttachmentIndex";
    case 0x0B: return "Statistics";
    case 0x0C: return "Metadata";
    case 0x0D: return "MetadataIndex";
    case 0x0E: return "SummaryOffset";
    case 0x0F: return "DataEnd";
    default: return "unknown";
  }
}

const char* compression_name(Compression compression) {
  switch (compression) {
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
    case Compression::None: break;
  }
  return "";
}

Compression parse_compression(const std::string& name) {
  if (name.empty() || name == "none") return Compression::None;
  if (name == "zstd") return Compression::Zstd;
  if (name == "lz4") return Compression::Lz4;
  throw McapError("compression: expected none, zstd or lz4, got '" + name + "'");
}

namespace {
std::string position_text(const std::string& file, std::uint64_t offset, const std::string& what) {
  return (file.empty() ? std::string() : file + ": ") + "offset " + std::to_string(offset) + ": " + what;
}

}  // namespace

McapError::McapError(const std::string& file, std::uint64_t offset, const std::string& what)
    : std::runtime_error(position_text(file, offset, what)), offset_(offset), has_offset_(true) {}
McapError::McapError(const std::string& what) : std::runtime_error(what) {}

// zlib's CRC-32 is the same polynomial and runs at several GB/s (braided):
// the writer CRCs every byte it records, so this must stay far above 300 MB/s.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc) {
  const auto* p = static_cast<const Bytef*>(data);
  uLong c = crc;
  while (size > 0) {
    const uInt n = static_cast<uInt>(std::min<std::size_t>(size, std::numeric_limits<uInt>::max()));
    c = ::crc32(c, p, n);
    p += n;
    size -= n;
  }
  return static_cast<std::uint32_t>(c);
}

namespace detail {
std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t size_b) {
  return static_cast<std::uint32_t>(::crc32_combine(crc_a, crc_b, static_cast<z_off_t>(size_b)));
}
}  // namespace detail

}  // namespace vacgrasp::mcap
