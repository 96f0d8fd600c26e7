// The schema-driven decoder against bytes from the fastddsgen classes (the
// codec components really use), with the schema text the recorder stores.
#include <gtest/gtest.h>

#include <sstream>

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/cdr/idl.hpp>
#include <vacgrasp/messages.hpp>

#include "test_support.hpp"

using namespace vacgrasp;  // cdr::, idl:: (libs/cdr)

namespace {

std::string decode(const std::string& type, const std::vector<std::uint8_t>& bytes, std::size_t max = 16) {
  const auto defs = idl::Definitions::parse(vacgrasp::message_schema_idl(type), type);
  const idl::StructDef* root = defs.find_struct(type);
  EXPECT_NE(root, nullptr);
  std::ostringstream out;
  cdr::PrintOptions options;
  options.max_elements = max;
  cdr::print_message(*root, bytes.data(), bytes.size(), out, options);
  return out.str();
}

TEST(CdrFastCdr, HandEncodedPointCloudMatchesTheGeneratedCodecByteForByte) {
  vg::PointCloud cloud;
  cloud.header().stamp().sec(103);
  cloud.header().stamp().nanosec(500);
  cloud.header().frame_id("ccs");
  cloud.header().seq(3);
  cloud.header().source_stamp().sec(103);
  cloud.header().source_stamp().nanosec(500);
  cloud.width(10);
  cloud.height(1);
  cloud.is_dense(true);
  for (std::uint32_t i = 0; i < 30; ++i) cloud.xyz().push_back(0.001f * static_cast<float>(i + 3));
  cloud.intrinsics().fx(525.0);
  cloud.intrinsics().fy(525.0);
  cloud.intrinsics().cx(319.5);
  cloud.intrinsics().cy(239.5);
  std::vector<std::uint8_t> bytes;
  vacgrasp::serialize_message(cloud, bytes);
  const auto hand = vgtest::point_cloud_cdr(3, 10);
  // Fast CDR may pad the end; the content must be identical.
  ASSERT_GE(bytes.size(), hand.size());
  EXPECT_TRUE(std::equal(hand.begin(), hand.end(), bytes.begin()));
  EXPECT_NE(decode("vg::PointCloud", bytes).find("cy: 239.5"), std::string::npos);
}

TEST(CdrFastCdr, DecodesGraspCommandWithNestedArraysAndSequencesOfStructs) {
  vg::GraspCommand command;
  command.header().frame_id("rcs");
  command.header().seq(42);
  command.pick_order("highest_first");
  for (std::uint32_t k = 0; k < 2; ++k) {
    vg::Grasp g;
    g.object_id(k + 7);
    g.rank(k);
    g.feasible(k == 0);
    g.reason(k == 0 ? "" : "no seal: 12 of 40 points off plane");
    g.reject_flags(k == 0 ? 0 : 2);
    g.tcp_in_rcs().position().z(0.25 + k);
    g.tcp_in_rcs().orientation().w(1.0);
    g.cup_centers_rcs()[1].y(-0.0125);
    g.vacuum_force_min_n(12.5);
    g.has_vacuum_level(true);
    g.vacuum_level().name("medium");
    g.vacuum_level().pressure_bar(-0.6);
    g.solver("ipopt");
    g.solve_ms(3.25);
    command.grasps().push_back(g);
  }
  std::vector<std::uint8_t> bytes;
  vacgrasp::serialize_message(command, bytes);
  const std::string text = decode("vg::GraspCommand", bytes);
  EXPECT_NE(text.find("  seq: 42\n"), std::string::npos) << text;
  EXPECT_NE(text.find("object_id: 8"), std::string::npos) << text;
  EXPECT_NE(text.find("reason: \"no seal: 12 of 40 points off plane\""), std::string::npos) << text;
  EXPECT_NE(text.find("z: 1.25"), std::string::npos) << text;
  EXPECT_NE(text.find("y: -0.0125"), std::string::npos) << text;
  EXPECT_NE(text.find("solve_ms: 3.25"), std::string::npos) << text;
  EXPECT_NE(text.find("pick_order: \"highest_first\""), std::string::npos) << text;

  // Compare: one field changed beyond tolerance is found by its path.
  vg::GraspCommand other = command;
  other.grasps()[1].vacuum_level().pressure_bar(-0.61);
  std::vector<std::uint8_t> other_bytes;
  vacgrasp::serialize_message(other, other_bytes);
  const auto defs = idl::Definitions::parse(vacgrasp::message_schema_idl("vg::GraspCommand"));
  cdr::CompareOptions options;
  options.abs_tolerance = 1e-3;
  const auto diffs = cdr::compare_messages(*defs.find_struct("vg::GraspCommand"), bytes.data(), bytes.size(),
                                           other_bytes.data(), other_bytes.size(), options);
  ASSERT_EQ(diffs.size(), 1u);
  EXPECT_EQ(diffs[0].path, "grasps[1].vacuum_level.pressure_bar");
  options.abs_tolerance = 0.02;
  EXPECT_TRUE(cdr::compare_messages(*defs.find_struct("vg::GraspCommand"), bytes.data(), bytes.size(),
                                    other_bytes.data(), other_bytes.size(), options).empty());
}

TEST(CdrFastCdr, DecodesObjectEstimateEnumsAndFloatSequences) {
  vg::ObjectEstimate estimate;
  estimate.header().seq(5);
  estimate.table_found(true);
  estimate.table_ccs().normal().z(-1.0);
  vg::EstimatedObject object;
  object.id(3);
  object.mass_source(vg::MASS_GIVEN);
  object.material("cardboard");
  object.top_surface_points_scs({0.5f, 0.25f, 0.0f});
  vg::Point2 p;
  p.x(0.1);
  object.top_surface_polygon_scs().push_back(p);
  object.quality_flags(5);
  estimate.objects().push_back(object);
  estimate.status("");
  std::vector<std::uint8_t> bytes;
  vacgrasp::serialize_message(estimate, bytes);
  const std::string text = decode("vg::ObjectEstimate", bytes);
  EXPECT_NE(text.find("mass_source: MASS_GIVEN"), std::string::npos) << text;
  EXPECT_NE(text.find("top_surface_points_scs: [0.5, 0.25, 0]"), std::string::npos) << text;
  EXPECT_NE(text.find("material: \"cardboard\""), std::string::npos) << text;
  EXPECT_NE(text.find("quality_flags: 5"), std::string::npos) << text;
}

}  // namespace
