// An image grid for an unorganized cloud (issue 13): re-projection through a
// pinhole estimated from the points themselves, so the organized path
// (organized clustering, side walls, occlusion join, surface fragments) runs on
// clouds that lost their grid (NaNs removed, cropped, sent as a point list).
//
// The cloud must be in a camera frame (CCS of MODEL.md: the camera at the
// origin, z forward), as every depth camera delivers it. Each point's ray
// (x/z, y/z) is a pixel position up to the unknown pinhole: the spacing of
// neighbouring rays gives the pixel pitch (1/fx, 1/fy), their common phase the
// principal point. Where several points fall in one pixel the nearest is kept;
// pixels no point falls in stay NaN (holes). docs/perception.md, "Unorganized clouds".
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "vacgrasp/perception/perception.hpp"

namespace vacgrasp::perception {

struct RegridOptions {
  // Larger clouds are refused (the voxel path strides them): the pass holds
  // about 40 bytes per point. segment() passes SegmenterConfig::max_input_points.
  std::size_t max_points = 2000000;
  // Work and memory bound: 4096 x 4096 pixels, more than any depth camera.
  std::size_t max_pixels = std::size_t{1} << 24;
  // Empty columns / rows added before the grid's first (left / top), the
  // principal point moved with them: the grid a camera whose image starts that
  // many pixels earlier would give. Every point keeps its ray and its place
  // relative to the others; only where the organized path's every-step-th-pixel
  // sub-grid falls on the scene (its phase) changes. For measuring that
  // sensitivity (perception_mosd_origin_bench --phase-shift); segment() and
  // perceive() use 0, 0 (the grid starts at the points' first line).
  std::uint32_t pad_left_px = 0;
  std::uint32_t pad_top_px = 0;
};

struct RegriddedCloud {
  static constexpr std::uint32_t kHole = std::numeric_limits<std::uint32_t>::max();
  bool ok = false;                    // false: `cloud` is empty and `refused` says why
  std::string refused;                // why the cloud was not gridded (empty when ok)
  Cloud cloud;                        // organized: width x height pixels, NaN holes, intrinsics = the estimated pinhole
  std::vector<std::uint32_t> source;  // per pixel: the input index of its point, kHole for holes
  RegridStats stats;
};

// Never throws on bad input: an empty, degenerate or not-single-view cloud is
// refused (ok = false) with the reason. Deterministic (no random sampling).
RegriddedCloud regrid_unorganized(const CloudView& cloud, const RegridOptions& options = {});

}  // namespace vacgrasp::perception
