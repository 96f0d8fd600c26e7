// Our topics in Foxglove's well-known schemas (JSON encoding), so Foxglove's
// and Lichtblick's 3-D panel shows the scene with no plugin:
//   foxglove.PointCloud       the camera cloud in frame "ccs" (x y z float32, r g b a uint8 when coloured)
//   foxglove.SceneUpdate      each object's box (MVOBB at its OCS pose, frame "ccs"), its id as text,
//                             and the two cups of its grasp as cylinders at the grasp pose (frame "rcs")
//   foxglove.FrameTransforms  rcs -> ccs, from an object's poses in both frames
// The schemas are the texts of @foxglove/schemas (libs/hmi/foxglove_schemas).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include <vacgrasp/messages.hpp>

namespace vacgrasp {
namespace foxglove {

const std::string& point_cloud_schema();
const std::string& scene_update_schema();
const std::string& frame_transforms_schema();

// Every `stride`-th row and column (1: all points); invalid (NaN) points are left out.
std::string point_cloud_json(const vg::PointCloud& cloud, std::uint32_t stride);
// grasps may be null (no command yet, or one for another frame).
std::string scene_update_json(const vg::ObjectEstimate& objects, const vg::GraspCommand* grasps, double cup_radius_m);
// Empty when the estimate has no object (the transform comes from an object's two poses).
std::string frame_transforms_json(const vg::ObjectEstimate& objects);

}  // namespace foxglove
}  // namespace vacgrasp
