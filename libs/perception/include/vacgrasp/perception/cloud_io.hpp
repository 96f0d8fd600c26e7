// Reading clouds from files (vacgrasp plan, tests, benchmarks). Target vacgrasp_perception_io.
#pragma once

#include <string>
#include <vector>

#include "vacgrasp/perception/perception.hpp"

namespace vacgrasp::perception {

// .pcd / .ply (PCL io; keeps organization) or a 16-bit depth PNG back-projected
// with `intrinsics` (required for PNG) and `depth_scale_m` metres per unit.
// Throws std::runtime_error naming the file and what is wrong.
Cloud read_cloud_file(const std::string& path, const CameraIntrinsics& intrinsics, double depth_scale_m);
// Per-point integer labels of a PCD (field `label`), empty when absent.
std::vector<int> read_pcd_labels(const std::string& path);

}  // namespace vacgrasp::perception
