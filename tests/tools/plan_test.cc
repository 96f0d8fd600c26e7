// `vacgrasp plan`: JSON output, file formats, overrides, picture, bad files.
#include <cstdio>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "test_scene.hpp"
#include "commands.hpp"  // tools/vacgrasp: the verbs, in-process

#include <unistd.h>

// Per-process file names: ctest runs each test as its own process, in parallel.
static std::string temp_path(const std::string& name) {
  return testing::TempDir() + "vg_perception_" + std::to_string(::getpid()) + "_" + name;
}

namespace vp = vacgrasp::perception;

namespace {

struct Result {
  int code;
  std::string out, err;
};

Result plan(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  const int code = vacgrasp::cli::plan_command(args, out, err);
  return {code, out.str(), err.str()};
}

// An organized ASCII PCD of the three-object scene.
std::string write_scene_pcd(const std::string& name) {
  const vp::Cloud c = vg_test::render(vg_test::three_object_scene(0.0015));
  const std::string path = temp_path(name);
  std::ofstream f(path);
  f << "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " << c.width
    << "\nHEIGHT " << c.height << "\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " << c.width * c.height << "\nDATA ascii\n";
  for (std::size_t i = 0; i < c.view().size(); ++i) f << c.xyz[3 * i] << " " << c.xyz[3 * i + 1] << " " << c.xyz[3 * i + 2] << "\n";
  return path;
}

const std::string& scene_pcd() {
  static const std::string path = write_scene_pcd("plan_scene.pcd");
  return path;
}

}  // namespace

TEST(PlanCommand, PrintsTheJsonOfTheIssue) {
  const Result r = plan({scene_pcd(), "--json"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["objects"].size(), 3u);
  for (const auto& o : j["objects"]) {
    for (const char* key : {"id", "points", "centroid_m", "dimensions_m", "volume_m3", "mass_kg", "fill_rate", "scs"})
      EXPECT_TRUE(o.contains(key)) << key;
    for (const char* key : {"origin_m", "x_axis", "y_axis", "z_axis"}) EXPECT_EQ(o["scs"][key].size(), 3u) << key;
    EXPECT_GT(o["volume_m3"].get<double>(), 0.0);
  }
  EXPECT_EQ(j["table"]["normal"].size(), 3u);
  EXPECT_TRUE(j["table"].contains("d"));
  EXPECT_TRUE(j["timing_ms"].contains("total"));
  EXPECT_EQ(j["robot"]["objects"].size(), 3u);
}

TEST(PlanCommand, CellFileMovesTheRobotFramePoses) {
  const Result r = plan({scene_pcd(), "--cell", std::string(VACGRASP_SOURCE_DIR) + "/config/cells/default.yaml"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const auto cam = j["objects"][0]["scs"]["origin_m"].get<std::vector<double>>();
  const auto rob = j["robot"]["objects"][0]["scs"]["origin_m"].get<std::vector<double>>();
  // Row 3 of the cell's T_rcs_ccs: z_rcs = -0.6428 y_ccs - 0.7660 z_ccs + 0.8.
  EXPECT_NEAR(rob[2], -0.64278761 * cam[1] - 0.76604444 * cam[2] + 0.8, 1e-9);
}

#ifdef VACGRASP_TEST_HAS_PARAMS
TEST(PlanCommand, SetOverridesAComponentParameter) {
  const Result r = plan({scene_pcd(), "--set", "object_estimator.known_mass_kg=0.25"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  for (const auto& o : j["objects"]) EXPECT_DOUBLE_EQ(o["mass_kg"].get<double>(), 0.25);
}

TEST(PlanCommand, UnknownOrOutOfRangeParameterIsAnError) {
  const Result a = plan({scene_pcd(), "--set", "segmenter.leaf_size=0.01"});
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("leaf_size"), std::string::npos) << a.err;
  const Result b = plan({scene_pcd(), "--set", "segmenter.leaf_size_m=-1"});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("leaf_size_m"), std::string::npos) << b.err;
  const Result c = plan({scene_pcd(), "--set", "grasp.x=1"});
  EXPECT_EQ(c.code, 2);
  EXPECT_NE(c.err.find("unknown component"), std::string::npos) << c.err;
}
#endif

TEST(PlanCommand, FileThatIsNotACloudGivesAClearMessage) {
  const std::string path = temp_path("not_a_cloud.pcd");
  std::ofstream(path) << "hello, I am a text file\n";
  const Result r = plan({path});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("not a valid pcd file"), std::string::npos) << r.err;
  const Result missing = plan({temp_path("nowhere.ply")});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("no such file"), std::string::npos) << missing.err;
  const Result txt = plan({path + ".txt"});
  EXPECT_EQ(txt.code, 2);
}

TEST(PlanCommand, ReadsA16BitDepthPngWithIntrinsics) {
  const vp::Cloud c = vg_test::render(vg_test::three_object_scene(0.0015));
  cv::Mat depth(static_cast<int>(c.height), static_cast<int>(c.width), CV_16UC1, cv::Scalar(0));
  for (std::size_t i = 0; i < c.view().size(); ++i) {
    const float z = c.xyz[3 * i + 2];
    if (std::isfinite(z)) depth.at<std::uint16_t>(static_cast<int>(i / c.width), static_cast<int>(i % c.width)) = static_cast<std::uint16_t>(std::lround(z * 1000));
  }
  const std::string path = temp_path("depth.png");
  ASSERT_TRUE(cv::imwrite(path, depth));
  const Result no_k = plan({path});
  EXPECT_EQ(no_k.code, 2);
  EXPECT_NE(no_k.err.find("intrinsics"), std::string::npos) << no_k.err;
  const Result r = plan({path, "--intrinsics", "525,525,319.5,239.5"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["objects"].size(), 3u);
}

TEST(PlanCommand, WritesAPicture) {
  const std::string png = temp_path("plan.png");
  std::remove(png.c_str());
  const Result r = plan({scene_pcd(), "--image", png});
  ASSERT_EQ(r.code, 0) << r.err;
  const cv::Mat img = cv::imread(png);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 640);
  EXPECT_EQ(img.rows, 480);
}

TEST(PlanCommand, NoArgumentsPrintsUsage) {
  const Result r = plan({});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("usage"), std::string::npos);
}

#ifdef VACGRASP_TEST_HAS_GRASP
TEST(PlanCommand, PlansAGraspPerObjectWithAGripper) {
  const Result r = plan({scene_pcd(), "--gripper", std::string(VACGRASP_SOURCE_DIR) + "/config/grippers/paper_two_cup.yaml"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  int feasible = 0;
  for (const auto& o : j["objects"]) {
    ASSERT_TRUE(o.contains("grasp"));
    EXPECT_TRUE(o["grasp"].contains("feasible"));
    if (o["grasp"]["feasible"].get<bool>()) {
      ++feasible;
      EXPECT_EQ(o["grasp"]["cup_centers_m"].size(), 2u);
      EXPECT_GT(o["grasp"]["vacuum_force_min_n"].get<double>(), 0.0);
    }
  }
  EXPECT_GE(feasible, 1) << r.out;  // the 10 x 7 cm box top holds two 8 mm cups
  const Result none = plan({scene_pcd(), "--no-grasp"});
  ASSERT_EQ(none.code, 0);
  EXPECT_FALSE(nlohmann::json::parse(none.out)["objects"][0].contains("grasp"));
}
#endif

TEST(PlanCommand, ReadsAnAsciiPly) {
  const vp::Cloud c = vg_test::render(vg_test::three_object_scene(0.0015));
  const std::string path = temp_path("scene.ply");
  {
    std::ofstream f(path);
    std::size_t valid = 0;
    for (std::size_t i = 0; i < c.view().size(); ++i) valid += std::isfinite(c.xyz[3 * i + 2]) ? 1 : 0;
    f << "ply\nformat ascii 1.0\nelement vertex " << valid << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
    for (std::size_t i = 0; i < c.view().size(); ++i)
      if (std::isfinite(c.xyz[3 * i + 2])) f << c.xyz[3 * i] << " " << c.xyz[3 * i + 1] << " " << c.xyz[3 * i + 2] << "\n";
  }
  const Result r = plan({path, "--no-grasp"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["objects"].size(), 3u);  // unorganized: re-gridded (regrid.hpp), then the organized path
}
