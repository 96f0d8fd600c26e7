#include <vacgrasp/plc/result_block.hpp>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace vacgrasp::plc {

void put_f32(std::uint16_t* at, float v, WordOrder order) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &v, sizeof bits);
  put_u32(at, bits, order);
}

std::int32_t saturate_i32(double v) {
  if (std::isnan(v)) return 0;
  const double r = std::round(v);
  if (r >= static_cast<double>(std::numeric_limits<std::int32_t>::max())) return std::numeric_limits<std::int32_t>::max();
  if (r <= static_cast<double>(std::numeric_limits<std::int32_t>::min())) return std::numeric_limits<std::int32_t>::min();
  return static_cast<std::int32_t>(r);
}

std::uint16_t saturate_u16(double v) {
  if (std::isnan(v) || v <= 0) return 0;
  const double r = std::round(v);
  return r >= 65535.0 ? 65535 : static_cast<std::uint16_t>(r);
}

EulerZyxDeg euler_zyx_deg(const vg::Quaternion& q_in) {
  double w = q_in.w(), x = q_in.x(), y = q_in.y(), z = q_in.z();
  const double n = std::sqrt(w * w + x * x + y * y + z * z);
  if (!(n > 0)) return {};
  w /= n, x /= n, y /= n, z /= n;
  // Rotation matrix entries used by the ZYX decomposition.
  const double r00 = 1 - 2 * (y * y + z * z), r10 = 2 * (x * y + w * z), r20 = 2 * (x * z - w * y);
  const double r21 = 2 * (y * z + w * x), r22 = 1 - 2 * (x * x + y * y);
  constexpr double kDeg = 180.0 / M_PI;
  EulerZyxDeg e;
  e.a = std::atan2(r10, r00) * kDeg;
  e.b = std::asin(std::clamp(-r20, -1.0, 1.0)) * kDeg;
  e.c = std::atan2(r21, r22) * kDeg;
  return e;
}

namespace {

std::uint16_t reason_code(const vg::Grasp& g) {
  if (g.feasible()) return g.has_vacuum_level() ? kReasonOk : kReasonNoVacuumLevel;
  const std::uint32_t f = g.reject_flags();
  if (f & vg::REJECT_OFF_SURFACE) return kReasonOffSurface;
  if (f & vg::REJECT_NO_SEAL) return kReasonNoSeal;
  if (f & vg::REJECT_FORCE) return kReasonForce;
  if (f & vg::REJECT_MOMENT) return kReasonMoment;
  if (f & vg::REJECT_NO_SURFACE) return kReasonNoSurface;
  return kReasonOther;
}

}  // namespace

PickRecord make_pick_record(const vg::Grasp& g, const std::vector<std::string>& levels, const ObjectSummary* object) {
  PickRecord r;
  r.object_id = static_cast<std::uint16_t>(std::min<std::uint32_t>(g.object_id(), 65535));
  if (g.feasible()) r.flags |= kPickFeasible;
  if (object) {
    if (object->quality_flags & vg::QUALITY_MERGED_SUSPECTED) r.flags |= kPickMergedSuspected;
    if (object->quality_flags & vg::QUALITY_CUT_BY_BORDER) r.flags |= kPickCutByBorder;
    if (object->quality_flags & vg::QUALITY_FEW_POINTS) r.flags |= kPickFewPoints;
    r.mass_g = saturate_u16(object->mass_kg * 1000.0);
  }
  const auto& p = g.tcp_in_rcs().position();
  r.x_um = saturate_i32(p.x() * 1e6);
  r.y_um = saturate_i32(p.y() * 1e6);
  r.z_um = saturate_i32(p.z() * 1e6);
  const EulerZyxDeg e = euler_zyx_deg(g.tcp_in_rcs().orientation());
  r.a_mdeg = saturate_i32(e.a * 1000.0);
  r.b_mdeg = saturate_i32(e.b * 1000.0);
  r.c_mdeg = saturate_i32(e.c * 1000.0);
  if (g.has_vacuum_level()) {
    const auto it = std::find(levels.begin(), levels.end(), g.vacuum_level().name());
    r.vacuum_level = it == levels.end() ? 0 : static_cast<std::uint16_t>(it - levels.begin() + 1);
    r.setpoint_mbar = saturate_u16(g.vacuum_level().pressure_bar() * 1000.0);
  }
  r.force_min_mn = saturate_i32(g.vacuum_force_min_n() * 1000.0);
  r.reason = reason_code(g);
  return r;
}

std::vector<PickRecord> make_pick_records(const vg::GraspCommand& command, const std::vector<std::string>& levels,
                                          const std::vector<ObjectSummary>& objects) {
  std::vector<const vg::Grasp*> ranked;
  for (const auto& g : command.grasps()) ranked.push_back(&g);
  std::stable_sort(ranked.begin(), ranked.end(), [](const vg::Grasp* a, const vg::Grasp* b) { return a->rank() < b->rank(); });
  std::vector<PickRecord> out;
  for (const vg::Grasp* g : ranked) {
    if (out.size() == kMaxPicks) break;
    const ObjectSummary* object = nullptr;
    for (const auto& o : objects)
      if (o.id == g->object_id()) object = &o;
    out.push_back(make_pick_record(*g, levels, object));
  }
  return out;
}

ResultBlock encode_result(std::uint16_t result_id, const JobResult& result, WordOrder order) {
  ResultBlock b{};
  auto at = [&b](std::uint16_t address) { return &b[address - kResultBlockBegin]; };
  *at(kResultId) = result_id;
  *at(kResultRequestId) = result.request_id;
  *at(kResultCode) = static_cast<std::uint16_t>(result.code);
  *at(kObjectCount) = result.object_count;
  const std::size_t picks = std::min(result.picks.size(), kMaxPicks);
  *at(kPickCount) = static_cast<std::uint16_t>(picks);
  if (result.frame_stamp_ns > 0) {
    put_u32(at(kFrameTimeS), static_cast<std::uint32_t>(result.frame_stamp_ns / 1000000000), order);
    *at(kFrameTimeMs) = static_cast<std::uint16_t>((result.frame_stamp_ns / 1000000) % 1000);
  }
  *at(kProcessingMs) = static_cast<std::uint16_t>(std::min<std::uint32_t>(result.processing_ms, 65535));
  for (std::size_t k = 0; k < picks; ++k) {
    const PickRecord& p = result.picks[k];
    std::uint16_t* r = at(static_cast<std::uint16_t>(kPickRecords + kPickRecordSize * k));
    r[kPickObjectId] = p.object_id;
    r[kPickFlags] = p.flags;
    put_i32(r + kPickX, p.x_um, order);
    put_i32(r + kPickY, p.y_um, order);
    put_i32(r + kPickZ, p.z_um, order);
    put_i32(r + kPickA, p.a_mdeg, order);
    put_i32(r + kPickB, p.b_mdeg, order);
    put_i32(r + kPickC, p.c_mdeg, order);
    r[kPickVacuumLevel] = p.vacuum_level;
    r[kPickSetpointMbar] = p.setpoint_mbar;
    put_i32(r + kPickForceMin, p.force_min_mn, order);
    r[kPickMassG] = p.mass_g;
    r[kPickReason] = p.reason;
  }
  *at(kResultIdGuard) = result_id;
  return b;
}

}  // namespace vacgrasp::plc
