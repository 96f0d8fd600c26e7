// Helpers for the MCAP tests: a tiny hand-written CDR encoder for our topic
// types (independent of the decoder under test), IDL loading, temp files.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <vacgrasp/cdr/idl.hpp>

namespace vgtest {

// XCDR1 little endian with the 4-byte encapsulation header, alignment from byte 4.
class CdrWriter {
 public:
  CdrWriter() : bytes_{0x00, 0x01, 0x00, 0x00} {}
  template <class T>
  void put(T v) {
    align(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    bytes_.insert(bytes_.end(), raw, raw + sizeof(T));
  }
  void put_bool(bool v) { bytes_.push_back(v ? 1 : 0); }
  void put_string(const std::string& s) {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
    bytes_.push_back(0);
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }

 private:
  void align(std::size_t n) {
    while ((bytes_.size() - 4) % n) bytes_.push_back(0);
  }
  std::vector<std::uint8_t> bytes_;
};

inline void put_header(CdrWriter& w, std::int32_t sec, std::uint32_t nsec, const std::string& frame, std::uint64_t seq) {
  w.put<std::int32_t>(sec);
  w.put<std::uint32_t>(nsec);
  w.put_string(frame);
  w.put<std::uint64_t>(seq);
  w.put<std::int32_t>(sec);
  w.put<std::uint32_t>(nsec);
}

// vg::PointCloud with `points` points; values depend on seq so messages differ.
inline std::vector<std::uint8_t> point_cloud_cdr(std::uint64_t seq, std::uint32_t points, float offset = 0.f) {
  CdrWriter w;
  put_header(w, static_cast<std::int32_t>(100 + seq), 500, "ccs", seq);
  w.put<std::uint32_t>(points);
  w.put<std::uint32_t>(1);
  w.put_bool(true);
  w.put<std::uint32_t>(points * 3);
  for (std::uint32_t i = 0; i < points * 3; ++i) w.put<float>(0.001f * static_cast<float>(i + seq) + offset);
  w.put<std::uint32_t>(0);  // rgb empty
  w.put<double>(525.0);
  w.put<double>(525.0);
  w.put<double>(319.5);
  w.put<double>(239.5);
  return w.bytes();
}

// vg::VacuumStatus; state 4 is GRIPPER_FAULT.
inline std::vector<std::uint8_t> vacuum_status_cdr(std::uint64_t seq, std::uint32_t state, double pressure_bar,
                                                   std::uint32_t fault_code = 0) {
  CdrWriter w;
  put_header(w, static_cast<std::int32_t>(seq), 0, "rcs", seq);
  w.put<std::uint32_t>(state);
  w.put_string("medium");
  w.put<double>(-0.6);
  w.put<double>(pressure_bar);
  w.put<double>(pressure_bar + 0.01);
  w.put_bool(true);
  w.put_bool(false);
  w.put_bool(true);
  w.put<std::uint32_t>(fault_code);
  w.put_string(fault_code ? "leak" : "");
  return w.bytes();
}

inline std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline std::map<std::string, std::string> idl_sources() {
  std::map<std::string, std::string> sources;
  for (const auto& e : std::filesystem::directory_iterator(VACGRASP_IDL_DIR))
    if (e.path().extension() == ".idl") sources[e.path().filename().string()] = read_text(e.path().string());
  return sources;
}

// The omgidl schema text of a type, e.g. "PointCloud.idl" with Common.idl inlined.
inline std::string schema_text(const std::string& file) {
  return vacgrasp::idl::inline_includes(file, idl_sources());
}

class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("vg_mcap_test_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline std::vector<std::uint8_t> read_bytes(const std::string& path) {
  const std::string s = read_text(path);
  return std::vector<std::uint8_t>(s.begin(), s.end());
}
inline void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(size));
}

}  // namespace vgtest
