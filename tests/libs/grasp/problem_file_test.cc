// Problem files and malformed-file messages (`vacgrasp solve`: tests/tools/solve_test.cc).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include <cmath>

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

// Issue 14 item 3: an endless or special file as gripper_file is refused, not read.
TEST(ProblemFile, GripperFileThatIsADeviceIsRefusedWithoutReading) {
  const std::string text = kProblem.substr(0, kProblem.find("gripper:")) + "gripper_file: /dev/zero\n" +
                           kProblem.substr(kProblem.find("safety_factor:"));
  const std::string e = error_of(text);
  EXPECT_NE(e.find("/dev/zero"), std::string::npos) << e;
  EXPECT_NE(e.find("expected a regular file, got a device"), std::string::npos) << e;
}

// Issue 14 item 8: implausible physical inputs are refused, located, with the value.
TEST(ProblemFile, ImplausiblePhysicalInputsAreRefusedWithTheirLocation) {
  EXPECT_NE(error_of(edited("mass_kg: 0.544", "mass_kg: 1.7e308")).find("p.yaml:2:12: object.mass_kg: expected <= 1000 (a plausible value), got 1.7e+308"),
            std::string::npos)
      << error_of(edited("mass_kg: 0.544", "mass_kg: 1.7e308"));
  EXPECT_NE(error_of(edited("safety_factor: 1.0", "safety_factor: 1e160")).find("safety_factor: expected <= 100 (a plausible value), got 1e+160"),
            std::string::npos);
  EXPECT_NE(error_of(edited("force_n: 4.0", "force_n: 1e300")).find("gripper.vacuum_levels[0].force_n: expected <= 1e+06"),
            std::string::npos);
  EXPECT_NE(error_of(edited("friction: 0.5", "friction: 1e9")).find("gripper.friction: expected <= 10 (a plausible value), got 1e+09"),
            std::string::npos);
  EXPECT_NE(error_of(edited("{tilt_x_deg: 0}", "{gravity_scs_mps2: [0, 0, -1e200]}")).find("load_cases[0].gravity_scs_mps2[2]"),
            std::string::npos);
  EXPECT_NE(error_of(edited("[-0.20, -0.012], [0.20", "[-2e5, -0.012], [0.20")).find("object.surface_polygon_m[0][0]"),
            std::string::npos);
}

// Issue 14: a tiny value is shown as given, not as "got 0".
TEST(ProblemFile, TinyValueIsShownAsGivenNotAsZero) {
  const std::string e = error_of(edited("cup_distance_m: 0.0392", "cup_distance_m: 1e-300"));
  EXPECT_NE(e.find("got 1e-300"), std::string::npos) << e;
  EXPECT_EQ(e.find("got 0"), std::string::npos) << e;
}

// Issue 14: two vacuum levels of one name are refused (a PLC selects by name).
TEST(ProblemFile, DuplicateVacuumLevelNamesAreRefused) {
  const std::string e = error_of(edited("{name: II,", "{name: I,"));
  EXPECT_NE(e.find("p.yaml:14:"), std::string::npos) << e;
  EXPECT_NE(e.find("gripper.vacuum_levels[1].name: 'I' is already the name of gripper.vacuum_levels[0]"), std::string::npos) << e;
}

// Issue 14: a centre of mass above the top surface (SCS z up) is refused.
TEST(ProblemFile, CentreOfMassAboveTheTopSurfaceIsRefused) {
  const std::string e = error_of(edited("com_scs_m: [0.0, 0.0, -0.025]", "com_scs_m: [0.0, 0.0, 0.025]"));
  EXPECT_NE(e.find("object.com_scs_m[2]: expected <= 0"), std::string::npos) << e;
  EXPECT_NE(e.find("got 0.025"), std::string::npos) << e;
}

// Issue 14: a key given twice is refused, not silently resolved.
TEST(ProblemFile, DuplicateKeyIsRefused) {
  const std::string e = error_of(edited("  friction: 0.5\n", "  friction: 0.5\n  friction: 5\n"));
  EXPECT_NE(e.find("duplicate key 'friction'"), std::string::npos) << e;
}

// Issue 14 item 8: validate() (the planner's path, no file) bounds the same
// inputs, and both solvers answer a huge but in-range problem with finite numbers.
TEST(ProblemFile, ValidateBoundsProgrammaticProblemsAndSolversStayFinite) {
  GraspProblem p = parse_problem_text(kProblem, "p.yaml");
  p.mass_kg = 1e160;
  p.safety_factor = 1e160;
  try {
    validate(p);
    ADD_FAILURE() << "validate accepted mass 1e160";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("mass_kg: expected <= 1000 (a plausible value), got 1e+160"), std::string::npos) << e.what();
  }
  p = parse_problem_text(edited("mass_kg: 0.544", "mass_kg: 1000"), "p.yaml");
  p.safety_factor = 100;
  for (const std::string name : {"lp", "ipopt"}) {
    const GraspSolution s = make_solver(name)->solve(p);
    if (s.pose) {
      EXPECT_TRUE(std::isfinite(s.pose->yaw_rad)) << name;
    }
    if (s.vacuum_force_min_n) {
      EXPECT_TRUE(std::isfinite(*s.vacuum_force_min_n)) << name;
    }
    EXPECT_FALSE(s.feasible) << name << ": 1000 kg x 100 on 11 N cups";
  }
}

}  // namespace
}  // namespace vacgrasp::grasp
