// Seal check (beyond the paper, the SuctionNet idea): before a cup is put on
// a pose, the measured surface under its lip must be a flat, closed ring.
// A cup on an edge, a gap, a hole or a spot curved tighter than the lip
// would leak. Points are the object's top-surface points in SCS.
#pragma once

#include <string>
#include <vector>

#include <vacgrasp/grasp/problem.hpp>

namespace vacgrasp::grasp {

struct SealCheckParams {
  double ring_band_m = 0.003;          // points within r +/- band/2 of the cup centre are "under the lip"
  double flatness_tolerance_m = 0.0015; // largest distance of a lip point from the lip's fitted plane
  double max_tilt_deg = 10.0;          // largest angle between that plane and the SCS x-y plane
  int sectors = 8;                     // the ring is split into this many equal angular sectors...
  int min_points_per_sector = 1;       // ...and each must hold this many points (else: a gap)
};

struct SealCheckResult {
  bool ok = false;
  std::string reason;            // "" when ok; else what failed, with the numbers
  int points_under_lip = 0;
  int empty_sectors = 0;
  double largest_gap_deg = 0.0;  // widest run of empty sectors
  double max_deviation_m = 0.0;  // from the fitted lip plane
  double tilt_deg = 0.0;
};

// `xyz_scs` holds x y z triplets.
SealCheckResult check_seal(const std::vector<float>& xyz_scs, Vec2 cup_centre_scs, double cup_radius_m,
                           const SealCheckParams& params = {});

// Both cups of a pose; "" when both seal, else which cup and why.
std::string seal_reason(const std::vector<float>& xyz_scs, const SurfacePose& pose, const Gripper& gripper,
                        const SealCheckParams& params = {});

}  // namespace vacgrasp::grasp
