#include <vacgrasp/cloud_io/cloud_io.hpp>

#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>

#include <opencv2/imgcodecs.hpp>
#include <yaml-cpp/yaml.h>

#include <algorithm>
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

bool has_field(const pcl::PCLPointCloud2& blob, const std::string& name) {
  return std::any_of(blob.fields.begin(), blob.fields.end(), [&](const pcl::PCLPointField& f) { return f.name == name; });
}

CloudFrame from_blob(const pcl::PCLPointCloud2& blob, const std::string& path) {
  for (const char* f : {"x", "y", "z"}) {
    if (!has_field(blob, f)) throw CloudFileError(path + ": the cloud has no '" + std::string(f) + "' field");
  }
  CloudFrame frame;
  frame.source = path;
  frame.width = blob.width;
  frame.height = std::max<std::uint32_t>(blob.height, 1);
  const bool has_rgb = has_field(blob, "rgb") || has_field(blob, "rgba");
  const std::size_t n = static_cast<std::size_t>(frame.width) * frame.height;
  frame.xyz.resize(3 * n);
  if (has_rgb) {
    pcl::PointCloud<pcl::PointXYZRGB> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    frame.rgb.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i) {
      frame.xyz[3 * i] = cloud[i].x;
      frame.xyz[3 * i + 1] = cloud[i].y;
      frame.xyz[3 * i + 2] = cloud[i].z;
      frame.rgb[3 * i] = cloud[i].r;
      frame.rgb[3 * i + 1] = cloud[i].g;
      frame.rgb[3 * i + 2] = cloud[i].b;
    }
  } else {
    pcl::PointCloud<pcl::PointXYZ> cloud;
    pcl::fromPCLPointCloud2(blob, cloud);
    for (std::size_t i = 0; i < n; ++i) {
      frame.xyz[3 * i] = cloud[i].x;
      frame.xyz[3 * i + 1] = cloud[i].y;
      frame.xyz[3 * i + 2] = cloud[i].z;
    }
  }
  return frame;
}

// PCL's readers crash on some malformed files (a PCD without a header
// segfaults after "No points to read"), so the header is checked here first,
// with an error that says what is wrong.
void check_pcd_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CloudFileError(path + ": cannot open");
  const std::vector<std::string> required{"FIELDS", "SIZE", "TYPE", "WIDTH", "POINTS", "DATA"};
  std::vector<std::string> seen;
  std::string line;
  int line_number = 0;
  std::size_t width = 0, height = 1, points = 0;
  std::string data;
  while (std::getline(in, line) && line_number < 64) {
    ++line_number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    static const std::vector<std::string> known{"VERSION", "FIELDS", "SIZE", "TYPE", "COUNT",
                                                "WIDTH", "HEIGHT", "VIEWPOINT", "POINTS", "DATA"};
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      throw CloudFileError(path + ":" + std::to_string(line_number) +
                           ": not a valid pcd file: expected a header line (VERSION, FIELDS, SIZE, TYPE, COUNT, "
                           "WIDTH, HEIGHT, VIEWPOINT, POINTS, DATA), got '" + line.substr(0, 40) + "'");
    }
    seen.push_back(key);
    if (key == "WIDTH") words >> width;
    if (key == "HEIGHT") words >> height;
    if (key == "POINTS") words >> points;
    if (key == "DATA") {
      words >> data;
      break;
    }
  }
  for (const auto& r : required) {
    if (std::find(seen.begin(), seen.end(), r) == seen.end()) {
      throw CloudFileError(path + ": not a valid pcd file: the header has no " + r + " line");
    }
  }
  if (data != "ascii" && data != "binary" && data != "binary_compressed") {
    throw CloudFileError(path + ": not a valid pcd file: DATA must be ascii, binary or binary_compressed, got '" +
                         data + "'");
  }
  if (width * height != points) {
    throw CloudFileError(path + ": not a valid pcd file: WIDTH x HEIGHT = " + std::to_string(width * height) +
                         " but POINTS = " + std::to_string(points));
  }
}

void check_ply_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string magic;
  std::getline(in, magic);
  if (!magic.empty() && magic.back() == '\r') magic.pop_back();
  if (magic != "ply") throw CloudFileError(path + ": not a valid ply file: it does not start with 'ply'");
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

CloudFrame load_cloud_file(const std::string& path, const DepthImageOptions& depth) {
  if (!fs::exists(path)) throw CloudFileError(path + ": no such file");
  if (fs::is_directory(path)) throw CloudFileError(path + ": is a folder, not a cloud file");
  const std::string ext = lower_extension(path);
  if (ext == ".png") {
    cv::Mat image = cv::imread(path, cv::IMREAD_ANYDEPTH);
    if (image.empty()) throw CloudFileError(path + ": not a readable PNG image");
    if (image.type() != CV_16UC1) {
      throw CloudFileError(path + ": a depth image must be 16-bit single-channel (got OpenCV type " +
                           std::to_string(image.type()) + ")");
    }
    std::vector<std::uint16_t> units(image.begin<std::uint16_t>(), image.end<std::uint16_t>());
    CloudFrame frame = depth_to_cloud(units, image.cols, image.rows, depth);
    frame.source = path;
    // A colour image beside the depth frame (frame_000.png + frame_000.color.png)
    // gives the cloud its rgb, pixel for pixel.
    const std::string colour = colour_image_path(path);
    if (fs::exists(colour)) {
      cv::Mat bgr = cv::imread(colour, cv::IMREAD_COLOR);
      if (bgr.empty()) throw CloudFileError(colour + ": not a readable colour image");
      if (bgr.cols != image.cols || bgr.rows != image.rows) {
        throw CloudFileError(colour + ": " + std::to_string(bgr.cols) + "x" + std::to_string(bgr.rows) +
                             ", but its depth frame " + path + " is " + std::to_string(image.cols) + "x" +
                             std::to_string(image.rows));
      }
      frame.rgb.resize(3 * units.size());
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
    return frame;
  }
  pcl::PCLPointCloud2 blob;
  int rc = -1;
  if (ext == ".pcd") {
    check_pcd_header(path);
    pcl::PCDReader reader;
    rc = reader.read(path, blob);
  } else if (ext == ".ply") {
    check_ply_header(path);
    pcl::PLYReader reader;
    rc = reader.read(path, blob);
  } else {
    throw CloudFileError(path + ": unknown cloud file type '" + ext + "' (expected .pcd, .ply or a 16-bit depth .png)");
  }
  if (rc < 0) throw CloudFileError(path + ": not a valid " + ext.substr(1) + " file (PCL could not parse it)");
  CloudFrame frame = from_blob(blob, path);
  frame.intrinsics = depth.intrinsics;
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
    n = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw CloudFileError(path + ": cannot read intrinsics: " + e.what());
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
