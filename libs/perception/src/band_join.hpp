// A band of one top held by another cluster (band_join.cc).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "internal.hpp"

namespace vacgrasp::perception::detail {

// Clusters of the organized working grid (as join_occluded_parts): two pieces
// of a flat top parallel to the table at one height, with a connected set of a
// third cluster's pixels on their plane next to both while the rest of that
// cluster is off it (a leaning object's cluster took the strip along its
// contact). The same for two pieces of one TILTED top (an object lying tilted
// under another): one plane fitted to both, each piece on it, the plane a top
// (within 45 deg of the table's normal), the band on it and R's rest off it.
// The band's pixels are relabelled to the first piece in `label`;
// returns the group of each cluster; reasons[c] says why c was joined.
std::vector<int> hand_back_top_bands(int W, int H, const std::vector<Eigen::Vector3f>& pts,
                                     std::vector<std::int32_t>& label, int clusters,
                                     const std::vector<std::uint8_t>& rgb, const Plane& table,
                                     const SegmenterConfig& c, std::vector<std::string>* reasons);

}  // namespace vacgrasp::perception::detail
