#include <vacgrasp/cloud_io/cloud_io.hpp>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>
#include <vacgrasp/config_file.hpp>
#include <vacgrasp/params.hpp>

#include <algorithm>
#include <cstring>
#include <cmath>
#include <filesystem>
#include <fnmatch.h>
#include <fstream>
#include <limits>
#include <sstream>

namespace vacgrasp {
namespace cloud_io {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

[[noreturn]] void fail(const std::string& source, const std::string& message) {
  throw CloudFileError(source + ": " + message);
}

// A whole non-negative decimal integer ("640"); refuses "-1", "1e8", "4e9x", "".
bool parse_count(const std::string& word, std::uint64_t& out) {
  if (word.empty() || word.size() > 19) return false;
  std::uint64_t v = 0;
  for (char c : word) {
    if (c < '0' || c > '9') return false;
    v = v * 10 + static_cast<std::uint64_t>(c - '0');
  }
  out = v;
  return true;
}

// A whole number token ("0.25", "-1e-3", "nan", "inf"); refuses "0.2x", "abc".
bool parse_number(const char* begin, const char* end, double& out) {
  if (begin == end || end - begin > 64) return false;
  char buf[72];
  std::memcpy(buf, begin, static_cast<std::size_t>(end - begin));
  buf[end - begin] = '\0';
  char* stop = nullptr;
  out = std::strtod(buf, &stop);
  return stop == buf + (end - begin);
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> words;
  std::istringstream in(line);
  std::string w;
  while (in >> w) words.push_back(w);
  return words;
}

// Reads lines from a byte buffer, keeping the position (binary data follows a text header).
class LineReader {
 public:
  explicit LineReader(const std::string& bytes) : bytes_(bytes) {}
  bool next(std::string& line) {
    if (pos_ >= bytes_.size()) return false;
    const std::size_t nl = bytes_.find('\n', pos_);
    const std::size_t end = nl == std::string::npos ? bytes_.size() : nl;
    line.assign(bytes_, pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.pop_back();
    pos_ = nl == std::string::npos ? bytes_.size() : nl + 1;
    ++line_number_;
    return true;
  }
  std::size_t position() const { return pos_; }
  int line_number() const { return line_number_; }

 private:
  const std::string& bytes_;
  std::size_t pos_ = 0;
  int line_number_ = 0;
};

void check_point_count(const std::string& source, std::uint64_t points, const DepthImageOptions& options,
                       const std::string& what) {
  if (points > options.max_points)
    fail(source, what + " " + std::to_string(points) + " is more than max_input_points (" +
                     std::to_string(options.max_points) + ")");
}

// ---------------------------------------------------------------------------
// PCD (https://pointclouds.org/documentation/tutorials/pcd_file_format.html)

struct PcdField {
  std::string name;
  std::uint64_t size = 0;  // bytes of one element
  char type = 'F';         // I, U or F
  std::uint64_t count = 1;
  std::uint64_t offset = 0;  // within a point (binary)
};

// One binary number as a double: `size` bytes at `p`, integer (signed or not)
// or IEEE float; PCD is little endian, PLY either.
double decode_number(const std::uint8_t* p, std::size_t size, bool is_float, bool is_signed, bool big_endian) {
  std::uint64_t u = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const std::size_t byte = big_endian ? size - 1 - i : i;
    u |= static_cast<std::uint64_t>(p[byte]) << (8 * i);
  }
  if (is_float) {
    if (size == 4) {
      float v;
      const std::uint32_t b = static_cast<std::uint32_t>(u);
      std::memcpy(&v, &b, 4);
      return v;
    }
    double v;
    std::memcpy(&v, &u, 8);
    return v;
  }
  if (is_signed) {
    const int shift = static_cast<int>(64 - 8 * size);
    return static_cast<double>(static_cast<std::int64_t>(u << shift) >> shift);
  }
  return static_cast<double>(u);
}

double element_value(const PcdField& f, const std::uint8_t* p) {
  return decode_number(p, f.size, f.type == 'F', f.type == 'I', false);
}

// The 32 bits of a packed rgb/rgba element.
std::uint32_t element_bits(const PcdField& f, const std::uint8_t* p) {
  std::uint32_t u = 0;
  for (std::uint64_t i = 0; i < f.size && i < 4; ++i) u |= static_cast<std::uint32_t>(p[i]) << (8 * i);
  return u;
}

// LZF (liblzf's format, as PCL writes binary_compressed); every reference and
// length is checked against both buffers.
bool lzf_decompress(const std::uint8_t* in, std::size_t in_size, std::uint8_t* out, std::size_t out_size) {
  std::size_t ip = 0, op = 0;
  while (ip < in_size) {
    std::size_t ctrl = in[ip++];
    if (ctrl < 32) {
      const std::size_t len = ctrl + 1;
      if (len > in_size - ip || len > out_size - op) return false;
      std::memcpy(out + op, in + ip, len);
      ip += len;
      op += len;
    } else {
      std::size_t len = ctrl >> 5;
      std::size_t back = (ctrl & 0x1f) << 8;
      if (len == 7) {
        if (ip >= in_size) return false;
        len += in[ip++];
      }
      if (ip >= in_size) return false;
      back += in[ip++];
      len += 2;
      if (back + 1 > op || len > out_size - op) return false;
      std::size_t ref = op - back - 1;
      for (std::size_t i = 0; i < len; ++i) out[op++] = out[ref++];
    }
  }
  return op == out_size;
}

CloudFrame parse_pcd(const std::string& bytes, const std::string& source, const DepthImageOptions& options) {
  LineReader lines(bytes);
  std::vector<PcdField> fields;
  std::vector<std::string> seen;
  std::uint64_t width = 0, height = 1, points = 0;
  bool have_points = false;
  std::string data;
  std::string line;
  auto at = [&](int n) { return source + ":" + std::to_string(n); };
  auto bad = [&](const std::string& message) {
    throw CloudFileError(at(lines.line_number()) + ": not a valid pcd file: " + message);
  };
  auto count_of = [&](const std::string& key, const std::string& word) {
    std::uint64_t v = 0;
    if (!parse_count(word, v)) bad(key + ": expected a whole number >= 0, got '" + word.substr(0, 40) + "'");
    return v;
  };
  while (data.empty()) {
    if (!lines.next(line)) {
      for (const char* r : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"})
        if (std::find(seen.begin(), seen.end(), r) == seen.end())
          throw CloudFileError(source + ": not a valid pcd file: the header has no " + std::string(r) + " line");
    }
    if (lines.line_number() > 256) bad("no DATA line in the first 256 lines");
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> words = split_words(line);
    if (words.empty()) continue;
    const std::string& key = words[0];
    static const std::vector<std::string> known{"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                                                "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      bad("expected a header line (VERSION, FIELDS, SIZE, TYPE, COUNT, WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA), got '" +
          line.substr(0, 40) + "'");
    }
    if (std::find(seen.begin(), seen.end(), key) != seen.end()) bad(key + " given twice");
    seen.push_back(key);
    const std::size_t n = words.size() - 1;
    if (key == "FIELDS") {
      if (n == 0 || n > 256) bad("FIELDS: expected 1 to 256 names, got " + std::to_string(n));
      for (std::size_t i = 1; i < words.size(); ++i) {
        PcdField f;
        f.name = words[i];
        fields.push_back(f);
      }
    } else if (key == "SIZE" || key == "TYPE" || key == "COUNT") {
      if (fields.empty()) bad(key + " before FIELDS");
      if (n != fields.size())
        bad(key + ": " + std::to_string(n) + " values for " + std::to_string(fields.size()) + " FIELDS");
      for (std::size_t i = 0; i < n; ++i) {
        const std::string& w = words[i + 1];
        if (key == "SIZE") {
          fields[i].size = count_of("SIZE", w);
          if (fields[i].size != 1 && fields[i].size != 2 && fields[i].size != 4 && fields[i].size != 8)
            bad("SIZE of '" + fields[i].name + "': expected 1, 2, 4 or 8, got " + w);
        } else if (key == "TYPE") {
          if (w != "F" && w != "I" && w != "U") bad("TYPE of '" + fields[i].name + "': expected F, I or U, got '" + w + "'");
          fields[i].type = w[0];
        } else {
          fields[i].count = count_of("COUNT", w);
          if (fields[i].count < 1 || fields[i].count > 4096)
            bad("COUNT of '" + fields[i].name + "': expected 1 to 4096, got " + w);
        }
      }
    } else if (key == "WIDTH" || key == "HEIGHT" || key == "POINTS") {
      if (n != 1) bad(key + ": expected one number, got " + std::to_string(n));
      const std::uint64_t v = count_of(key, words[1]);
      if (key == "WIDTH") width = v;
      if (key == "HEIGHT") height = v;
      if (key == "POINTS") {
        points = v;
        have_points = true;
      }
    } else if (key == "DATA") {
      if (n != 1) bad("DATA: expected ascii, binary or binary_compressed");
      data = words[1];
      if (data != "ascii" && data != "binary" && data != "binary_compressed") {
        throw CloudFileError(source + ": not a valid pcd file: DATA must be ascii, binary or binary_compressed, got '" +
                             data.substr(0, 40) + "'");
      }
    }
  }
  for (const char* r : {"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS"})
    if (std::find(seen.begin(), seen.end(), r) == seen.end())
      throw CloudFileError(source + ": not a valid pcd file: the header has no " + std::string(r) + " line");
  (void)have_points;
  if (width > 0xffffffffu || height > 0xffffffffu || width * height != points) {
    throw CloudFileError(source + ": not a valid pcd file: WIDTH x HEIGHT = " +
                         (width > 0xffffffffu || height > 0xffffffffu ? std::string("(too large)")
                                                                      : std::to_string(width * height)) +
                         " but POINTS = " + std::to_string(points));
  }
  check_point_count(source, points, options, "POINTS");
  std::uint64_t point_size = 0, values_per_point = 0;
  for (auto& f : fields) {
    f.offset = point_size;
    point_size += f.size * f.count;
    values_per_point += f.count;
  }
  auto find = [&](const std::string& name) -> const PcdField* {
    for (const auto& f : fields)
      if (f.name == name) return &f;
    return nullptr;
  };
  const PcdField* xyz[3] = {find("x"), find("y"), find("z")};
  for (int i = 0; i < 3; ++i) {
    const char* name = i == 0 ? "x" : i == 1 ? "y" : "z";
    if (!xyz[i]) fail(source, std::string("the cloud has no '") + name + "' field");
    if (xyz[i]->type != 'F' || (xyz[i]->size != 4 && xyz[i]->size != 8) || xyz[i]->count != 1) {
      fail(source, std::string("field '") + name + "' must be a float (TYPE F, SIZE 4 or 8, COUNT 1), got TYPE " +
                       xyz[i]->type + " SIZE " + std::to_string(xyz[i]->size) + " COUNT " +
                       std::to_string(xyz[i]->count));
    }
  }
  const PcdField* rgb = find("rgb") ? find("rgb") : find("rgba");
  if (rgb && (rgb->size != 4 || rgb->count != 1)) rgb = nullptr;  // not a packed colour: ignored

  CloudFrame frame;
  frame.source = source;
  frame.width = static_cast<std::uint32_t>(width);
  frame.height = std::max<std::uint32_t>(static_cast<std::uint32_t>(height), 1);
  const std::size_t n = static_cast<std::size_t>(points);
  const std::size_t data_start = lines.position();
  const std::size_t left = bytes.size() - data_start;

  // Fills frame from one point's bytes at `p` (binary) with per-field strides.
  auto take_binary = [&](const std::uint8_t* base, std::uint64_t stride_point, std::uint64_t stride_field_base,
                         bool soa) {
    frame.xyz.resize(3 * n);
    if (rgb) frame.rgb.resize(3 * n);
    auto addr = [&](const PcdField& f, std::size_t i) {
      return soa ? base + f.offset * points + i * f.size * f.count : base + i * stride_point + f.offset;
    };
    (void)stride_field_base;
    for (std::size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) frame.xyz[3 * i + k] = static_cast<float>(element_value(*xyz[k], addr(*xyz[k], i)));
      if (rgb) {
        const std::uint32_t c = element_bits(*rgb, addr(*rgb, i));
        frame.rgb[3 * i] = static_cast<std::uint8_t>(c >> 16);
        frame.rgb[3 * i + 1] = static_cast<std::uint8_t>(c >> 8);
        frame.rgb[3 * i + 2] = static_cast<std::uint8_t>(c);
      }
    }
  };

  if (data == "binary") {
    if (point_size != 0 && points > left / point_size)
      fail(source, "not a valid pcd file: binary data of " + std::to_string(points) + " points x " +
                       std::to_string(point_size) + " bytes needs " + std::to_string(points * point_size) +
                       " bytes, the file has " + std::to_string(left) + " after the header");
    take_binary(reinterpret_cast<const std::uint8_t*>(bytes.data() + data_start), point_size, 0, false);
  } else if (data == "binary_compressed") {
    if (left < 8) fail(source, "not a valid pcd file: binary_compressed data needs an 8-byte size header, the file has " +
                               std::to_string(left) + " bytes after the header");
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data() + data_start);
    const std::uint32_t compressed = static_cast<std::uint32_t>(p[0] | p[1] << 8 | p[2] << 16) |
                                     static_cast<std::uint32_t>(p[3]) << 24;
    const std::uint32_t uncompressed = static_cast<std::uint32_t>(p[4] | p[5] << 8 | p[6] << 16) |
                                       static_cast<std::uint32_t>(p[7]) << 24;
    if (uncompressed != points * point_size)
      fail(source, "not a valid pcd file: binary_compressed uncompressed size " + std::to_string(uncompressed) +
                       " but " + std::to_string(points) + " points x " + std::to_string(point_size) + " bytes = " +
                       std::to_string(points * point_size));
    if (compressed > left - 8)
      fail(source, "not a valid pcd file: binary_compressed compressed size " + std::to_string(compressed) +
                       " but only " + std::to_string(left - 8) + " bytes follow");
    if (points > 0 && compressed == 0) fail(source, "not a valid pcd file: binary_compressed compressed size 0 for " +
                                                std::to_string(points) + " points");
    // LZF expands at most ~256x: a size that claims more is refused before allocating.
    if (static_cast<std::uint64_t>(uncompressed) > (static_cast<std::uint64_t>(compressed) + 16) * 256)
      fail(source, "not a valid pcd file: binary_compressed sizes " + std::to_string(compressed) + " -> " +
                       std::to_string(uncompressed) + " are impossible for LZF");
    std::vector<std::uint8_t> raw(uncompressed);
    if (!lzf_decompress(p + 8, compressed, raw.data(), raw.size()))
      fail(source, "not a valid pcd file: binary_compressed data does not decompress to " +
                       std::to_string(uncompressed) + " bytes");
    take_binary(raw.data(), 0, 0, true);
  } else {
    frame.xyz.resize(3 * n);
    if (rgb) frame.rgb.resize(3 * n);
    // Where each field's first value sits on a line.
    std::vector<std::size_t> first(fields.size());
    for (std::size_t i = 0, v = 0; i < fields.size(); v += fields[i].count, ++i) first[i] = v;
    auto index_of = [&](const PcdField* f) { return first[static_cast<std::size_t>(f - fields.data())]; };
    const std::size_t ix[3] = {index_of(xyz[0]), index_of(xyz[1]), index_of(xyz[2])};
    const std::size_t irgb = rgb ? index_of(rgb) : 0;
    std::vector<double> values(static_cast<std::size_t>(values_per_point));
    std::size_t i = 0;
    while (lines.next(line)) {
      const char* c = line.data();
      const char* end = c + line.size();
      std::size_t k = 0;
      while (true) {
        while (c < end && (*c == ' ' || *c == '\t')) ++c;
        if (c == end) break;
        const char* w = c;
        while (c < end && *c != ' ' && *c != '\t') ++c;
        if (k == values.size()) {
          fail(at(lines.line_number()), "not a valid pcd file: more than the " + std::to_string(values.size()) +
                                            " values a point has (FIELDS x COUNT)");
        }
        if (!parse_number(w, c, values[k]))
          fail(at(lines.line_number()), "not a valid pcd file: expected a number, got '" +
                                            std::string(w, static_cast<std::size_t>(std::min<std::ptrdiff_t>(c - w, 40))) + "'");
        ++k;
      }
      if (k == 0) continue;  // a blank line
      if (k != values.size())
        fail(at(lines.line_number()), "not a valid pcd file: " + std::to_string(k) + " values, a point has " +
                                          std::to_string(values.size()) + " (FIELDS x COUNT)");
      if (i == n)
        fail(at(lines.line_number()), "not a valid pcd file: more data lines than POINTS (" + std::to_string(n) + ")");
      for (int d = 0; d < 3; ++d) frame.xyz[3 * i + d] = static_cast<float>(values[ix[d]]);
      if (rgb) {
        std::uint32_t bits = 0;
        if (rgb->type == 'F') {
          const float f = static_cast<float>(values[irgb]);
          std::memcpy(&bits, &f, 4);
        } else if (values[irgb] >= 0 && values[irgb] <= 4294967295.0) {
          bits = static_cast<std::uint32_t>(values[irgb]);
        }
        frame.rgb[3 * i] = static_cast<std::uint8_t>(bits >> 16);
        frame.rgb[3 * i + 1] = static_cast<std::uint8_t>(bits >> 8);
        frame.rgb[3 * i + 2] = static_cast<std::uint8_t>(bits);
      }
      ++i;
    }
    if (i != n)
      fail(source, "not a valid pcd file: " + std::to_string(i) + " data lines but POINTS = " + std::to_string(n));
  }
  return frame;
}

// ---------------------------------------------------------------------------
// PLY (http://paulbourke.net/dataformats/ply/): the vertex element's x, y, z
// (float or double) and red, green, blue; the elements before it are skipped.

struct PlyProperty {
  std::string name;
  int size = 0;         // bytes of the value (or of a list's items)
  bool is_float = false;
  bool is_signed = false;
  bool is_list = false;
  int count_size = 0;   // bytes of a list's count
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

bool ply_type(const std::string& t, int& size, bool& is_float, bool& is_signed) {
  static const struct { const char* a; const char* b; int size; bool f; bool s; } types[] = {
      {"char", "int8", 1, false, true},     {"uchar", "uint8", 1, false, false}, {"short", "int16", 2, false, true},
      {"ushort", "uint16", 2, false, false}, {"int", "int32", 4, false, true},    {"uint", "uint32", 4, false, false},
      {"float", "float32", 4, true, true},   {"double", "float64", 8, true, true}};
  for (const auto& e : types) {
    if (t == e.a || t == e.b) {
      size = e.size;
      is_float = e.f;
      is_signed = e.s;
      return true;
    }
  }
  return false;
}

double ply_value(const std::uint8_t* p, int size, bool is_float, bool is_signed, bool big_endian) {
  return decode_number(p, static_cast<std::size_t>(size), is_float, is_signed, big_endian);
}

CloudFrame parse_ply(const std::string& bytes, const std::string& source, const DepthImageOptions& options) {
  LineReader lines(bytes);
  std::string line;
  if (!lines.next(line) || line != "ply") fail(source, "not a valid ply file: it does not start with 'ply'");
  auto bad = [&](const std::string& message) {
    throw CloudFileError(source + ":" + std::to_string(lines.line_number()) + ": not a valid ply file: " + message);
  };
  std::string format;
  std::vector<PlyElement> elements;
  while (true) {
    if (!lines.next(line)) fail(source, "not a valid ply file: the header has no end_header line");
    if (lines.line_number() > 1024) bad("no end_header in the first 1024 lines");
    const std::vector<std::string> w = split_words(line);
    if (w.empty() || w[0] == "comment" || w[0] == "obj_info") continue;
    if (w[0] == "end_header") break;
    if (w[0] == "format") {
      if (w.size() != 3 || (w[1] != "ascii" && w[1] != "binary_little_endian" && w[1] != "binary_big_endian"))
        bad("format: expected ascii, binary_little_endian or binary_big_endian, got '" + line.substr(0, 40) + "'");
      format = w[1];
    } else if (w[0] == "element") {
      PlyElement e;
      if (w.size() != 3 || !parse_count(w[2], e.count))
        bad("element: expected 'element NAME COUNT' with a whole COUNT >= 0, got '" + line.substr(0, 40) + "'");
      e.name = w[1];
      elements.push_back(e);
    } else if (w[0] == "property") {
      if (elements.empty()) bad("property before any element");
      PlyProperty p;
      bool ok = false;
      if (w.size() == 5 && w[1] == "list") {
        bool f = false, s = false;
        int count_size = 0;
        ok = ply_type(w[2], count_size, f, s) && !f && ply_type(w[3], p.size, p.is_float, p.is_signed);
        p.is_list = true;
        p.count_size = count_size;
        p.name = w[4];
      } else if (w.size() == 3) {
        ok = ply_type(w[1], p.size, p.is_float, p.is_signed);
        p.name = w[2];
      }
      if (!ok) bad("property: expected 'property TYPE NAME' or 'property list TYPE TYPE NAME', got '" +
                   line.substr(0, 60) + "'");
      elements.back().properties.push_back(p);
    } else {
      bad("unknown header line '" + line.substr(0, 40) + "'");
    }
  }
  if (format.empty()) fail(source, "not a valid ply file: the header has no format line");
  const PlyElement* vertex = nullptr;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex = &e;
  if (!vertex) fail(source, "not a valid ply file: no vertex element");
  check_point_count(source, vertex->count, options, "vertex count");
  int ix[6] = {-1, -1, -1, -1, -1, -1};  // x y z red green blue
  static const char* names[6] = {"x", "y", "z", "red", "green", "blue"};
  for (std::size_t i = 0; i < vertex->properties.size(); ++i)
    for (int k = 0; k < 6; ++k)
      if (vertex->properties[i].name == names[k] && !vertex->properties[i].is_list) ix[k] = static_cast<int>(i);
  for (int k = 0; k < 3; ++k) {
    if (ix[k] < 0) fail(source, std::string("the cloud has no '") + names[k] + "' field");
    if (!vertex->properties[static_cast<std::size_t>(ix[k])].is_float)
      fail(source, std::string("vertex property '") + names[k] + "' must be float or double");
  }
  const bool has_rgb = ix[3] >= 0 && ix[4] >= 0 && ix[5] >= 0;
  const bool binary = format != "ascii";
  const bool big = format == "binary_big_endian";
  // A binary vertex of scalar properties has a fixed size: the count must fit the file.
  std::uint64_t min_row = 0;
  for (const auto& p : vertex->properties) min_row += p.is_list ? static_cast<std::uint64_t>(p.count_size) : static_cast<std::uint64_t>(p.size);
  const std::size_t left = bytes.size() - lines.position();
  if (binary && min_row > 0 && vertex->count > left / min_row)
    fail(source, "not a valid ply file: " + std::to_string(vertex->count) + " vertices of at least " +
                     std::to_string(min_row) + " bytes do not fit the " + std::to_string(left) + " bytes of data");
  if (!binary && vertex->count > left / 2 + 1)
    fail(source, "not a valid ply file: " + std::to_string(vertex->count) + " vertices cannot fit the " +
                     std::to_string(left) + " bytes of data");

  CloudFrame frame;
  frame.source = source;
  frame.width = static_cast<std::uint32_t>(vertex->count);
  frame.height = 1;
  const std::size_t n = static_cast<std::size_t>(vertex->count);
  frame.xyz.resize(3 * n);
  if (has_rgb) frame.rgb.resize(3 * n);
  std::size_t pos = lines.position();
  std::vector<double> row;
  // PCL writes an organized cloud's size as a `camera` element after the
  // vertices (viewportx, viewporty); it is read so the organization survives.
  const PlyElement* camera = nullptr;
  for (const auto& e : elements)
    if (e.name == "camera" && e.count == 1 && &e > vertex) camera = &e;
  double viewport[2] = {0, 0};
  for (const auto& e : elements) {
    const bool is_vertex = &e == vertex;
    const bool keep = is_vertex || &e == camera;
    if (binary && e.properties.empty()) continue;  // zero bytes per element: nothing to skip
    for (std::uint64_t r = 0; r < e.count; ++r) {
      row.clear();
      if (binary) {
        for (const auto& p : e.properties) {
          std::uint64_t items = 1;
          if (p.is_list) {
            if (static_cast<std::size_t>(p.count_size) > bytes.size() - pos)
              fail(source, "not a valid ply file: the data ends inside element '" + e.name + "' " + std::to_string(r));
            const double c = ply_value(reinterpret_cast<const std::uint8_t*>(bytes.data() + pos), p.count_size, false,
                                       false, big);
            pos += static_cast<std::size_t>(p.count_size);
            items = static_cast<std::uint64_t>(c);
          }
          const std::uint64_t need = items * static_cast<std::uint64_t>(p.size);
          if (need > bytes.size() - pos)
            fail(source, "not a valid ply file: the data ends inside element '" + e.name + "' " + std::to_string(r));
          if (keep && !p.is_list)
            row.push_back(ply_value(reinterpret_cast<const std::uint8_t*>(bytes.data() + pos), p.size, p.is_float,
                                    p.is_signed, big));
          else if (keep)
            row.push_back(0.0);
          pos += static_cast<std::size_t>(need);
        }
      } else {
        // One line per element; a vertex line holds exactly its scalar properties.
        std::string text;
        do {
          if (pos >= bytes.size())
            fail(source, "not a valid ply file: the data ends inside element '" + e.name + "' " + std::to_string(r));
          const std::size_t nl = bytes.find('\n', pos);
          const std::size_t end = nl == std::string::npos ? bytes.size() : nl;
          text.assign(bytes, pos, end - pos);
          pos = nl == std::string::npos ? bytes.size() : nl + 1;
        } while (split_words(text).empty());
        if (!keep) continue;
        const std::vector<std::string> words = split_words(text);
        if (words.size() != e.properties.size())
          fail(source, "not a valid ply file: " + e.name + " " + std::to_string(r) + " has " + std::to_string(words.size()) +
                           " values, expected " + std::to_string(e.properties.size()));
        for (const auto& w : words) {
          double v = 0;
          if (!parse_number(w.data(), w.data() + w.size(), v))
            fail(source, "not a valid ply file: vertex " + std::to_string(r) + ": expected a number, got '" +
                             w.substr(0, 40) + "'");
          row.push_back(v);
        }
      }
      if (&e == camera) {
        for (std::size_t i = 0; i < e.properties.size() && i < row.size(); ++i) {
          if (e.properties[i].name == "viewportx") viewport[0] = row[i];
          if (e.properties[i].name == "viewporty") viewport[1] = row[i];
        }
      }
      if (!is_vertex) continue;
      for (int k = 0; k < 3; ++k) frame.xyz[3 * r + k] = static_cast<float>(row[static_cast<std::size_t>(ix[k])]);
      if (has_rgb)
        for (int k = 0; k < 3; ++k) {
          const double c = row[static_cast<std::size_t>(ix[3 + k])];
          frame.rgb[3 * r + k] = static_cast<std::uint8_t>(c >= 0 && c <= 255 ? c : 0);
        }
    }
    if (is_vertex && !camera) break;  // nothing after the vertices is needed
    if (&e == camera) break;
  }
  if (viewport[0] >= 1 && viewport[1] >= 1 && viewport[0] <= 4294967295.0 && viewport[1] <= 4294967295.0 &&
      static_cast<std::uint64_t>(viewport[0]) * static_cast<std::uint64_t>(viewport[1]) == vertex->count) {
    frame.width = static_cast<std::uint32_t>(viewport[0]);
    frame.height = static_cast<std::uint32_t>(viewport[1]);
  }
  return frame;
}

// ---------------------------------------------------------------------------
// Depth PNG: 16-bit grayscale only, its size checked in the IHDR before decoding.

CloudFrame parse_depth_png(const std::string& bytes, const std::string& source, const DepthImageOptions& options) {
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33 || std::memcmp(bytes.data(), kSignature, 8) != 0 || bytes.compare(12, 4, "IHDR") != 0)
    fail(source, "not a readable PNG image");
  auto be32 = [&](std::size_t at) {
    const auto* p = reinterpret_cast<const std::uint8_t*>(bytes.data() + at);
    return static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
           static_cast<std::uint32_t>(p[2]) << 8 | p[3];
  };
  const std::uint64_t width = be32(16), height = be32(20);
  const int bit_depth = static_cast<unsigned char>(bytes[24]);
  const int colour_type = static_cast<unsigned char>(bytes[25]);
  if (bit_depth != 16 || colour_type != 0) {
    static const char* kinds[] = {"grayscale", "?", "RGB", "palette", "grayscale+alpha", "?", "RGBA"};
    const std::string kind = colour_type >= 0 && colour_type <= 6 ? kinds[colour_type] : "unknown";
    fail(source, "a depth image must be 16-bit single-channel grayscale (got a " + std::to_string(bit_depth) + "-bit " +
                     kind + " PNG)");
  }
  check_point_count(source, width * height, options, "image of " + std::to_string(width) + "x" +
                                                         std::to_string(height) + " pixels:");
  if (!options.intrinsics.valid())
    fail(source, "a depth image needs camera intrinsics (fx, fy, cx, cy > 0): give intrinsics or intrinsics_file");
  const std::vector<std::uint8_t> buffer(bytes.begin(), bytes.end());
  cv::Mat image;
  try {
    image = cv::imdecode(buffer, cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    fail(source, std::string("not a readable PNG image: ") + e.what());
  }
  if (image.empty()) fail(source, "not a readable PNG image");
  if (image.type() != CV_16UC1 || static_cast<std::uint64_t>(image.cols) != width ||
      static_cast<std::uint64_t>(image.rows) != height) {
    fail(source, "a depth image must be 16-bit single-channel (got OpenCV type " + std::to_string(image.type()) + ")");
  }
  std::vector<std::uint16_t> units(image.begin<std::uint16_t>(), image.end<std::uint16_t>());
  CloudFrame frame = depth_to_cloud(units, image.cols, image.rows, options);
  frame.source = source;
  return frame;
}

}  // namespace

bool CloudFrame::is_dense() const {
  return std::all_of(xyz.begin(), xyz.end(), [](float v) { return std::isfinite(v); });
}

CloudFrame depth_to_cloud(const std::vector<std::uint16_t>& depth_units, std::uint32_t width, std::uint32_t height,
                          const DepthImageOptions& options) {
  if (!options.intrinsics.valid()) {
    throw CloudFileError("a depth image needs camera intrinsics (fx, fy, cx, cy > 0)");
  }
  if (depth_units.size() != static_cast<std::size_t>(width) * height) {
    throw CloudFileError("depth image: " + std::to_string(depth_units.size()) + " pixels for " +
                         std::to_string(width) + "x" + std::to_string(height));
  }
  CloudFrame frame;
  frame.width = width;
  frame.height = height;
  frame.intrinsics = options.intrinsics;
  frame.xyz.resize(3 * depth_units.size());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const auto& k = options.intrinsics;
  for (std::uint32_t v = 0; v < height; ++v) {
    for (std::uint32_t u = 0; u < width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * width + u;
      const double z = depth_units[i] * options.depth_scale_m;
      float* p = &frame.xyz[3 * i];
      if (depth_units[i] == 0) {
        p[0] = p[1] = p[2] = nan;
        continue;
      }
      p[0] = static_cast<float>((u - k.cx) * z / k.fx);
      p[1] = static_cast<float>((v - k.cy) * z / k.fy);
      p[2] = static_cast<float>(z);
    }
  }
  return frame;
}

std::string colour_image_path(const std::string& depth_png) {
  const fs::path p(depth_png);
  return (p.parent_path() / (p.stem().string() + ".color.png")).string();
}

bool is_colour_image_path(const std::string& path) {
  const std::string suffix = ".color.png";
  std::string lower = path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  return lower.size() >= suffix.size() && lower.compare(lower.size() - suffix.size(), suffix.size(), suffix) == 0;
}

CloudFrame parse_cloud_bytes(const std::string& bytes, const std::string& name, const DepthImageOptions& depth) {
  const std::string ext = lower_extension(name);
  CloudFrame frame;
  if (ext == ".png") return parse_depth_png(bytes, name, depth);
  if (ext == ".pcd") {
    frame = parse_pcd(bytes, name, depth);
  } else if (ext == ".ply") {
    frame = parse_ply(bytes, name, depth);
  } else {
    fail(name, "unknown cloud file type '" + ext + "' (expected .pcd, .ply or a 16-bit depth .png)");
  }
  frame.intrinsics = depth.intrinsics;
  return frame;
}

namespace {

// A colour image beside a depth frame (frame_000.png + frame_000.color.png)
// gives the cloud its rgb, pixel for pixel. Checked like the depth image: a
// regular file of bounded size whose PNG header says the depth frame's size,
// before anything is decoded.
void add_colour_beside(CloudFrame& frame, const std::string& depth_path, std::uint64_t max_bytes) {
  const std::string colour = colour_image_path(depth_path);
  std::error_code ec;
  const auto status = fs::status(colour, ec);
  if (ec || !fs::exists(status)) return;
  if (!fs::is_regular_file(status)) fail(colour, "expected a regular file (not a device, FIFO or socket)");
  const auto size = fs::file_size(colour, ec);
  if (ec) fail(colour, "cannot read its size");
  if (size > max_bytes) fail(colour, "file of " + std::to_string(size) + " bytes is larger than max_input_points allows");
  std::ifstream in(colour, std::ios::binary);
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  if (!in || !in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) fail(colour, "read failed");
  static const unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (bytes.size() < 33 || std::memcmp(bytes.data(), kSignature, 8) != 0 || std::memcmp(bytes.data() + 12, "IHDR", 4) != 0)
    fail(colour, "not a readable PNG image");
  auto be32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(bytes[at]) << 24 | static_cast<std::uint32_t>(bytes[at + 1]) << 16 |
           static_cast<std::uint32_t>(bytes[at + 2]) << 8 | bytes[at + 3];
  };
  if (be32(16) != frame.width || be32(20) != frame.height) {
    fail(colour, std::to_string(be32(16)) + "x" + std::to_string(be32(20)) + ", but its depth frame " + depth_path +
                     " is " + std::to_string(frame.width) + "x" + std::to_string(frame.height));
  }
  cv::Mat bgr;
  try {
    bgr = cv::imdecode(bytes, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {
    fail(colour, std::string("not a readable colour image: ") + e.what());
  }
  if (bgr.empty() || static_cast<std::uint32_t>(bgr.cols) != frame.width || static_cast<std::uint32_t>(bgr.rows) != frame.height)
    fail(colour, "not a readable colour image");
  frame.rgb.resize(3 * static_cast<std::size_t>(bgr.cols) * bgr.rows);
  for (int v = 0; v < bgr.rows; ++v) {
    const auto* row = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < bgr.cols; ++u) {
      std::uint8_t* out = &frame.rgb[3 * (static_cast<std::size_t>(v) * bgr.cols + u)];
      out[0] = row[u][2];
      out[1] = row[u][1];
      out[2] = row[u][0];
    }
  }
}

}  // namespace

CloudFrame load_cloud_file(const std::string& path, const DepthImageOptions& depth) {
  std::error_code ec;
  const auto status = fs::status(path, ec);
  if (ec || !fs::exists(status)) fail(path, "no such file");
  if (fs::is_directory(status)) fail(path, "is a folder, not a cloud file");
  const std::string ext = lower_extension(path);
  if (ext != ".png" && ext != ".pcd" && ext != ".ply")
    fail(path, "unknown cloud file type '" + ext + "' (expected .pcd, .ply or a 16-bit depth .png)");
  if (!fs::is_regular_file(status)) fail(path, "expected a regular file (not a device, FIFO or socket)");
  // The largest file max_points can need: 4096 values of 8 bytes (or ~24 text
  // characters) per point would be absurd; 1 KiB per point plus a header is generous.
  const std::uint64_t max_bytes = depth.max_points * 1024 + (1u << 20);
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open");
  const auto size = fs::file_size(path, ec);
  if (ec) fail(path, "cannot read its size");
  if (size > max_bytes)
    fail(path, "file of " + std::to_string(size) + " bytes is larger than max_input_points allows (" +
                   std::to_string(max_bytes) + ")");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  if (!in.read(bytes.data(), static_cast<std::streamsize>(size))) fail(path, "read failed");
  CloudFrame frame = parse_cloud_bytes(bytes, path, depth);
  if (ext == ".png") add_colour_beside(frame, path, max_bytes);
  return frame;
}

std::vector<std::string> expand_cloud_paths(const std::string& pattern) {
  std::vector<std::string> out;
  auto is_cloud = [](const fs::path& p) {
    const std::string e = lower_extension(p.string());
    if (is_colour_image_path(p.string())) return false;  // a depth frame's colour, not a frame
    return e == ".pcd" || e == ".ply" || e == ".png";
  };
  if (fs::is_directory(pattern)) {
    for (const auto& e : fs::directory_iterator(pattern)) {
      if (e.is_regular_file() && is_cloud(e.path())) out.push_back(e.path().string());
    }
  } else if (pattern.find_first_of("*?[") != std::string::npos) {
    const fs::path p(pattern);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const std::string name_pattern = p.filename().string();
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(dir, ec)) {
      if (e.is_regular_file() && !is_colour_image_path(e.path().string()) &&
          fnmatch(name_pattern.c_str(), e.path().filename().c_str(), 0) == 0) {
        out.push_back(e.path().string());
      }
    }
  } else if (fs::exists(pattern)) {
    out.push_back(pattern);
  }
  std::sort(out.begin(), out.end());
  if (out.empty()) throw CloudFileError(pattern + ": no .pcd, .ply or .png file matches");
  return out;
}

void save_pcd(const std::string& path, const CloudFrame& frame) {
  pcl::PointCloud<pcl::PointXYZ> cloud;
  cloud.width = frame.width;
  cloud.height = frame.height;
  cloud.is_dense = frame.is_dense();
  cloud.resize(static_cast<std::size_t>(frame.width) * frame.height);
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    cloud[i].x = frame.xyz[3 * i];
    cloud[i].y = frame.xyz[3 * i + 1];
    cloud[i].z = frame.xyz[3 * i + 2];
  }
  if (pcl::io::savePCDFileBinary(path, cloud) < 0) throw CloudFileError(path + ": cannot write");
}

Intrinsics load_intrinsics_file(const std::string& path) {
  YAML::Node n;
  try {
    n = parse_yaml_text(read_config_file(path), path);
  } catch (const ConfigError& e) {
    throw CloudFileError(std::string(e.what()) + " (intrinsics file)");
  }
  Intrinsics k;
  try {
    if (n["K"]) {
      k.fx = n["K"][0].as<double>();
      k.cx = n["K"][2].as<double>();
      k.fy = n["K"][4].as<double>();
      k.cy = n["K"][5].as<double>();
    } else {
      k.fx = n["fx"].as<double>();
      k.fy = n["fy"].as<double>();
      k.cx = n["cx"].as<double>();
      k.cy = n["cy"].as<double>();
    }
  } catch (const YAML::Exception& e) {
    throw CloudFileError(path + ": intrinsics need fx, fy, cx, cy (or K): " + e.what());
  }
  if (!k.valid()) throw CloudFileError(path + ": intrinsics fx and fy must be > 0");
  return k;
}

}  // namespace cloud_io
}  // namespace vacgrasp
