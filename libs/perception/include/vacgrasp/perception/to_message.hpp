// A SceneEstimate as the vg::ObjectEstimate topic message: the perception
// component publishes it, and `vacgrasp plan` hands the same message to the
// grasp planner, so both see the same objects.
#pragma once

#include <string>

#include <vacgrasp/messages.hpp>

#include "vacgrasp/perception/perception.hpp"

namespace vacgrasp::perception {

// Fills `out` (reused: its vectors keep their capacity) from `scene`. The
// header, perception_ms and status are the caller's; `status` is set to the
// scene's status joined with its warnings.
void to_message(const SceneEstimate& scene, vg::ObjectEstimate& out);

}  // namespace vacgrasp::perception
