#include "vacgrasp/perception/cloud_io.hpp"

#include <filesystem>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>
#include <pcl/point_types.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/conversions.h>

namespace vacgrasp::perception {

namespace {

std::string lower_ext(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& ch : ext) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

bool has_field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields) if (f.name == name) return true;
  return false;
}

}  // namespace

Cloud read_cloud_file(const std::string& path, const CameraIntrinsics& intrinsics, double depth_scale_m) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": no such file");
  if (std::filesystem::is_directory(path)) throw std::runtime_error(path + ": is a directory, not a cloud file");
  const std::string ext = lower_ext(path);
  Cloud cloud;
  cloud.intrinsics = intrinsics;
  if (ext == ".pcd" || ext == ".ply") {
    // PCL's readers print to stderr on garbage; check the magic first so a file
    // that is not a cloud gets our own clear message.
    std::ifstream in(path, std::ios::binary);
    std::string head(16, '\0');
    in.read(&head[0], 16);
    head.resize(static_cast<std::size_t>(in.gcount()));
    const bool looks_pcd = head.rfind("#", 0) == 0 || head.rfind("VERSION", 0) == 0 || head.rfind("FIELDS", 0) == 0;
    const bool looks_ply = head.rfind("ply", 0) == 0;
    if ((ext == ".pcd" && !looks_pcd) || (ext == ".ply" && !looks_ply))
      throw std::runtime_error(path + ": not a " + ext.substr(1) + " point cloud (bad header)");
    pcl::PCLPointCloud2 blob;
    int rc = -1;
    try {
      if (ext == ".pcd") {
        pcl::PCDReader reader;
        rc = reader.read(path, blob);
      } else {
        pcl::PLYReader reader;
        rc = reader.read(path, blob);
      }
    } catch (const std::exception& e) {
      throw std::runtime_error(path + ": cannot read point cloud: " + e.what());
    }
    if (rc < 0) throw std::runtime_error(path + ": cannot read point cloud (PCL reader error " + std::to_string(rc) + ")");
    if (!has_field(blob, "x") || !has_field(blob, "y") || !has_field(blob, "z"))
      throw std::runtime_error(path + ": point cloud has no x y z fields");
    pcl::PointCloud<pcl::PointXYZ> pts;
    pcl::fromPCLPointCloud2(blob, pts);
    cloud.width = pts.width;
    cloud.height = pts.height;
    if (static_cast<std::size_t>(cloud.width) * cloud.height != pts.size()) {
      cloud.width = static_cast<std::uint32_t>(pts.size());
      cloud.height = 1;
    }
    cloud.xyz.resize(3 * pts.size());
    for (std::size_t i = 0; i < pts.size(); ++i) {
      cloud.xyz[3 * i] = pts[i].x;
      cloud.xyz[3 * i + 1] = pts[i].y;
      cloud.xyz[3 * i + 2] = pts[i].z;
    }
    return cloud;
  }
  if (ext == ".png") {
    if (!intrinsics.valid())
      throw std::runtime_error(path + ": a depth PNG needs intrinsics (--intrinsics fx,fy,cx,cy or a yaml file)");
    if (!(depth_scale_m > 0)) throw std::runtime_error("depth scale: expected > 0, got " + std::to_string(depth_scale_m));
    const cv::Mat depth = cv::imread(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_ANYCOLOR);
    if (depth.empty()) throw std::runtime_error(path + ": not a readable image");
    if (depth.type() != CV_16UC1)
      throw std::runtime_error(path + ": expected a 16-bit single-channel depth PNG, got OpenCV type " + std::to_string(depth.type()));
    cloud.width = static_cast<std::uint32_t>(depth.cols);
    cloud.height = static_cast<std::uint32_t>(depth.rows);
    cloud.xyz.assign(3 * static_cast<std::size_t>(depth.cols) * depth.rows, std::numeric_limits<float>::quiet_NaN());
    for (int v = 0; v < depth.rows; ++v)
      for (int u = 0; u < depth.cols; ++u) {
        const std::uint16_t d = depth.at<std::uint16_t>(v, u);
        if (d == 0) continue;
        const double z = d * depth_scale_m;
        const std::size_t i = static_cast<std::size_t>(v) * depth.cols + u;
        cloud.xyz[3 * i] = static_cast<float>((u - intrinsics.cx) * z / intrinsics.fx);
        cloud.xyz[3 * i + 1] = static_cast<float>((v - intrinsics.cy) * z / intrinsics.fy);
        cloud.xyz[3 * i + 2] = static_cast<float>(z);
      }
    return cloud;
  }
  throw std::runtime_error(path + ": unknown cloud format '" + ext + "' (expected .pcd, .ply or a 16-bit depth .png)");
}

std::vector<int> read_pcd_labels(const std::string& path) {
  pcl::PCLPointCloud2 blob;
  pcl::PCDReader reader;
  if (reader.read(path, blob) < 0 || !has_field(blob, "label")) return {};
  pcl::PointCloud<pcl::PointXYZL> pts;
  pcl::fromPCLPointCloud2(blob, pts);
  std::vector<int> out(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) out[i] = static_cast<int>(pts[i].label);
  return out;
}

}  // namespace vacgrasp::perception
