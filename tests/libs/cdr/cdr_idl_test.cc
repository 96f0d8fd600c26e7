#include <gtest/gtest.h>

#include <sstream>

#include <vacgrasp/cdr/cdr.hpp>
#include <vacgrasp/cdr/idl.hpp>

#include "test_support.hpp"

using namespace vacgrasp;  // cdr::, idl:: (libs/cdr)

namespace {

TEST(Idl, OurTopicFilesParseWithIncludesInlined) {
  for (const char* file : {"PointCloud.idl", "ObjectEstimate.idl", "GraspCommand.idl", "VacuumStatus.idl"}) {
    const std::string text = vgtest::schema_text(file);
    EXPECT_EQ(text.find("#include"), std::string::npos);
    EXPECT_EQ(text.find("#ifndef"), std::string::npos);
    const auto defs = idl::Definitions::parse(text, file);
    EXPECT_NE(defs.find_struct("vg::Header"), nullptr) << file;
  }
  const auto defs = idl::Definitions::parse(vgtest::schema_text("GraspCommand.idl"));
  const idl::StructDef* grasp = defs.find_struct("vg::Grasp");
  ASSERT_NE(grasp, nullptr);
  EXPECT_EQ(grasp->extensibility, idl::Extensibility::Final);
  const auto& cups = grasp->members[10];
  EXPECT_EQ(cups.name, "cup_centers_rcs");
  EXPECT_EQ(cups.type->kind, idl::Kind::Array);
  EXPECT_EQ(cups.type->bound, 2u);
  EXPECT_EQ(cups.type->element->struct_def, defs.find_struct("vg::Vector3"));
  bool found = false;
  for (const auto& c : defs.constants())
    if (c.name == "vg::REJECT_MOMENT") {
      found = true;
      EXPECT_EQ(c.integer, 8);
    }
  EXPECT_TRUE(found);
  const auto status = idl::Definitions::parse(vgtest::schema_text("VacuumStatus.idl"));
  ASSERT_NE(status.find_enum("vg::GripperState"), nullptr);
  EXPECT_EQ(status.find_enum("vg::GripperState")->name_of(4), "GRIPPER_FAULT");
}

TEST(Idl, SyntaxErrorsNameLineAndColumn) {
  try {
    idl::Definitions::parse("module a {\n  struct B {\n    long x\n  };\n};\n", "bad.idl");
    FAIL();
  } catch (const idl::IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.idl:4:3: expected ';'"), std::string::npos) << e.what();
  }
  try {
    idl::Definitions::parse("module a { struct B { Missing m; }; };", "t.idl");
    FAIL();
  } catch (const idl::IdlError& e) {
    EXPECT_NE(std::string(e.what()).find("unknown type 'Missing'"), std::string::npos) << e.what();
  }
  EXPECT_THROW(idl::inline_includes("A.idl", {{"A.idl", "#include \"B.idl\"\n"}}), idl::IdlError);
}

TEST(Idl, ArraysSequencesTypedefsAndConstantDimensions) {
  const auto defs = idl::Definitions::parse(
      "module m { const long N = 2 * 3; typedef sequence<double, 4> Vec; "
      "@final struct S { unsigned long long a[N][2]; Vec v; string<8> s; }; };");
  const idl::StructDef* s = defs.find_struct("m::S");
  ASSERT_NE(s, nullptr);
  EXPECT_EQ(s->members[0].type->kind, idl::Kind::Array);
  EXPECT_EQ(s->members[0].type->bound, 6u);
  EXPECT_EQ(s->members[0].type->element->bound, 2u);
  EXPECT_EQ(s->members[0].type->element->element->kind, idl::Kind::UInt64);
  EXPECT_EQ(s->members[1].type->kind, idl::Kind::Sequence);
  EXPECT_EQ(s->members[1].type->bound, 4u);
  EXPECT_EQ(s->members[2].type->kind, idl::Kind::String);
}

TEST(Cdr, DecodesKnownVacuumStatusBytes) {
  const auto defs = idl::Definitions::parse(vgtest::schema_text("VacuumStatus.idl"));
  const auto bytes = vgtest::vacuum_status_cdr(7, 4, -0.55, 13);
  std::ostringstream out;
  cdr::print_message(*defs.find_struct("vg::VacuumStatus"), bytes.data(), bytes.size(), out);
  const std::string text = out.str();
  EXPECT_NE(text.find("  frame_id: \"rcs\"\n"), std::string::npos) << text;
  EXPECT_NE(text.find("  seq: 7\n"), std::string::npos) << text;
  EXPECT_NE(text.find("state: GRIPPER_FAULT\n"), std::string::npos) << text;
  EXPECT_NE(text.find("cup_pressure_bar: [-0.55, -0.54]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("seal_ok: [true, false]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("fault_code: 13\n"), std::string::npos) << text;
  EXPECT_NE(text.find("fault_text: \"leak\"\n"), std::string::npos) << text;
}

TEST(Cdr, DecodesPointCloudAndSummarisesLongSequences) {
  const auto defs = idl::Definitions::parse(vgtest::schema_text("PointCloud.idl"));
  const auto bytes = vgtest::point_cloud_cdr(3, 100);
  const idl::StructDef& root = *defs.find_struct("vg::PointCloud");
  // header (6 leaves) + width, height, is_dense + 300 xyz + 0 rgb + 4 intrinsics
  EXPECT_EQ(cdr::count_values(root, bytes.data(), bytes.size()), 6u + 3u + 300u + 4u);
  std::ostringstream out;
  cdr::PrintOptions options;
  options.max_elements = 3;
  cdr::print_message(root, bytes.data(), bytes.size(), out, options);
  EXPECT_NE(out.str().find("xyz: [0.003, 0.004, 0.0050000004, ... (300 elements)]"), std::string::npos) << out.str();
  EXPECT_NE(out.str().find("cx: 319.5"), std::string::npos) << out.str();
}

TEST(Cdr, MalformedBytesGiveTheOffset) {
  const auto defs = idl::Definitions::parse(vgtest::schema_text("PointCloud.idl"));
  const idl::StructDef& root = *defs.find_struct("vg::PointCloud");
  auto bytes = vgtest::point_cloud_cdr(3, 10);
  // Truncated in the middle of xyz.
  try {
    cdr::count_values(root, bytes.data(), 60);
    FAIL();
  } catch (const cdr::CdrError& e) {
    EXPECT_NE(std::string(e.what()).find("offset "), std::string::npos);
    EXPECT_LE(e.offset(), 60u);
  }
  // An absurd sequence length is rejected before looping.
  auto big = bytes;
  const std::size_t xyz_length_at = 4 + 4 + 4 + 4 + 4 + 4 + 8 + 4 + 4 + 4 + 1 + 3;  // after is_dense + padding
  big[xyz_length_at + 3] = 0x7f;
  EXPECT_THROW(cdr::count_values(root, big.data(), big.size()), cdr::CdrError);
  // Extra bytes mean the schema does not match.
  bytes.insert(bytes.end(), 16, 0);
  EXPECT_THROW(cdr::count_values(root, bytes.data(), bytes.size()), cdr::CdrError);
  EXPECT_THROW(cdr::count_values(root, bytes.data(), 3), cdr::CdrError);
}

TEST(Cdr, CompareHonoursToleranceAndIgnoredFields) {
  const auto defs = idl::Definitions::parse(vgtest::schema_text("PointCloud.idl"));
  const idl::StructDef& root = *defs.find_struct("vg::PointCloud");
  const auto a = vgtest::point_cloud_cdr(1, 50);
  const auto b = vgtest::point_cloud_cdr(1, 50, 1e-4f);
  cdr::CompareOptions options;
  auto diffs = cdr::compare_messages(root, a.data(), a.size(), b.data(), b.size(), options);
  ASSERT_FALSE(diffs.empty());
  EXPECT_EQ(diffs[0].path, "xyz[0]");
  EXPECT_EQ(diffs.size(), options.max_differences);
  options.abs_tolerance = 2e-4;
  EXPECT_TRUE(cdr::compare_messages(root, a.data(), a.size(), b.data(), b.size(), options).empty());
  options.abs_tolerance = 5e-5;
  EXPECT_FALSE(cdr::compare_messages(root, a.data(), a.size(), b.data(), b.size(), options).empty());

  // Different seq: integers are exact unless ignored.
  const auto c = vgtest::point_cloud_cdr(2, 50);
  options.abs_tolerance = 0.01;
  diffs = cdr::compare_messages(root, a.data(), a.size(), c.data(), c.size(), options);
  ASSERT_FALSE(diffs.empty());
  EXPECT_EQ(diffs[0].path, "header.stamp.sec");
  EXPECT_EQ(diffs[0].a, "101");
  EXPECT_EQ(diffs[0].b, "102");
  options.ignore_fields = {"header"};
  EXPECT_TRUE(cdr::compare_messages(root, a.data(), a.size(), c.data(), c.size(), options).empty());

  const auto d = vgtest::point_cloud_cdr(1, 49);
  diffs = cdr::compare_messages(root, a.data(), a.size(), d.data(), d.size(), options);
  ASSERT_FALSE(diffs.empty());
  EXPECT_EQ(diffs[0].path, "width");
}

}  // namespace
