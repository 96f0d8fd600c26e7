// Scene files: the shipped ones load and render; errors name file, line and field.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "vacgrasp/synthetic/synthetic_camera.hpp"

namespace vs = vacgrasp::synthetic;

namespace {

const char* kValid = R"(name: t
seed: 3
camera:
  intrinsics: {width: 320, height: 240, fx: 262.5, fy: 262.5}
  orbit: {target_m: [0, 0, 0], distance_m: 0.8, elevation_deg: 50}
noise: {model: kinect, lateral_sigma_px: 0.5}
table: {size_m: [1.0, 0.8], floor: true, height_m: 0.7}
materials:
  cardboard: {density_kg_m3: 160, wall_thickness_m: 0.004}
objects:
  - name: b
    type: box
    size_m: [0.2, 0.1, 0.1]
    pose: {x_m: 0.0, y_m: 0.0, yaw_deg: 45}
    material: cardboard
  - name: p
    type: hollow_pipe
    diameter_m: 0.09
    wall_thickness_m: 0.004
    length_m: 0.3
    pose: {x_m: 0.1, y_m: 0.15}
    material: {density_kg_m3: 1400}
)";

// Expects parse_scene(text) to fail with a message containing every needle.
void expect_error(const std::string& text, const std::vector<std::string>& needles) {
  try {
    vs::parse_scene(text, "scene.yaml");
    FAIL() << "no error for:\n" << text;
  } catch (const vs::SceneError& e) {
    const std::string what = e.what();
    for (const auto& n : needles) EXPECT_NE(what.find(n), std::string::npos) << "'" << n << "' not in: " << what;
  }
}

std::string replace(std::string s, const std::string& from, const std::string& to) {
  const auto pos = s.find(from);
  EXPECT_NE(pos, std::string::npos) << from;
  if (pos != std::string::npos) s.replace(pos, from.size(), to);
  return s;
}

}  // namespace

TEST(SceneFile, ValidSceneParsesEveryField) {
  const vs::Scene s = vs::parse_scene(kValid, "scene.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_EQ(s.seed, 3u);
  EXPECT_EQ(s.intrinsics.width, 320);
  EXPECT_DOUBLE_EQ(s.intrinsics.cx, 159.5);  // default principal point: image centre
  EXPECT_DOUBLE_EQ(s.noise.lateral_sigma_px, 0.5);
  EXPECT_TRUE(s.table.floor);
  ASSERT_EQ(s.objects.size(), 2u);
  EXPECT_EQ(s.objects[0].material.name, "cardboard");
  EXPECT_NEAR(s.objects[0].yaw_rad, 3.14159265358979 / 4, 1e-12);
  EXPECT_EQ(s.objects[1].type, vs::ObjectType::kHollowPipe);
  EXPECT_DOUBLE_EQ(s.objects[1].radius_m, 0.045);
  EXPECT_NEAR((s.camera.T_world_camera.translation()).norm(), 0.8, 1e-12);
  const vs::Frame f = vs::render(s);
  EXPECT_EQ(f.xyz.size(), 3u * 320 * 240);
  EXPECT_GT(f.truth.objects[0].valid_pixels, 100);
  EXPECT_GT(f.truth.objects[1].valid_pixels, 100);
}

TEST(SceneFile, UnknownFieldIsNamedWithItsLine) {
  // line 13 is "    size_m: ..." -> misspelt
  expect_error(replace(kValid, "    size_m: [0.2, 0.1, 0.1]", "    sise_m: [0.2, 0.1, 0.1]"),
               {"scene.yaml:13", "objects[0].sise_m", "unknown field"});
}

TEST(SceneFile, NegativeSizeIsNamedWithItsLineAndValue) {
  expect_error(replace(kValid, "length_m: 0.3", "length_m: -0.3"),
               {"scene.yaml:20", "objects[1].length_m", "expected > 0", "-0.3"});
}

TEST(SceneFile, WrongTypeOfValueIsNamed) {
  expect_error(replace(kValid, "distance_m: 0.8", "distance_m: far"),
               {"scene.yaml:5", "camera.orbit.distance_m", "expected a number", "far"});
  expect_error(replace(kValid, "floor: true", "floor: maybe"), {"scene.yaml:7", "table.floor", "true or false"});
}

TEST(SceneFile, MissingRequiredFieldsAreNamed) {
  expect_error(replace(kValid, "    length_m: 0.3\n", ""), {"objects[1].length_m", "missing"});
  expect_error("objects: []\n", {"scene.yaml", "camera", "missing"});
  expect_error(replace(kValid, "    type: box\n", ""), {"objects[0].type", "missing"});
}

TEST(SceneFile, UnknownMaterialAndTypeAreNamed) {
  expect_error(replace(kValid, "material: cardboard", "material: cardbord"),
               {"scene.yaml:15", "objects[0].material", "unknown material 'cardbord'", "cardboard"});
  expect_error(replace(kValid, "type: box", "type: sphere"), {"scene.yaml:12", "objects[0].type", "sphere"});
}

TEST(SceneFile, InconsistentValuesAreRejected) {
  expect_error(replace(kValid, "wall_thickness_m: 0.004\n    length_m", "wall_thickness_m: 0.05\n    length_m"),
               {"objects[1].wall_thickness_m", "expected < the outer radius"});
  expect_error(replace(kValid, "  orbit:", "  look_at: {eye_m: [0, 0, 1], target_m: [0, 0, 0]}\n  orbit:"),
               {"camera", "exactly one of orbit, look_at, T_world_camera"});
  expect_error(replace(kValid, "model: kinect", "model: kinetic"), {"scene.yaml:6", "noise.model", "kinetic"});
  expect_error(replace(kValid, "size_m: [0.2, 0.1, 0.1]", "size_m: [0.2, 0.1]"),
               {"scene.yaml:13", "objects[0].size_m", "list of 3 numbers"});
}

TEST(SceneFile, SyntaxErrorAndMissingFileAreReported) {
  expect_error("camera: {orbit: [1, 2\n", {"scene.yaml:", "YAML syntax error"});
  try {
    vs::load_scene("/nonexistent/scene.yaml");
    FAIL();
  } catch (const vs::SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/scene.yaml: cannot open"), std::string::npos);
  }
}

TEST(SceneFile, TransformCameraPlacementMustBeARotation) {
  const std::string base = replace(kValid, "  orbit: {target_m: [0, 0, 0], distance_m: 0.8, elevation_deg: 50}\n",
                                   "  T_world_camera: [1, 0, 0, 0,  0, -1, 0, 0,  0, 0, -1, 1,  0, 0, 0, 1]\n");
  const vs::Scene s = vs::parse_scene(base, "scene.yaml");
  EXPECT_NEAR(s.camera.T_world_camera.translation().z(), 1.0, 1e-12);
  expect_error(replace(base, "[1, 0, 0, 0,", "[2, 0, 0, 0,"), {"scene.yaml:5", "camera.T_world_camera", "rotation"});
}

// Every shipped scene loads, renders, and shows each of its objects.
TEST(SceneFile, ShippedScenesLoadAndShowEveryObject) {
  const std::filesystem::path dir = std::filesystem::path(VACGRASP_SOURCE_DIR) / "config" / "scenes";
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    SCOPED_TRACE(entry.path().string());
    const vs::Scene s = vs::load_scene(entry.path().string());
    ASSERT_FALSE(s.objects.empty());
    const vs::Frame f = vs::render(s);
    for (const auto& t : f.truth.objects) {
      EXPECT_GT(t.valid_pixels, 300) << t.name;
      EXPECT_GT(t.mass_kg, 0.0) << t.name;
    }
  }
  EXPECT_GE(files, 10);
}

// The floor scene exists to trap a "largest plane = table" perception: the floor must win on points.
TEST(SceneFile, FloorBeyondTheTableSceneShowsMoreFloorThanTable) {
  const vs::Scene s =
      vs::load_scene(std::string(VACGRASP_SOURCE_DIR) + "/config/scenes/floor_beyond_table.yaml");
  const vs::Frame f = vs::render(s);
  std::size_t table = 0, floor = 0;
  for (std::size_t i = 0; i < f.labels.size(); ++i) {
    if (!std::isfinite(f.depth_m[i])) continue;
    table += f.labels[i] == vs::kLabelTable;
    floor += f.labels[i] == vs::kLabelFloor;
  }
  EXPECT_GT(table, 20000u);
  EXPECT_GT(floor, 2 * table);
}
