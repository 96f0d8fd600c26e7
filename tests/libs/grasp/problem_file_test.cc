// Problem files and malformed-file messages (`vacgrasp solve`: tests/tools/solve_test.cc).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <vacgrasp/grasp/problem_file.hpp>

#include "problem_fixture.hpp"

namespace vacgrasp::grasp {
namespace {

using testing::edited;
using testing::kProblem;

std::string error_of(const std::string& text) {
  try {
    parse_problem_text(text, "p.yaml");
  } catch (const ProblemFileError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ProblemFile, ReadsTheDocumentedExample) {
  const GraspProblem p = parse_problem_text(kProblem + "  - {tilt_x_deg: 30, accel_scs_mps2: [0, 0, 2.0]}\npose: {x_m: 0.04, y_m: 0.0, yaw_deg: 90}\n", "p.yaml");
  EXPECT_DOUBLE_EQ(p.mass_kg, 0.544);
  EXPECT_DOUBLE_EQ(p.com_scs_m.z, -0.025);
  ASSERT_EQ(p.surface_polygon_m.size(), 4u);
  EXPECT_EQ(p.gripper.vacuum_levels[2].name, "III");
  ASSERT_EQ(p.load_cases.size(), 2u);
  EXPECT_NEAR(p.load_cases[1].gravity_scs_mps2.y, -9.81 * 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(p.load_cases[1].accel_scs_mps2.z, 2.0);
  ASSERT_TRUE(p.fixed_pose);
  EXPECT_NEAR(p.fixed_pose->yaw_rad, M_PI / 2, 1e-15);
}

TEST(ProblemFile, BothTiltAndGravityInOneLoadCaseIsNamedWithItsLine) {
  EXPECT_EQ(error_of(edited("{tilt_x_deg: 0}", "{tilt_x_deg: 0, gravity_scs_mps2: [0, 0, -9.81]}")),
            "p.yaml:18:39: load_cases[0]: give tilt_x_deg or gravity_scs_mps2, not both (tilt_x_deg sets gravity "
            "9.81 (0, -sin b, -cos b))");
}

TEST(ProblemFile, MalformedFieldsAreNamed) {
  EXPECT_EQ(error_of(edited("  mass_kg: 0.544\n", "")), "p.yaml:2:3: object.mass_kg: missing (required)");
  EXPECT_EQ(error_of(edited("mass_kg: 0.544", "mass_kg: -1")), "p.yaml:2:12: object.mass_kg: expected > 0, got -1");
  EXPECT_EQ(error_of(edited("mass_kg: 0.544", "mass_kg: heavy")),
            "p.yaml:2:12: object.mass_kg: expected a number, got 'heavy'");
  EXPECT_EQ(error_of(edited("  mass_kg: 0.544", "  mas_kg: 0.544")).substr(0, 46),
            "p.yaml:2:3: object.mas_kg: unknown field (expe");
  EXPECT_EQ(error_of(edited("[0.0, 0.0, -0.025]", "[0.0, -0.025]")),
            "p.yaml:3:14: object.com_scs_m: expected 3 numbers, got 2");
  EXPECT_EQ(error_of(edited("contact_model: point", "contact_model: suction")),
            "p.yaml:11:18: gripper.contact_model: expected point or ring, got 'suction'");
  EXPECT_EQ(error_of(edited("friction: 0.5", "friction: -0.5")), "p.yaml:9:13: gripper.friction: expected >= 0, got -0.5");
  EXPECT_EQ(error_of(edited("cup_distance_m: 0.0392", "cup_distance_m: 0.01")),
            "p.yaml:8:19: gripper.cup_distance_m: expected >= 2 * cup_radius_m = 0.016 (the cups would overlap), got 0.01");
  EXPECT_EQ(error_of(edited("force_n: 8.0", "force_n: 0")),
            "p.yaml:14:47: gripper.vacuum_levels[1].force_n: expected > 0, got 0");
  EXPECT_EQ(error_of(edited("safety_factor: 1.0", "safety_factor: 0.5")), "p.yaml:16:16: safety_factor: expected >= 1, got 0.5");
  EXPECT_EQ(error_of(edited("{tilt_x_deg: 0}", "{tilt_x_deg: 0, accel_scs_mps2: [1, 2]}")),
            "p.yaml:18:37: load_cases[0].accel_scs_mps2: expected 3 numbers, got 2");
  EXPECT_EQ(error_of(kProblem + "pose: {x_m: 0.0, y_m: 0.0}\n"), "p.yaml:19:7: pose.yaw_deg: missing (required)");
}

TEST(ProblemFile, ClockwiseOrConcavePolygonIsRejected) {
  const std::string cw = error_of(edited("[[-0.20, -0.012], [0.20, -0.012], [0.20, 0.012], [-0.20, 0.012]]",
                                         "[[-0.20, -0.012], [-0.20, 0.012], [0.20, 0.012], [0.20, -0.012]]"));
  EXPECT_NE(cw.find("p.yaml:5:5: object: surface_polygon_m: not convex and counter-clockwise"), std::string::npos) << cw;
  const std::string two = error_of(edited("[[-0.20, -0.012], [0.20, -0.012], [0.20, 0.012], [-0.20, 0.012]]", "[[0, 0], [1, 0]]"));
  EXPECT_NE(two.find("surface_polygon_m: expected at least 3 vertices, got 2"), std::string::npos) << two;
}

TEST(ProblemFile, YamlSyntaxErrorHasALine) {
  const std::string e = error_of("object: {mass_kg: [1, 2\n");
  EXPECT_EQ(e.rfind("p.yaml:", 0), 0u) << e;
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

TEST(ProblemFile, GripperFileOfTheRepositoryIsReadable) {
  for (const std::string name : {"paper_two_cup", "industrial_two_bellows_30mm"}) {
    const std::string path = std::string(VACGRASP_SOURCE_DIR) + "/config/grippers/" + name + ".yaml";
    const GripperConfig g = parse_gripper_file(path);
    EXPECT_GT(g.gripper.cup_radius_m, 0.0) << name;
    EXPECT_GE(g.gripper.vacuum_levels.size(), 2u) << name;
    EXPECT_GT(g.stand_off_m, 0.0) << name;
  }
  const GripperConfig paper =
      parse_gripper_file(std::string(VACGRASP_SOURCE_DIR) + "/config/grippers/paper_two_cup.yaml");
  EXPECT_DOUBLE_EQ(paper.gripper.cup_distance_m, 0.0392);
  EXPECT_DOUBLE_EQ(paper.gripper.vacuum_levels[0].force_n, 4.0);
  EXPECT_DOUBLE_EQ(paper.gripper.vacuum_levels[2].pressure_bar, 1.4);
}

}  // namespace
}  // namespace vacgrasp::grasp
