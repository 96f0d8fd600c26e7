// Problem files, malformed-file messages and the `vacgrasp solve` command.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include <vacgrasp/grasp/problem_file.hpp>

#include "commands.hpp"  // tools/vacgrasp: the verbs, in-process

namespace vacgrasp::grasp {
namespace {

const std::string kProblem = R"(object:
  mass_kg: 0.544
  com_scs_m: [0.0, 0.0, -0.025]
  surface_polygon_m:
    [[-0.20, -0.012], [0.20, -0.012], [0.20, 0.012], [-0.20, 0.012]]
gripper:
  cup_radius_m: 0.008
  cup_distance_m: 0.0392
  friction: 0.5
  min_contact_force_n: 0.0
  contact_model: point
  vacuum_levels:
    - {name: I,   pressure_bar: 0.6, force_n: 4.0}
    - {name: II,  pressure_bar: 0.8, force_n: 8.0}
    - {name: III, pressure_bar: 1.4, force_n: 11.0}
safety_factor: 1.0
load_cases:
  - {tilt_x_deg: 0}
)";

// Replaces the first occurrence of `from` in the reference problem.
std::string edited(const std::string& from, const std::string& to) {
  std::string text = kProblem;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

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

// --- the command ------------------------------------------------------------

std::string write_temp(const std::string& name, const std::string& text) {
  // Per-process names: ctest runs each test as its own process, in parallel.
  const std::string path = ::testing::TempDir() + "vg_grasp_" + std::to_string(::getpid()) + "_" + name;
  std::ofstream(path) << text;
  return path;
}

TEST(SolveCommand, JsonHasExactlyTheDocumentedFieldsInOrder) {
  const std::string path = write_temp("solve_ok.yaml", kProblem);
  for (const std::string solver : {"lp", "ipopt"}) {
    std::ostringstream out, err;
    ASSERT_EQ(vacgrasp::cli::solve_command({path, "--json", "--solver", solver}, out, err), 0) << err.str();
    const auto j = nlohmann::ordered_json::parse(out.str());
    std::vector<std::string> keys;
    for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
    EXPECT_EQ(keys, (std::vector<std::string>{"feasible", "reason", "pose", "cup_centers_m", "vacuum_force_min_n",
                                              "vacuum_level", "solver", "solve_ms"}));
    EXPECT_TRUE(j["feasible"].get<bool>());
    EXPECT_EQ(j["reason"], "");
    EXPECT_NEAR(j["vacuum_force_min_n"].get<double>(), 0.544 * 9.81 / 2, 1e-9);
    EXPECT_NEAR(j["cup_centers_m"][0][0].get<double>(), -0.0196, 1e-6);
    EXPECT_NEAR(j["cup_centers_m"][1][0].get<double>(), 0.0196, 1e-6);
    EXPECT_EQ(j["vacuum_level"]["name"], "I");
    EXPECT_EQ(j["solver"], solver);
    EXPECT_GE(j["solve_ms"].get<double>(), 0.0);
    // Full precision: the printed number reads back to the same double.
    const std::string text = out.str();
    const auto at = text.find("\"vacuum_force_min_n\":") + 21;
    const std::string printed = text.substr(at, text.find(',', at) - at);
    EXPECT_GE(printed.size(), 12u) << printed;
    EXPECT_EQ(std::stod(printed), j["vacuum_force_min_n"].get<double>());
  }
}

TEST(SolveCommand, InfeasibleStillExitsZeroWithNulls) {
  std::string text = kProblem;
  text.replace(text.find("mass_kg: 0.544"), 14, "mass_kg: 50");
  const std::string path = write_temp("solve_heavy.yaml", text);
  std::ostringstream out, err;
  ASSERT_EQ(vacgrasp::cli::solve_command({path, "--json", "--solver=lp"}, out, err), 0) << err.str();
  const auto j = nlohmann::json::parse(out.str());
  EXPECT_FALSE(j["feasible"].get<bool>());
  EXPECT_TRUE(j["vacuum_level"].is_null());
  EXPECT_NEAR(j["vacuum_force_min_n"].get<double>(), 50 * 9.81 / 2, 1e-6);
  EXPECT_NE(j["reason"].get<std::string>().find("N missing"), std::string::npos);

  const std::string tiny = write_temp("solve_tiny.yaml", edited("[[-0.20, -0.012], [0.20, -0.012], [0.20, 0.012], [-0.20, 0.012]]",
                                                                "[[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]]"));
  std::ostringstream out2, err2;
  ASSERT_EQ(vacgrasp::cli::solve_command({tiny, "--json"}, out2, err2), 0);
  const auto k = nlohmann::json::parse(out2.str());
  EXPECT_TRUE(k["pose"].is_null());
  EXPECT_TRUE(k["cup_centers_m"].is_null());
  EXPECT_TRUE(k["vacuum_force_min_n"].is_null());
}

TEST(SolveCommand, MalformedFileExitsNonZeroNamingTheField) {
  const std::string path = write_temp("solve_bad.yaml", edited("{tilt_x_deg: 0}", "{tilt_x_deg: 0, gravity_scs_mps2: [0, 0, -9.81]}"));
  std::ostringstream out, err;
  EXPECT_EQ(vacgrasp::cli::solve_command({path, "--json"}, out, err), 1);
  EXPECT_EQ(out.str(), "");
  EXPECT_NE(err.str().find(path + ":18:39: load_cases[0]: give tilt_x_deg or gravity_scs_mps2, not both"), std::string::npos)
      << err.str();
  std::ostringstream out2, err2;
  EXPECT_EQ(vacgrasp::cli::solve_command({"/nonexistent/p.yaml"}, out2, err2), 1);
  EXPECT_NE(err2.str().find("/nonexistent/p.yaml: cannot open file"), std::string::npos);
}

TEST(SolveCommand, UsageErrorsExitTwo) {
  std::ostringstream out, err;
  EXPECT_EQ(vacgrasp::cli::solve_command({}, out, err), 2);
  EXPECT_NE(err.str().find("missing PROBLEM.yaml"), std::string::npos);
  EXPECT_EQ(vacgrasp::cli::solve_command({"p.yaml", "--solver", "cplex"}, out, err), 2);
  EXPECT_NE(err.str().find("--solver: expected ipopt or lp, got 'cplex'"), std::string::npos);
  EXPECT_EQ(vacgrasp::cli::solve_command({"p.yaml", "--fast"}, out, err), 2);
}

TEST(SolveCommand, TheVacgraspExecutableRunsTheCommand) {
  const std::string path = write_temp("solve_exe.yaml", kProblem);
  const std::string cmd = std::string(VACGRASP_EXE) + " solve " + path + " --json --solver lp";
  FILE* pipe = popen(cmd.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string text;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) text += buf;
  EXPECT_EQ(pclose(pipe), 0);
  EXPECT_TRUE(nlohmann::json::parse(text)["feasible"].get<bool>());
}

}  // namespace
}  // namespace vacgrasp::grasp
