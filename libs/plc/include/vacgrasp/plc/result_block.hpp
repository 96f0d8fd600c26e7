// One job's result as PLC registers: the block 200..410 of docs/plc.md, built
// from the job's messages (GraspCommand, ObjectEstimate) and encoded in the
// configured word order.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <vacgrasp/messages.hpp>
#include <vacgrasp/plc/register_map.hpp>

namespace vacgrasp::plc {

// What the bridge keeps of an ObjectEstimate: the per-object fields a pick
// record needs, without the point data.
struct ObjectSummary {
  std::uint32_t id = 0;
  double mass_kg = 0.0;
  std::uint32_t quality_flags = 0;
};

struct PickRecord {
  std::uint16_t object_id = 0;
  std::uint16_t flags = 0;
  std::int32_t x_um = 0, y_um = 0, z_um = 0;
  std::int32_t a_mdeg = 0, b_mdeg = 0, c_mdeg = 0;
  std::uint16_t vacuum_level = 0;      // 1-based index in the gripper file, 0 none
  std::uint16_t setpoint_mbar = 0;
  std::int32_t force_min_mn = 0;
  std::uint16_t mass_g = 0;
  std::uint16_t reason = kReasonOk;
};

struct JobResult {
  std::uint16_t request_id = 0;
  std::int16_t code = kResultOk;
  std::uint16_t object_count = 0;
  std::int64_t frame_stamp_ns = 0;   // 0: no frame was taken
  std::uint32_t processing_ms = 0;
  std::vector<PickRecord> picks;     // at most kMaxPicks, in pick order
};

using ResultBlock = std::array<std::uint16_t, kResultBlockSize>;

// The block with RESULT_ID and RESULT_ID_GUARD = result_id.
ResultBlock encode_result(std::uint16_t result_id, const JobResult& result, WordOrder order);

// KUKA A/B/C (ZYX Euler, degrees) of a unit quaternion: R = Rz(A) Ry(B) Rx(C).
struct EulerZyxDeg {
  double a = 0, b = 0, c = 0;
};
EulerZyxDeg euler_zyx_deg(const vg::Quaternion& q);

// A grasp as a pick record. `levels`: the vacuum level names of the gripper
// file in file order (empty: index unknown, 0 is written). `object`: the
// estimate of the grasped object, or nullptr.
PickRecord make_pick_record(const vg::Grasp& grasp, const std::vector<std::string>& levels,
                            const ObjectSummary* object);

// Pick records of a command's grasps in rank order (at most kMaxPicks).
std::vector<PickRecord> make_pick_records(const vg::GraspCommand& command, const std::vector<std::string>& levels,
                                          const std::vector<ObjectSummary>& objects);

// Saturating conversions (a PLC never sees a wrapped value).
std::int32_t saturate_i32(double v);
std::uint16_t saturate_u16(double v);

}  // namespace vacgrasp::plc
