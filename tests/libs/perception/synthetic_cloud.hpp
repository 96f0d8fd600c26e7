// A rendered synthetic frame as the perception's input, for tests and benches:
// the organized cloud in the camera frame with the renderer's pinhole
// intrinsics, without colour (a caller that wants colour sets rgb itself). One
// definition, so every test and bench hands perception the same thing.
#pragma once

#include <cstdint>

#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

namespace vg_test {

inline vacgrasp::perception::CameraIntrinsics intrinsics_of(const vacgrasp::synthetic::Frame& frame) {
  return {frame.intrinsics.fx, frame.intrinsics.fy, frame.intrinsics.cx, frame.intrinsics.cy};
}

// A view of the frame's own points: the frame must outlive it.
inline vacgrasp::perception::CloudView view_of(const vacgrasp::synthetic::Frame& frame) {
  return {frame.xyz.data(), static_cast<std::uint32_t>(frame.width()), static_cast<std::uint32_t>(frame.height()),
          intrinsics_of(frame)};
}

inline vacgrasp::perception::Cloud cloud_of(const vacgrasp::synthetic::Frame& frame) {
  vacgrasp::perception::Cloud cloud;
  cloud.xyz = frame.xyz;
  cloud.width = static_cast<std::uint32_t>(frame.width());
  cloud.height = static_cast<std::uint32_t>(frame.height());
  cloud.intrinsics = intrinsics_of(frame);
  return cloud;
}

}  // namespace vg_test
