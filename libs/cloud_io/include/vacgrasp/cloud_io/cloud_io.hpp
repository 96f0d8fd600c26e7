// Reading depth-camera frames from files: .pcd and .ply (own parsers that
// check every header field against the file's size before allocating) and
// 16-bit grayscale depth PNG plus intrinsics (OpenCV). No PCL or OpenCV in
// this header.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace vacgrasp {
namespace cloud_io {

struct Intrinsics {
  double fx = 0, fy = 0, cx = 0, cy = 0;  // pixels; fx = 0 when unknown
  bool valid() const { return fx > 0 && fy > 0; }
};

// x y z float triplets in the camera optical frame, metres, NaN = invalid.
struct CloudFrame {
  std::uint32_t width = 0;   // organized: columns; unorganized: points
  std::uint32_t height = 0;  // organized: rows; unorganized: 1
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgb;  // empty or 3 per point
  Intrinsics intrinsics;
  std::string source;        // the file it came from
  bool is_dense() const;
};

// A point count no camera of a cell comes near (a 4K depth image is 8.3 M);
// 16 M points are 192 MB of xyz. A file declaring more is refused before any
// allocation, so a 144-byte header cannot ask for gigabytes.
constexpr std::uint64_t kDefaultMaxInputPoints = 16u << 20;

// How to read a file; the limits apply to every kind (.pcd, .ply, .png).
struct DepthImageOptions {
  Intrinsics intrinsics;          // required for depth PNGs
  double depth_scale_m = 0.001;   // metres per depth unit (0.001: millimetres, Kinect/RealSense convention)
  std::uint64_t max_points = kDefaultMaxInputPoints;  // points of a PCD/PLY, pixels of a PNG
};

// Thrown for a missing, unreadable or malformed file; the message names the file.
class CloudFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Reads one file by its extension (.pcd, .ply, .png). Refuses a file that is
// not a regular file, a header that disagrees with the file's size, more
// points than options.max_points, x/y/z that are not floats, and data lines
// that are not numbers or not as many as POINTS; every message names the file.
// A depth PNG takes its colour (rgb) from an 8-bit colour image of the same
// size beside it, when there is one: frame_000.png + frame_000.color.png.
CloudFrame load_cloud_file(const std::string& path, const DepthImageOptions& depth = {});

// The same from bytes in memory (`name` gives the kind by its extension and
// names the source in messages): the fuzz targets' entry point.
CloudFrame parse_cloud_bytes(const std::string& bytes, const std::string& name, const DepthImageOptions& depth = {});

// Back-projects a depth image (row-major, `depth_units` per pixel, 0 = invalid).
CloudFrame depth_to_cloud(const std::vector<std::uint16_t>& depth_units, std::uint32_t width, std::uint32_t height,
                          const DepthImageOptions& options);

// Expands a file, a folder (its .pcd/.ply/.png files) or a glob ("data/*.pcd")
// into a sorted list of files, leaving out colour images (*.color.png, see
// load_cloud_file). Throws CloudFileError when nothing matches.
std::vector<std::string> expand_cloud_paths(const std::string& pattern);

// "frame_000.color.png" for "frame_000.png"; whether a path is such a colour image.
std::string colour_image_path(const std::string& depth_png);
bool is_colour_image_path(const std::string& path);

// Writes an organized or unorganized cloud as binary PCD (tests, tools).
void save_pcd(const std::string& path, const CloudFrame& frame);

// Reads intrinsics from a YAML file: {fx: .., fy: .., cx: .., cy: ..}
// (also accepts a camera_info-style `K: [fx,0,cx, 0,fy,cy, 0,0,1]`).
Intrinsics load_intrinsics_file(const std::string& path);

}  // namespace cloud_io
}  // namespace vacgrasp
