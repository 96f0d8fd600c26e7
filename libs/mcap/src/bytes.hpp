// Little-endian encoding helpers shared by the writer and the reader (internal).
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <vacgrasp/mcap/records.hpp>

namespace vacgrasp::mcap::detail {

inline void put_u8(std::vector<std::uint8_t>& out, std::uint8_t v) { out.push_back(v); }
template <class T>
inline void put_le(std::vector<std::uint8_t>& out, T v) {
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<std::uint8_t>(static_cast<std::uint64_t>(v) >> (8 * i)));
}
inline void put_u16(std::vector<std::uint8_t>& out, std::uint16_t v) { put_le(out, v); }
inline void put_u32(std::vector<std::uint8_t>& out, std::uint32_t v) { put_le(out, v); }
inline void put_u64(std::vector<std::uint8_t>& out, std::uint64_t v) { put_le(out, v); }
inline void put_bytes(std::vector<std::uint8_t>& out, const void* data, std::size_t size) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  out.insert(out.end(), p, p + size);
}
inline void put_string(std::vector<std::uint8_t>& out, const std::string& s) {
  put_u32(out, static_cast<std::uint32_t>(s.size()));
  put_bytes(out, s.data(), s.size());
}
inline void put_map(std::vector<std::uint8_t>& out, const KeyValueMap& map) {
  std::uint32_t length = 0;
  for (const auto& [k, v] : map) length += 8 + static_cast<std::uint32_t>(k.size() + v.size());
  put_u32(out, length);
  for (const auto& [k, v] : map) {
    put_string(out, k);
    put_string(out, v);
  }
}
inline void set_u64(std::uint8_t* at, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) at[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint64_t get_le(const std::uint8_t* p, std::size_t n) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < n; ++i) v |= static_cast<std::uint64_t>(p[i]) << (8 * i);
  return v;
}

// Bounds-checked reader over one record's content. Every failure names the
// absolute file offset of the field that did not fit.
class Cursor {
 public:
  Cursor(const std::uint8_t* data, std::size_t size, std::uint64_t base_offset, const std::string* file,
         const char* what)
      : data_(data), size_(size), base_(base_offset), file_(file), what_(what) {}

  std::uint8_t u8(const char* field) { return static_cast<std::uint8_t>(get_le(take(1, field), 1)); }
  std::uint16_t u16(const char* field) { return static_cast<std::uint16_t>(get_le(take(2, field), 2)); }
  std::uint32_t u32(const char* field) { return static_cast<std::uint32_t>(get_le(take(4, field), 4)); }
  std::uint64_t u64(const char* field) { return get_le(take(8, field), 8); }
  std::string string(const char* field) {
    const std::uint32_t n = u32(field);
    const auto* p = take(n, field);
    return std::string(reinterpret_cast<const char*>(p), n);
  }
  // uint32 length-prefixed bytes
  std::string bytes32(const char* field) { return string(field); }
  // uint64 length-prefixed bytes: returns the span
  std::pair<const std::uint8_t*, std::size_t> bytes64(const char* field) {
    const std::uint64_t n = u64(field);
    if (n > remaining()) fail(field, "length " + std::to_string(n) + " exceeds the " + std::to_string(remaining()) + " bytes left in the record");
    const auto* p = take(static_cast<std::size_t>(n), field);
    return {p, static_cast<std::size_t>(n)};
  }
  KeyValueMap string_map(const char* field) {
    const std::uint32_t n = u32(field);
    if (n > remaining()) fail(field, "map length " + std::to_string(n) + " exceeds the " + std::to_string(remaining()) + " bytes left in the record");
    Cursor sub(data_ + pos_, n, base_ + pos_, file_, what_);
    pos_ += n;
    KeyValueMap map;
    while (sub.remaining() > 0) {
      std::string k = sub.string(field);
      map[k] = sub.string(field);
    }
    return map;
  }
  template <class V>
  std::map<std::uint16_t, V> u16_map(const char* field, std::size_t value_size) {
    const std::uint32_t n = u32(field);
    if (n > remaining()) fail(field, "map length " + std::to_string(n) + " exceeds the " + std::to_string(remaining()) + " bytes left in the record");
    if (n % (2 + value_size) != 0) fail(field, "map length " + std::to_string(n) + " is not a multiple of " + std::to_string(2 + value_size));
    std::map<std::uint16_t, V> map;
    for (std::uint32_t i = 0; i < n; i += static_cast<std::uint32_t>(2 + value_size)) {
      const std::uint16_t k = u16(field);
      map[k] = static_cast<V>(get_le(take(value_size, field), value_size));
    }
    return map;
  }
  const std::uint8_t* take(std::size_t n, const char* field) {
    if (n > remaining()) fail(field, "needs " + std::to_string(n) + " bytes, only " + std::to_string(remaining()) + " left in the record");
    const auto* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  std::size_t remaining() const { return size_ - pos_; }
  std::size_t position() const { return pos_; }
  std::uint64_t absolute() const { return base_ + pos_; }
  [[noreturn]] void fail(const char* field, const std::string& why) const {
    throw McapError(file_ ? *file_ : std::string(), base_ + pos_,
                    std::string(what_) + " field '" + field + "': " + why);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
  std::uint64_t base_;
  const std::string* file_;
  const char* what_;
};

// CRC of A followed by B, from the CRCs of A and B (zlib).
std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t size_b);

// Compression of chunk records (compression.cc).
void compress(Compression compression, int level, const std::vector<std::uint8_t>& in,
              std::vector<std::uint8_t>& out);
// Throws McapError(file, offset, ...) if the data does not decompress to exactly `size` bytes.
void decompress(Compression compression, const std::uint8_t* in, std::size_t in_size, std::size_t size,
                std::vector<std::uint8_t>& out, const std::string& file, std::uint64_t offset);

}  // namespace vacgrasp::mcap::detail
