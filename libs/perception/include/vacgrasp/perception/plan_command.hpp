// `vacgrasp plan CLOUD --json`: runs the perception (and the grasp solver when
// built in) on one .pcd / .ply / 16-bit depth PNG and prints one JSON object.
//
//   vacgrasp plan CLOUD [--json] [--cell FILE] [--intrinsics fx,fy,cx,cy | --intrinsics FILE.yaml]
//                 [--depth-scale M_PER_UNIT] [--set NAME.PARAM=VALUE]... [--image OUT.png]
//
// NAME is the component id of the graph: `segmenter` or `object_estimator`.
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace vacgrasp::perception {

// args excludes the program name and the word "plan". Returns the exit code
// (0 = ran, even with no object found; 2 = usage or input error, message on err).
int run_plan_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err);

}  // namespace vacgrasp::perception
