// Reads the perception configuration from a graph node's params (vacgrasp::Params).
// Every parameter is named as the field of perception.hpp and bounds-checked;
// errors are vacgrasp::ConfigError located at the key.
#include <vacgrasp/params.hpp>

#include "vacgrasp/perception/perception.hpp"

namespace vacgrasp::perception {

namespace {

Eigen::Vector3d vec3(const Params& p, const std::string& name, const Eigen::Vector3d& def) {
  const std::vector<double> v = p.get_doubles(name, {def.x(), def.y(), def.z()}, 3);
  return {v[0], v[1], v[2]};
}

// Re-throws a validate() message as a located ConfigError.
template <class Config>
void checked(const Params& p, const Config& c) {
  try {
    validate(c);
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    const std::string key = what.substr(0, what.find_first_of(".:"));
    p.fail(p.has(key) ? key : "", what);
  }
}

}  // namespace

SegmenterConfig segmenter_config_from_params(const Params& p) {
  SegmenterConfig c;
  c.method = p.get_string("method", c.method, {"organized", "pcl_classic"});
  c.crop_min_m = vec3(p, "crop_min_m", c.crop_min_m);
  c.crop_max_m = vec3(p, "crop_max_m", c.crop_max_m);
  c.leaf_size_m = p.get_double("leaf_size_m", c.leaf_size_m, Bounds::between(1e-4, 0.1));
  c.ransac_distance_m = p.get_double("ransac_distance_m", c.ransac_distance_m, Bounds::between(1e-4, 0.2));
  c.ransac_iterations = static_cast<int>(p.get_int("ransac_iterations", c.ransac_iterations, Bounds::between(1, 100000)));
  c.ransac_seed = static_cast<std::uint32_t>(p.get_int("ransac_seed", c.ransac_seed, Bounds::between(0, 4294967295.0)));
  c.use_up_direction = p.get_bool("use_up_direction", c.use_up_direction);
  c.up_direction_ccs = vec3(p, "up_direction_ccs", c.up_direction_ccs);
  c.up_tolerance_deg = p.get_double("up_tolerance_deg", c.up_tolerance_deg, Bounds::between(0, 90));
  c.max_plane_candidates = static_cast<int>(p.get_int("max_plane_candidates", c.max_plane_candidates, Bounds::between(1, 10)));
  c.min_table_area_m2 = p.get_double("min_table_area_m2", c.min_table_area_m2, Bounds::non_negative());
  c.min_table_fraction = p.get_double("min_table_fraction", c.min_table_fraction, Bounds::between(0, 1));
  c.min_table_height_m = p.get_double("min_table_height_m", c.min_table_height_m, Bounds::non_negative());
  c.min_object_height_m = p.get_double("min_object_height_m", c.min_object_height_m, Bounds::non_negative());
  c.max_object_height_m = p.get_double("max_object_height_m", c.max_object_height_m, Bounds::positive());
  c.cluster_tolerance_m = p.get_double("cluster_tolerance_m", c.cluster_tolerance_m, Bounds::between(1e-4, 1.0));
  c.cluster_min_points = static_cast<int>(p.get_int("cluster_min_points", c.cluster_min_points, Bounds::at_least(1)));
  c.cluster_max_points = static_cast<int>(p.get_int("cluster_max_points", c.cluster_max_points, Bounds::at_least(1)));
  c.split_touching = p.get_bool("split_touching", c.split_touching);
  c.split_normal_angle_deg = p.get_double("split_normal_angle_deg", c.split_normal_angle_deg, Bounds::between(1, 180));
  c.flag_merged_suspected = p.get_bool("flag_merged_suspected", c.flag_merged_suspected);
  c.join_occluded = p.get_bool("join_occluded", c.join_occluded);
  c.attach_side_walls = p.get_bool("attach_side_walls", c.attach_side_walls);
  c.join_surface_fragments = p.get_bool("join_surface_fragments", c.join_surface_fragments);
  c.regrid_unorganized = p.get_bool("regrid_unorganized", c.regrid_unorganized);
  c.max_input_points = static_cast<std::size_t>(p.get_int("max_input_points", static_cast<std::int64_t>(c.max_input_points), Bounds::at_least(1000)));
  checked(p, c);
  return c;
}

EstimatorConfig estimator_config_from_params(const Params& p) {
  EstimatorConfig c;
  c.fill_samples = static_cast<int>(p.get_int("fill_samples", c.fill_samples, Bounds::between(1, 1e7)));
  c.fill_seed = static_cast<std::uint32_t>(p.get_int("fill_seed", c.fill_seed, Bounds::between(0, 4294967295.0)));
  c.raster_cell_m = p.get_double("raster_cell_m", c.raster_cell_m, Bounds::between(1e-4, 0.05));
  c.silhouette_close_cells = static_cast<int>(p.get_int("silhouette_close_cells", c.silhouette_close_cells, Bounds::between(0, 10)));
  c.footprint_method = p.get_string("footprint_method", c.footprint_method, {"min_area_rect", "pca"});
  c.top_surface_tolerance_m = p.get_double("top_surface_tolerance_m", c.top_surface_tolerance_m, Bounds::positive());
  c.top_surface_max_slope_deg = p.get_double("top_surface_max_slope_deg", c.top_surface_max_slope_deg, Bounds::between(0, 89));
  c.max_top_tilt_deg = p.get_double("max_top_tilt_deg", c.max_top_tilt_deg, Bounds::between(0, 90));
  c.min_reliable_points = static_cast<int>(p.get_int("min_reliable_points", c.min_reliable_points, Bounds::non_negative()));
  c.cylinder_refinement = p.get_bool("cylinder_refinement", c.cylinder_refinement);
  const std::string file = p.get_path("materials_file", "");
  if (!file.empty()) {
    try {
      c.materials = load_materials(file);
    } catch (const std::invalid_argument& e) {
      p.fail("materials_file", e.what());
    }
  }
  if (p.has("materials")) {
    const Params mats = p.child("materials");
    for (const std::string& name : mats.keys()) {
      const Params m = mats.child(name);
      Material mat;
      mat.name = name;
      mat.density_kg_m3 = m.require_double("density_kg_m3", Bounds::positive());
      mat.hollow = m.get_bool("hollow", false);
      mat.wall_thickness_m = m.get_double("wall_thickness_m", 0.0, Bounds::non_negative());
      if (mat.hollow && !(mat.wall_thickness_m > 0)) m.fail("wall_thickness_m", "expected > 0 for a hollow material, got 0");
      c.materials[name] = mat;
    }
  }
  if (!c.materials.empty() && !c.materials.count(c.default_material)) c.default_material = c.materials.begin()->first;
  c.default_material = p.get_string("material", c.default_material);
  if (!c.materials.count(c.default_material)) {
    std::string names;
    for (const auto& kv : c.materials) names += (names.empty() ? "" : ", ") + kv.first;
    p.fail("material", "unknown material '" + c.default_material + "' (known: " + names + ")");
  }
  c.known_mass_kg = p.get_double("known_mass_kg", c.known_mass_kg, Bounds::non_negative());
  for (const Params& part : p.children("catalogue")) {
    EstimatorConfig::CatalogueEntry e;
    e.name = part.require_string("name");
    if (!part.has("dimensions_m")) part.fail("dimensions_m", "required: [length, width, height] in metres");
    const auto d = part.get_doubles("dimensions_m", {}, 3);
    e.dimensions_m = Eigen::Vector3d(d[0], d[1], d[2]);
    e.tolerance_m = part.get_double("tolerance_m", e.tolerance_m, Bounds::positive());
    e.material = part.require_string("material");
    if (!c.materials.count(e.material)) part.fail("material", "unknown material '" + e.material + "'");
    c.catalogue.push_back(e);
  }
  const std::string cell = p.get_path("cell_file", "");
  if (!cell.empty()) {
    try {
      c.T_rcs_ccs = load_cell_extrinsic(cell);
    } catch (const std::invalid_argument& e) {
      p.fail("cell_file", e.what());
    }
  }
  checked(p, c);
  return c;
}

PerceptionConfig config_from_params(const Params& p) {
  PerceptionConfig c;
  if (p.has("segmenter") || p.has("object_estimator")) {
    c.segmenter = p.has("segmenter") ? segmenter_config_from_params(p.child("segmenter")) : SegmenterConfig{};
    c.estimator = p.has("object_estimator") ? estimator_config_from_params(p.child("object_estimator")) : EstimatorConfig{};
  } else {
    c.segmenter = segmenter_config_from_params(p);
    c.estimator = estimator_config_from_params(p);
  }
  return c;
}

}  // namespace vacgrasp::perception
