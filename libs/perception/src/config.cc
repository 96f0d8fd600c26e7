// Configuration checks and the YAML files owned by perception (materials, cell).
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>
#include <vacgrasp/config_file.hpp>
#include <vacgrasp/params.hpp>

#include "vacgrasp/perception/perception.hpp"

namespace vacgrasp::perception {

namespace {

template <class T>
[[noreturn]] void bad(const std::string& field, const std::string& expected, const T& got) {
  std::ostringstream msg;
  msg << field << ": expected " << expected << ", got " << got;
  throw std::invalid_argument(msg.str());
}

void positive(const std::string& f, double v) { if (!(v > 0) || !std::isfinite(v)) bad(f, "> 0", v); }
void non_negative(const std::string& f, double v) { if (!(v >= 0) || !std::isfinite(v)) bad(f, ">= 0", v); }
void in_range(const std::string& f, double v, double lo, double hi) {
  if (!(v >= lo && v <= hi)) bad(f, "in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
}

}  // namespace

void validate(const SegmenterConfig& c) {
  if (c.method != "organized" && c.method != "pcl_classic") bad("method", "organized | pcl_classic", c.method);
  for (int a = 0; a < 3; ++a) {
    const char* axis = a == 0 ? "x" : (a == 1 ? "y" : "z");
    if (!(c.crop_min_m[a] < c.crop_max_m[a]))
      bad(std::string("crop_min_m.") + axis, "< crop_max_m." + std::string(axis) + " (" + std::to_string(c.crop_max_m[a]) + ")", c.crop_min_m[a]);
  }
  in_range("leaf_size_m", c.leaf_size_m, 1e-4, 0.1);
  in_range("ransac_distance_m", c.ransac_distance_m, 1e-4, 0.2);
  in_range("ransac_iterations", c.ransac_iterations, 1, 100000);
  if (c.use_up_direction && !(c.up_direction_ccs.norm() > 1e-9)) bad("up_direction_ccs", "a non-zero vector", c.up_direction_ccs.norm());
  in_range("up_tolerance_deg", c.up_tolerance_deg, 0, 90);
  in_range("max_plane_candidates", c.max_plane_candidates, 1, 10);
  non_negative("min_table_area_m2", c.min_table_area_m2);
  in_range("min_table_fraction", c.min_table_fraction, 0, 1);
  non_negative("min_table_height_m", c.min_table_height_m);
  non_negative("min_object_height_m", c.min_object_height_m);
  if (!(c.max_object_height_m > c.min_object_height_m)) bad("max_object_height_m", "> min_object_height_m", c.max_object_height_m);
  positive("cluster_tolerance_m", c.cluster_tolerance_m);
  in_range("cluster_min_points", c.cluster_min_points, 1, 1e9);
  if (c.cluster_max_points < c.cluster_min_points) bad("cluster_max_points", ">= cluster_min_points", c.cluster_max_points);
  in_range("split_normal_angle_deg", c.split_normal_angle_deg, 1, 180);
  if (c.max_input_points < 1000) bad("max_input_points", ">= 1000", c.max_input_points);
}

void validate(const EstimatorConfig& c) {
  in_range("fill_samples", c.fill_samples, 1, 1e7);
  in_range("raster_cell_m", c.raster_cell_m, 1e-4, 0.05);
  in_range("silhouette_close_cells", c.silhouette_close_cells, 0, 10);
  if (c.footprint_method != "min_area_rect" && c.footprint_method != "pca")
    bad("footprint_method", "min_area_rect | pca", c.footprint_method);
  positive("top_surface_tolerance_m", c.top_surface_tolerance_m);
  in_range("top_surface_max_slope_deg", c.top_surface_max_slope_deg, 0, 89);
  in_range("max_top_tilt_deg", c.max_top_tilt_deg, 0, 90);
  non_negative("min_reliable_points", c.min_reliable_points);
  non_negative("known_mass_kg", c.known_mass_kg);
  if (c.known_mass_kg == 0 && !c.materials.count(c.default_material))
    bad("material", "one of the materials table", "'" + c.default_material + "'");
  for (std::size_t i = 0; i < c.catalogue.size(); ++i) {
    const auto& part = c.catalogue[i];
    const std::string field = "catalogue[" + std::to_string(i) + "]";
    if (!c.materials.count(part.material)) bad(field + ".material", "one of the materials table", "'" + part.material + "'");
    non_negative(field + ".tolerance_m", part.tolerance_m);
  }
  for (const auto& [name, m] : c.materials) {
    positive("materials." + name + ".density_kg_m3", m.density_kg_m3);
    non_negative("materials." + name + ".wall_thickness_m", m.wall_thickness_m);
    if (m.hollow && !(m.wall_thickness_m > 0)) bad("materials." + name + ".wall_thickness_m", "> 0 for a hollow material", m.wall_thickness_m);
  }
}

std::map<std::string, Material> load_materials(const std::string& path) {
  YAML::Node root;
  try {
    root = parse_yaml_text(read_config_file(path), path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": cannot read materials: " + e.what());
  }
  const YAML::Node mats = root["materials"];
  if (!mats || !mats.IsMap()) throw std::invalid_argument(path + ": materials: expected a map of name -> {density_kg_m3, hollow, wall_thickness_m}");
  std::map<std::string, Material> out;
  for (const auto& kv : mats) {
    Material m;
    m.name = kv.first.as<std::string>();
    const YAML::Node v = kv.second;
    try {
      if (!v["density_kg_m3"]) throw std::invalid_argument("density_kg_m3: missing");
      m.density_kg_m3 = v["density_kg_m3"].as<double>();
      m.hollow = v["hollow"] ? v["hollow"].as<bool>() : false;
      m.wall_thickness_m = v["wall_thickness_m"] ? v["wall_thickness_m"].as<double>() : 0.0;
    } catch (const std::exception& e) {
      throw std::invalid_argument(path + ":" + std::to_string(v.Mark().line + 1) + ": materials." + m.name + ": " + e.what());
    }
    if (!(m.density_kg_m3 > 0)) throw std::invalid_argument(path + ": materials." + m.name + ".density_kg_m3: expected > 0, got " + std::to_string(m.density_kg_m3));
    if (m.hollow && !(m.wall_thickness_m > 0)) throw std::invalid_argument(path + ": materials." + m.name + ".wall_thickness_m: expected > 0 for a hollow material, got " + std::to_string(m.wall_thickness_m));
    out[m.name] = m;
  }
  return out;
}

Eigen::Matrix4d load_cell_extrinsic(const std::string& path) {
  YAML::Node root;
  try {
    root = parse_yaml_text(read_config_file(path), path);
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": cannot read cell config: " + e.what());
  }
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const YAML::Node t = root["T_rcs_ccs"];
  if (!t) return T;
  std::vector<double> v;
  try {
    for (const auto& row : t) {
      if (row.IsSequence()) for (const auto& x : row) v.push_back(x.as<double>());
      else v.push_back(row.as<double>());
    }
  } catch (const std::exception& e) {
    throw std::invalid_argument(path + ": T_rcs_ccs: expected 16 numbers (4x4 row-major), " + e.what());
  }
  if (v.size() != 16) throw std::invalid_argument(path + ": T_rcs_ccs: expected 16 numbers (4x4 row-major), got " + std::to_string(v.size()));
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) T(r, c) = v[4 * r + c];
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 || std::abs(R.determinant() - 1) > 1e-3)
    throw std::invalid_argument(path + ": T_rcs_ccs: the rotation part is not a rotation (R R^T != I or det != 1)");
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9)
    throw std::invalid_argument(path + ": T_rcs_ccs: last row must be 0 0 0 1");
  return T;
}

}  // namespace vacgrasp::perception
