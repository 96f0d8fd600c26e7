// `vacgrasp solve`: the JSON of MODEL.md section 5, exit codes, errors; in-process and the executable.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "commands.hpp"         // tools/vacgrasp: the verbs, in-process
#include "problem_fixture.hpp"  // tests/libs/grasp

namespace vacgrasp::grasp {
namespace {

using testing::edited;
using testing::kProblem;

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
