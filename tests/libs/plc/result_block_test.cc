#include <gtest/gtest.h>

#include <vacgrasp/plc/bridge.hpp>
#include <vacgrasp/plc/result_block.hpp>

#include <cmath>
#include <limits>

namespace plc = vacgrasp::plc;

namespace {

vg::Quaternion quat_zyx(double a_deg, double b_deg, double c_deg) {
  // q = qz(A) * qy(B) * qx(C)
  const double d = M_PI / 360.0;
  const double ca = std::cos(a_deg * d), sa = std::sin(a_deg * d), cb = std::cos(b_deg * d), sb = std::sin(b_deg * d),
               cc = std::cos(c_deg * d), sc = std::sin(c_deg * d);
  vg::Quaternion q;
  q.w(ca * cb * cc + sa * sb * sc);
  q.x(ca * cb * sc - sa * sb * cc);
  q.y(ca * sb * cc + sa * cb * sc);
  q.z(sa * cb * cc - ca * sb * sc);
  return q;
}

}  // namespace

TEST(ResultBlock, EulerZyxIsTheKukaAbcConvention) {
  for (const auto& abc : {std::array<double, 3>{30, 20, 10}, {-120, 45, 170}, {90, 0, 180}, {0, -60, 0}}) {
    const auto e = plc::euler_zyx_deg(quat_zyx(abc[0], abc[1], abc[2]));
    EXPECT_NEAR(e.a, abc[0], 1e-9);
    EXPECT_NEAR(e.b, abc[1], 1e-9);
    EXPECT_NEAR(std::fabs(e.c), std::fabs(abc[2]), 1e-9);
  }
  vg::Quaternion zero;  // all zero: no rotation known, not NaN
  zero.w(0);
  const auto e = plc::euler_zyx_deg(zero);
  EXPECT_EQ(e.a, 0);
}

TEST(ResultBlock, ValuesSaturateInsteadOfWrapping) {
  EXPECT_EQ(plc::saturate_i32(1e12), std::numeric_limits<std::int32_t>::max());
  EXPECT_EQ(plc::saturate_i32(-1e12), std::numeric_limits<std::int32_t>::min());
  EXPECT_EQ(plc::saturate_i32(NAN), 0);
  EXPECT_EQ(plc::saturate_i32(-2.5), -3);
  EXPECT_EQ(plc::saturate_u16(70000), 65535);
  EXPECT_EQ(plc::saturate_u16(-4), 0);
}

TEST(ResultBlock, PickRecordFromAGrasp) {
  vg::Grasp g;
  g.object_id(4);
  g.feasible(true);
  g.tcp_in_rcs().position().x(-0.1234564);
  g.tcp_in_rcs().position().y(2.0);
  g.tcp_in_rcs().position().z(0.5);
  g.tcp_in_rcs().orientation(quat_zyx(30, 20, 10));
  g.has_vacuum_level(true);
  g.vacuum_level().name("III");
  g.vacuum_level().pressure_bar(1.4);
  g.vacuum_force_min_n(10.25);
  plc::ObjectSummary o{4, 1.2345, vg::QUALITY_CUT_BY_BORDER};
  const auto r = plc::make_pick_record(g, {"I", "II", "III"}, &o);
  EXPECT_EQ(r.object_id, 4);
  EXPECT_EQ(r.flags, plc::kPickFeasible | plc::kPickCutByBorder);
  EXPECT_EQ(r.x_um, -123456);
  EXPECT_EQ(r.y_um, 2000000);
  EXPECT_EQ(r.a_mdeg, 30000);
  EXPECT_EQ(r.b_mdeg, 20000);
  EXPECT_EQ(r.c_mdeg, 10000);
  EXPECT_EQ(r.vacuum_level, 3);
  EXPECT_EQ(r.setpoint_mbar, 1400);
  EXPECT_EQ(r.force_min_mn, 10250);
  EXPECT_EQ(r.mass_g, 1235);
  EXPECT_EQ(r.reason, plc::kReasonOk);
  EXPECT_EQ(plc::make_pick_record(g, {"I"}, nullptr).vacuum_level, 0) << "a level not in the file: 0";
  g.feasible(false);
  g.reject_flags(vg::REJECT_NO_SEAL | vg::REJECT_MOMENT);
  EXPECT_EQ(plc::make_pick_record(g, {}, nullptr).reason, plc::kReasonNoSeal);
  g.reject_flags(0);
  EXPECT_EQ(plc::make_pick_record(g, {}, nullptr).reason, plc::kReasonOther);
}

TEST(ResultBlock, PicksAreInRankOrderAndAtMostTen) {
  vg::GraspCommand c;
  for (std::uint32_t i = 0; i < 14; ++i) {
    vg::Grasp g;
    g.object_id(100 + i);
    g.rank(13 - i);
    c.grasps().push_back(g);
  }
  const auto picks = plc::make_pick_records(c, {}, {});
  ASSERT_EQ(picks.size(), plc::kMaxPicks);
  EXPECT_EQ(picks[0].object_id, 113);
  EXPECT_EQ(picks[9].object_id, 104);
}

TEST(ResultBlock, EncodingFollowsTheWordOrder) {
  plc::JobResult r;
  r.request_id = 7;
  r.code = -1;
  r.frame_stamp_ns = 1700000000123456789;
  r.processing_ms = 100000;  // saturates
  plc::PickRecord p;
  p.x_um = -2;
  r.picks = {p};
  for (auto order : {plc::WordOrder::kBig, plc::WordOrder::kLittle}) {
    const auto b = plc::encode_result(65535, r, order);
    auto at = [&](std::uint16_t a) { return b[a - plc::kResultBlockBegin]; };
    EXPECT_EQ(at(plc::kResultId), 65535);
    EXPECT_EQ(at(plc::kResultIdGuard), 65535);
    EXPECT_EQ(at(plc::kResultRequestId), 7);
    EXPECT_EQ(at(plc::kResultCode), 0xFFFF);
    EXPECT_EQ(at(plc::kPickCount), 1);
    EXPECT_EQ(plc::get_u32(&b[plc::kFrameTimeS - plc::kResultBlockBegin], order), 1700000000u);
    EXPECT_EQ(at(plc::kFrameTimeMs), 123);
    EXPECT_EQ(at(plc::kProcessingMs), 65535);
    EXPECT_EQ(plc::get_u32(&b[plc::kPickRecords + plc::kPickX - plc::kResultBlockBegin], order), 0xFFFFFFFEu);
  }
  const auto big = plc::encode_result(1, r, plc::WordOrder::kBig);
  EXPECT_EQ(big[plc::kFrameTimeS - plc::kResultBlockBegin], 1700000000u >> 16);
  const auto little = plc::encode_result(1, r, plc::WordOrder::kLittle);
  EXPECT_EQ(little[plc::kFrameTimeS - plc::kResultBlockBegin], 1700000000u & 0xFFFF);
}

TEST(ResultBlock, GripperFileLevelNames) {
  const auto names = plc::load_vacuum_level_names(VACGRASP_SOURCE_DIR "/config/grippers/paper_two_cup.yaml");
  EXPECT_EQ(names, (std::vector<std::string>{"I", "II", "III"}));
  try {
    plc::load_vacuum_level_names("/nonexistent/gripper.yaml");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/gripper.yaml"), std::string::npos) << e.what();
  }
}
