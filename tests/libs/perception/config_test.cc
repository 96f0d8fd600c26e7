// Configuration: validation messages, materials and cell files, Params mapping.
#include <fstream>

#include <gtest/gtest.h>

#include "vacgrasp/perception/perception.hpp"
#ifdef VACGRASP_TEST_HAS_PARAMS
#include <vacgrasp/params.hpp>

#include <unistd.h>

// Per-process file names: ctest runs each test as its own process, in parallel.
static std::string temp_path(const std::string& name) {
  return testing::TempDir() + "vg_perception_" + std::to_string(::getpid()) + "_" + name;
}
#endif

namespace vp = vacgrasp::perception;

namespace {

std::string write_temp(const std::string& name, const std::string& text) {
  const std::string path = temp_path(name);
  std::ofstream(path) << text;
  return path;
}

template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Config, DefaultsAreValid) {
  EXPECT_NO_THROW(vp::validate(vp::SegmenterConfig{}));
  EXPECT_NO_THROW(vp::validate(vp::EstimatorConfig{}));
}

TEST(Config, ValidationNamesFieldAndValue) {
  vp::SegmenterConfig s;
  s.crop_min_m.z() = 2.0;
  EXPECT_NE(error_of([&] { vp::validate(s); }).find("crop_min_m.z"), std::string::npos);
  vp::EstimatorConfig e;
  e.fill_samples = 0;
  EXPECT_NE(error_of([&] { vp::validate(e); }).find("fill_samples: expected"), std::string::npos);
  e = {};
  e.default_material = "unobtainium";
  EXPECT_NE(error_of([&] { vp::validate(e); }).find("unobtainium"), std::string::npos);
  e = {};
  e.materials["thin"] = {"thin", 100.0, true, 0.0};
  EXPECT_NE(error_of([&] { vp::validate(e); }).find("materials.thin.wall_thickness_m"), std::string::npos);
}

TEST(Config, ShippedMaterialsFileLoads) {
  const auto mats = vp::load_materials(std::string(VACGRASP_SOURCE_DIR) + "/config/materials.yaml");
  ASSERT_TRUE(mats.count("board"));
  EXPECT_TRUE(mats.at("board").hollow);
  EXPECT_GT(mats.at("board").wall_thickness_m, 0.0);
  ASSERT_TRUE(mats.count("wood"));
  EXPECT_FALSE(mats.at("wood").hollow);
}

TEST(Config, BadMaterialsFileNamesTheEntry) {
  const std::string path = write_temp("bad_materials.yaml", "materials:\n  glass: {density_kg_m3: -5}\n");
  const std::string msg = error_of([&] { vp::load_materials(path); });
  EXPECT_NE(msg.find("glass"), std::string::npos) << msg;
  EXPECT_NE(msg.find("density_kg_m3"), std::string::npos) << msg;
}

TEST(Config, ShippedCellExtrinsicIsARigidTransform) {
  const Eigen::Matrix4d T = vp::load_cell_extrinsic(std::string(VACGRASP_SOURCE_DIR) + "/config/cells/default.yaml");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  EXPECT_NEAR(R.determinant(), 1.0, 1e-6);
  EXPECT_NEAR(T(2, 3), 0.8, 1e-12);
}

TEST(Config, CellWithReflectionIsRejected) {
  const std::string path = write_temp("bad_cell.yaml", "T_rcs_ccs: [[-1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]\n");
  EXPECT_NE(error_of([&] { vp::load_cell_extrinsic(path); }).find("not a rotation"), std::string::npos);
  const std::string short_path = write_temp("short_cell.yaml", "T_rcs_ccs: [1, 0, 0]\n");
  EXPECT_NE(error_of([&] { vp::load_cell_extrinsic(short_path); }).find("16 numbers"), std::string::npos);
}

#ifdef VACGRASP_TEST_HAS_PARAMS
TEST(Config, ParamsMapEveryNameAndCheckBounds) {
  vacgrasp::Params p = vacgrasp::Params::from_yaml_text(
      "segmenter: {leaf_size_m: 0.008, crop_max_m: [0.5, 0.6, 1.4], method: pcl_classic, flag_merged_suspected: false, join_occluded: false}\n"
      "object_estimator: {fill_samples: 1000, material: wood, materials: {wood: {density_kg_m3: 650}}}\n",
      "test.yaml", "component 'perception'");
  const vp::PerceptionConfig c = vp::config_from_params(p);
  EXPECT_DOUBLE_EQ(c.segmenter.leaf_size_m, 0.008);
  EXPECT_DOUBLE_EQ(c.segmenter.crop_max_m.z(), 1.4);
  EXPECT_EQ(c.segmenter.method, "pcl_classic");
  EXPECT_FALSE(c.segmenter.flag_merged_suspected);
  EXPECT_FALSE(c.segmenter.join_occluded);
  EXPECT_EQ(c.estimator.fill_samples, 1000);
  EXPECT_EQ(c.estimator.default_material, "wood");
  EXPECT_TRUE(p.unread_keys().empty());

  vacgrasp::Params parts = vacgrasp::Params::from_yaml_text(
      "object_estimator: {materials: {wood: {density_kg_m3: 650}}, material: wood,"
      " catalogue: [{name: pin, dimensions_m: [0.4, 0.05, 0.05], material: wood}]}\n",
      "parts.yaml", "component 'perception'");
  const vp::PerceptionConfig pc = vp::config_from_params(parts);
  ASSERT_EQ(pc.estimator.catalogue.size(), 1u);
  EXPECT_DOUBLE_EQ(pc.estimator.catalogue[0].dimensions_m.x(), 0.4);
  EXPECT_DOUBLE_EQ(pc.estimator.catalogue[0].tolerance_m, 0.015);
  vacgrasp::Params unknown = vacgrasp::Params::from_yaml_text(
      "object_estimator: {catalogue: [{name: pin, dimensions_m: [0.4, 0.05, 0.05], material: gold}]}\n", "parts.yaml",
      "component 'perception'");
  const std::string why = error_of([&] { vp::config_from_params(unknown); });
  EXPECT_NE(why.find("unknown material 'gold'"), std::string::npos) << why;

  vacgrasp::Params bad = vacgrasp::Params::from_yaml_text("leaf_size_m: -1\n", "bad.yaml", "component 'segmenter'");
  const std::string msg = error_of([&] { vp::segmenter_config_from_params(bad); });
  EXPECT_NE(msg.find("leaf_size_m"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.yaml"), std::string::npos) << msg;
}

// attach_side_walls (the side-wall pass): read from the graph, and a value that
// is not a bool names the key, the file and what it got.
TEST(Config, AttachSideWallsIsReadAndABadValueIsALocatedError) {
  EXPECT_TRUE(vp::SegmenterConfig{}.attach_side_walls);
  vacgrasp::Params off = vacgrasp::Params::from_yaml_text("attach_side_walls: false\n", "walls.yaml", "component 'segmenter'");
  EXPECT_FALSE(vp::segmenter_config_from_params(off).attach_side_walls);
  vacgrasp::Params bad = vacgrasp::Params::from_yaml_text("attach_side_walls: 3\n", "walls.yaml", "component 'segmenter'");
  const std::string msg = error_of([&] { vp::segmenter_config_from_params(bad); });
  EXPECT_NE(msg.find("attach_side_walls"), std::string::npos) << msg;
  EXPECT_NE(msg.find("walls.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("true or false"), std::string::npos) << msg;
}

TEST(Config, JoinSurfaceFragmentsIsReadAndABadValueIsALocatedError) {
  EXPECT_TRUE(vp::SegmenterConfig{}.join_surface_fragments);
  vacgrasp::Params off = vacgrasp::Params::from_yaml_text("join_surface_fragments: false\n", "frag.yaml", "component 'segmenter'");
  EXPECT_FALSE(vp::segmenter_config_from_params(off).join_surface_fragments);
  vacgrasp::Params bad = vacgrasp::Params::from_yaml_text("join_surface_fragments: 3\n", "frag.yaml", "component 'segmenter'");
  const std::string msg = error_of([&] { vp::segmenter_config_from_params(bad); });
  EXPECT_NE(msg.find("join_surface_fragments"), std::string::npos) << msg;
  EXPECT_NE(msg.find("frag.yaml"), std::string::npos) << msg;
  EXPECT_NE(msg.find("true or false"), std::string::npos) << msg;
}
#endif
