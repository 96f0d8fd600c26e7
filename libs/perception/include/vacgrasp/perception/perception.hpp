// Single-view perception of objects on a table (MODEL.md sections 1-2, paper III-A to III-C).
//
//   cloud (CCS, metres) -> crop -> down-sample -> table plane -> clusters -> per-object estimate
//
// Plain C++17 + Eigen in this header; PCL and OpenCV stay in the .cc files.
// Units: SI (metres, kilograms, radians) unless a name says _deg.
// Frames: CCS = camera optical frame (x right, y down, z forward). Every pose
// below says its frame in its name (_ccs, _rcs, _scs).
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace vacgrasp {
class Params;
}

namespace vacgrasp::perception {

class WorkerPool;  // worker_pool.hpp
namespace detail {
class FillPoints;  // internal.hpp
}

// ---------------------------------------------------------------- input

// Pinhole intrinsics in pixels; all zero = unknown.
struct CameraIntrinsics {
  double fx = 0.0;
  double fy = 0.0;
  double cx = 0.0;
  double cy = 0.0;
  bool valid() const { return fx > 0.0 && fy > 0.0; }
};

// A non-owning view of x y z float triplets in CCS, metres, NaN = invalid.
// Organized (height > 1): row-major image of width x height pixels.
// Unorganized: height == 1, width = number of points.
struct CloudView {
  const float* xyz = nullptr;   // 3 * width * height floats
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  CameraIntrinsics intrinsics;  // optional; used for border checks and the --image output
  // Optional colour, r g b bytes per point (3 * width * height), nullptr = none.
  // Used (organized clouds only) to tell apart surfaces that depth alone cannot:
  // the two visible parts of one occluded object against two objects.
  const std::uint8_t* rgb = nullptr;

  std::size_t size() const { return static_cast<std::size_t>(width) * height; }
  bool organized() const { return height > 1; }
  Eigen::Vector3f point(std::size_t i) const { return {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]}; }
};

// Owning cloud (file readers, tests, the synthetic camera).
struct Cloud {
  std::vector<float> xyz;       // 3 * width * height floats
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  CameraIntrinsics intrinsics;
  std::vector<std::uint8_t> rgb;  // empty, or 3 * width * height bytes r g b
  CloudView view() const {
    return {xyz.data(), width, height, intrinsics, rgb.size() == xyz.size() && !rgb.empty() ? rgb.data() : nullptr};
  }
};

// ---------------------------------------------------------------- configuration

// Segmentation (paper III-A). Defaults suit a Kinect-class camera (640x480,
// fx ~ 525 px) looking down at a table from 0.5-1.5 m.
struct SegmenterConfig {
  // Algorithm: "organized" = fast image-space path (organized clouds; an
  // unorganized cloud falls back to the voxel path of the same algorithm),
  // "pcl_classic" = the paper's PCL chain (PassThrough, VoxelGrid,
  // SACSegmentation, EuclideanClusterExtraction), for comparison.
  std::string method = "organized";

  // Workspace crop in CCS, metres: keep finite points with min <= p <= max on every axis.
  Eigen::Vector3d crop_min_m{-1.0, -1.0, 0.3};   // default: +-1 m sideways, 0.3 m minimum range
  Eigen::Vector3d crop_max_m{1.0, 1.0, 1.8};     // 1.8 m: the 0.5-1.5 m working range + margin

  // Voxel grid leaf (edge) in metres. Default 0.005. The organized path uses it
  // as the target point spacing of its sub-sampling, not as a 3-D voxel filter.
  double leaf_size_m = 0.005;

  // Table RANSAC.
  double ransac_distance_m = 0.01;       // inlier band half-width, m. Default 0.01 (Kinect noise at 1.5 m ~ 6 mm)
  int ransac_iterations = 200;           // hypotheses per plane. Default 200
  std::uint32_t ransac_seed = 1;         // deterministic; default 1
  // Up direction constraint: a plane counts as a table candidate only when its
  // normal is within up_tolerance_deg of up_direction_ccs. Default: the camera
  // looks down at the table from anywhere between horizontal and straight down,
  // so "up" is between -y (horizontal camera) and -z (camera looking straight down).
  bool use_up_direction = true;
  Eigen::Vector3d up_direction_ccs{0.0, -0.70710678, -0.70710678};
  double up_tolerance_deg = 60.0;        // default 60
  // Several planes are extracted (largest first); the TABLE is the candidate
  // NEAREST TO THE CAMERA among the large ones (at least min_table_area_m2 and
  // at least min_table_fraction of the points of the largest candidate) that is
  // not an object top: a large plane less than min_table_height_m above a
  // farther parallel large plane is the top of something standing on it (a
  // laptop on the floor, a big box on the table). So a floor beyond the table
  // (often holding more points) and a wall behind it lose, and so does a laptop.
  int max_plane_candidates = 3;          // default 3
  double min_table_area_m2 = 0.04;       // default 0.04 (20 x 20 cm)
  double min_table_fraction = 0.05;      // default 0.05
  double min_table_height_m = 0.3;       // default 0.3 (coffee tables are ~0.45 m)

  // Objects: points more than min_object_height_m above the table, below max_object_height_m.
  double min_object_height_m = 0.012;    // default 0.012 (above the table noise band)
  double max_object_height_m = 0.6;      // default 0.6

  // Euclidean clustering.
  double cluster_tolerance_m = 0.015;    // neighbour distance, m. Default 0.015
  int cluster_min_points = 50;           // after down-sampling; smaller clusters are noise. Default 50
  int cluster_max_points = 200000;       // larger clusters are dropped (not an object). Default 200000

  // Beyond the paper: split touching / stacked objects (organized clouds). Two
  // neighbouring pixels join when their 3-D distance is below the tolerance,
  // except across a CONCAVE crease sharper than split_normal_angle_deg (the
  // seam where a box stands on another box or touches it); a convex edge of
  // one object (top face to side wall) keeps its faces together.
  bool split_touching = true;             // default true
  double split_normal_angle_deg = 50.0;   // default 50
  // Beyond the paper, both paths (organized and voxel): a cluster whose top view
  // holds large flat tops at clearly different heights is split between them
  // (when split_touching); weaker evidence of several objects (two disjoint tops
  // at one height, a strongly non-convex footprint, points well above the only
  // flat top) sets Cluster::merged_suspected (QUALITY_MERGED_SUSPECTED).
  // Criteria and why their thresholds follow the sensor: docs/perception.md.
  bool flag_merged_suspected = true;      // default true
  // Beyond the paper, organized clouds: clusters that are the visible pieces of
  // ONE surface cut by a nearer object in front of it (an occlusion gap, not a
  // depth gap; coplanar ends; the same colour where the cloud has colour) are
  // joined into one cluster. Criteria: docs/perception.md, "Occluded objects".
  // It also switches the pieces of one top split by an object resting on it
  // (a can lying across a box) to one cluster: docs/perception.md, "Tops split
  // by a resting object".
  bool join_occluded = true;              // default true
  // Beyond the paper, organized clouds: a steep cluster without a flat top (a
  // side wall or end face split off by grazing-angle pixel spacing) joins the
  // cluster whose top it stands under. Criteria: docs/perception.md, "Side-wall fragments".
  bool attach_side_walls = true;          // default true
  // Beyond the paper, organized clouds: a cluster that touches another within
  // cluster_tolerance_m on the same surface (a seam of noise cut it off; no
  // crease, no height step, no colour change between them) is joined back.
  // Criteria: docs/perception.md, "Surface fragments".
  bool join_surface_fragments = true;     // default true

  // Work bound: clouds with more points than this are sub-sampled (with a
  // stride) before anything else, so a 10-million-point cloud finishes quickly.
  std::size_t max_input_points = 2000000; // default 2e6

  // Beyond the paper, method "organized": an unorganized cloud (height 1: NaNs
  // removed, cropped, a point list) in the camera frame gets an image grid by
  // re-projection through a pinhole estimated from its points (regrid.hpp), so
  // the organized path segments it; cluster indices stay input indices. A cloud
  // that cannot be gridded (not from one viewpoint at the origin) goes to the
  // voxel path with a warning saying why. docs/perception.md, "Unorganized clouds".
  bool regrid_unorganized = true;         // default true
};

// One material of config/materials.yaml.
struct Material {
  std::string name;
  double density_kg_m3 = 1000.0;
  bool hollow = false;                    // mass from the shell volume, not the filled volume
  double wall_thickness_m = 0.0;          // shell thickness for hollow materials
};

// Object estimation (paper III-B, III-C).
struct EstimatorConfig {
  int fill_samples = 4000;                // K_T of eq. 3 (points of a shifted Halton sequence). Default 4000
  std::uint32_t fill_seed = 7;            // seed of the K_T points' shift. Default 7
  double raster_cell_m = 0.003;           // top- and side-view silhouette raster cell, m. Default 0.003
  int silhouette_close_cells = 1;         // morphological closing radius of the silhouettes (fills sensor holes) in cells. Default 1
  // Footprint axes: "min_area_rect" (minimum-area rectangle of the hull of the
  // top-view projection; immune to the side-wall bias) or "pca" (the paper).
  std::string footprint_method = "min_area_rect";
  double top_surface_tolerance_m = 0.008; // points within this of the top level belong to the top. Default 0.008
  double top_surface_max_slope_deg = 15.0;// local surface within this of the table plane counts as flat. Default 15
  double max_top_tilt_deg = 10.0;         // a top normal further than this from the table normal -> QUALITY_TILTED_TOP. Default 10
  int min_reliable_points = 150;          // fewer -> QUALITY_FEW_POINTS. Default 150
  // Lying-cylinder refinement (beyond the paper): when the end-view section is a
  // circle arc resting on the table, the side silhouette is that disc instead of
  // the region closed down to the table, so the volume of a cylinder is right.
  bool cylinder_refinement = true;        // default true
  // Materials by name; default_material applies to every object (one camera
  // frame does not tell materials apart). known_mass_kg > 0 gives the mass outright.
  std::map<std::string, Material> materials{{"default", {"default", 700.0, false, 0.0}}};
  std::string default_material = "default";
  double known_mass_kg = 0.0;             // 0 = unknown. Default 0
  // The cell's part catalogue (beyond the paper): an object whose MVOBB
  // extents (length, width, height) all lie within tolerance_m of an entry's
  // takes that entry's material instead of default_material, so a cell that
  // handles known parts gets each one's real density (a hollow cardboard box
  // next to a solid wooden pin). The first matching entry wins. Default empty.
  struct CatalogueEntry {
    std::string name;
    Eigen::Vector3d dimensions_m = Eigen::Vector3d::Zero();
    double tolerance_m = 0.015;
    std::string material;
  };
  std::vector<CatalogueEntry> catalogue;
  // Camera-to-robot extrinsic (4x4, maps CCS points to RCS). Default identity.
  Eigen::Matrix4d T_rcs_ccs = Eigen::Matrix4d::Identity();
};

// Beyond the paper: depth sensors (ToF above all) report mixed ("flying") pixels
// between an object's edge and the background behind it, points in mid-air that
// widen footprints and shift origins. Before segmentation (organized clouds only),
// a pixel is rejected when, along one image axis (row, column or a diagonal), BOTH
// neighbours lie nearly on its line of sight: the segments to them make less than
// max_ray_angle_deg with the viewing ray. A surface seen at normal incidence or
// slanted up to (90 - max_ray_angle_deg) deg keeps its pixels, and so does an
// object's last real edge pixel (its inner neighbour is on the surface).
// Off by default: on the structured-light and real Kinect data it changes nothing
// that matters, and on thin objects seen by a ToF camera it can remove the pixels a
// width depends on (docs/benchmarks.md, "Camera models"). Clouds larger than
// SegmenterConfig::max_input_points are not filtered (they are strided instead).
// docs/perception.md, "Mixed pixels".
struct MixedPixelFilterConfig {
  bool enabled = false;             // default false
  double max_ray_angle_deg = 15.0;  // default 15, in (0, 45]
};

struct PerceptionConfig {
  SegmenterConfig segmenter;
  EstimatorConfig estimator;
  MixedPixelFilterConfig mixed_pixels;
};

// ---------------------------------------------------------------- results

// Plane n . p + d = 0 in CCS, unit n pointing up (away from the table, towards the camera side).
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double d = 0.0;
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) + d; }
};

struct Cluster {
  std::vector<std::uint32_t> indices;     // indices into the INPUT cloud (pixel index for organized clouds)
  std::vector<Eigen::Vector3f> points;    // the (down-sampled) points used for estimation, CCS
  bool touches_border = false;            // touches the image border or a crop limit
  bool merged_suspected = false;          // may hold several objects (a criterion fired, no split applied)
  std::string merge_reason;               // which criteria fired, with their numbers; empty when none
};

// How segment() gave an unorganized cloud an image grid (regrid.hpp,
// docs/perception.md "Unorganized clouds"). All zero for an organized cloud.
struct RegridStats {
  bool attempted = false;          // the cloud was unorganized and SegmenterConfig::regrid_unorganized on
  bool gridded = false;            // it got a grid: the organized path segmented it
  std::string refused;             // why not (then the voxel path did; also in the warnings)
  std::uint32_t width = 0, height = 0;  // the grid, pixels
  CameraIntrinsics intrinsics;     // the pinhole estimated from the points
  std::size_t points = 0;          // finite input points in front of the camera
  std::size_t placed = 0;          // points that got a pixel
  std::size_t collisions = 0;      // points that fell in a pixel taken by a nearer one (dropped)
  std::size_t hidden = 0;          // of those, farther than one surface allows: behind another surface on the same ray
  double lattice_u = 0, lattice_v = 0;  // 0..1 phase coherence per axis: 1 = exactly on a pinhole lattice
  double regularity = 0;           // share of neighbour spacings within 25 % of the median one
};

struct Segmentation {
  bool table_found = false;
  Plane table;
  std::vector<Cluster> clusters;
  std::size_t valid_points = 0;           // finite points inside the crop
  std::size_t table_inliers = 0;
  std::string status;                     // empty when fine; else why nothing was found
  std::vector<std::string> warnings;      // e.g. "cloud looks like millimetres"
  RegridStats regrid;                     // unorganized input: the image grid it was given, or why not
};

// Quality flags (same bits as idl/ObjectEstimate.idl).
enum QualityFlag : std::uint32_t {
  kCutByBorder = 1,
  kFewPoints = 2,
  kNoFlatTop = 4,
  kTiltedTop = 8,
  kMergedSuspected = 16,
};

enum class MassSource { kSolidFillRate, kHollowWall, kGiven };
const char* to_string(MassSource source);

struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // columns = body axes in the parent frame
  Eigen::Quaterniond quaternion() const { return Eigen::Quaterniond(rotation); }
};

struct ObjectEstimate {
  std::uint32_t id = 0;
  std::uint32_t point_count = 0;          // points of the cluster (down-sampled)
  std::vector<std::uint32_t> indices;     // input-cloud indices of the cluster
  Eigen::Vector3d g1_ccs = Eigen::Vector3d::Zero();     // top-view silhouette centroid, on the table plane
  Eigen::Vector3d g2_ccs = Eigen::Vector3d::Zero();     // side-view silhouette centroid
  Eigen::Vector3d g_obj_ccs = Eigen::Vector3d::Zero();  // estimated centroid
  Pose ocs_in_ccs;                        // origin G_obj; X major, Y minor footprint axis, Z table normal
  Pose scs_in_ccs;                        // origin top-surface midpoint; Z top normal; X, Y parallel to OCS
  Pose ocs_in_rcs;
  Pose scs_in_rcs;
  Eigen::Vector3d side_view_normal_ccs = Eigen::Vector3d::Zero();  // n of eq. 1
  std::vector<Eigen::Vector2d> top_surface_polygon_scs;  // convex, CCW, SCS x-y, m
  std::vector<Eigen::Vector3f> top_surface_points_scs;
  Eigen::Vector3d dimensions_m = Eigen::Vector3d::Zero();  // MVOBB along OCS X, Y, Z
  Eigen::Vector3d mvobb_center_ccs = Eigen::Vector3d::Zero();
  double volume_m3 = 0.0;
  double fill_rate = 0.0;                 // K_t / K_T
  double mass_kg = 0.0;
  MassSource mass_source = MassSource::kSolidFillRate;
  std::string material;
  Eigen::Vector3d com_scs_m = Eigen::Vector3d::Zero();  // G_obj in SCS (z < 0)
  std::uint32_t quality_flags = 0;        // QualityFlag bits
};

struct StageTiming {
  double crop_ms = 0, downsample_ms = 0, table_ms = 0, cluster_ms = 0, estimate_ms = 0, total_ms = 0;
};

struct SceneEstimate {
  bool table_found = false;
  Plane table;
  std::vector<ObjectEstimate> objects;
  StageTiming timing;
  std::string status;                     // empty when fine; else why nothing was estimated
  std::vector<std::string> warnings;
  std::size_t mixed_pixels_rejected = 0;  // by the mixed-pixel filter (MixedPixelFilterConfig)
  RegridStats regrid;                     // as Segmentation::regrid
};

// What one perception instance keeps from frame to frame (RAII, owned by its
// user: the perception component holds one; no global): the filling rate's
// K_T points, made once per (fill_seed, fill_samples) instead of once per
// frame. They are the same points every frame of one configuration, and
// making them (three radical inverses per point) was 1.45 M of a 20-object
// 640x480 frame's ~108 M instructions. Every result is the same with or
// without a workspace, bit for bit (test PerceptionWorkspace.*). One frame at
// a time per workspace: it is not shared by threads calling perceive() at once
// (a WorkerPool's threads only read it).
class PerceptionWorkspace {
 public:
  PerceptionWorkspace();
  ~PerceptionWorkspace();
  PerceptionWorkspace(PerceptionWorkspace&&) noexcept;
  PerceptionWorkspace& operator=(PerceptionWorkspace&&) noexcept;
  PerceptionWorkspace(const PerceptionWorkspace&) = delete;
  PerceptionWorkspace& operator=(const PerceptionWorkspace&) = delete;

  // The points for (seed, count): those of the previous call when both match, else new ones.
  const detail::FillPoints& fill_points(std::uint32_t seed, int count);

 private:
  std::uint32_t seed_ = 0;
  int count_ = 0;
  std::unique_ptr<detail::FillPoints> fill_points_;
};

// ---------------------------------------------------------------- functions

// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const SegmenterConfig& config);
void validate(const EstimatorConfig& config);

// Stages 1-4. Never throws on bad clouds: an empty / all-NaN / table-less cloud
// gives table_found=false or no clusters and a status that says why.
// pool: when given, the per-cluster merge analysis runs on it; the result is
// the same as without (tests PerceptionThreads.*).
Segmentation segment(const CloudView& cloud, const SegmenterConfig& config, StageTiming* timing = nullptr,
                     WorkerPool* pool = nullptr);

// Stage 5 for every cluster (independent of how the clusters were found).
// pool: when given, the clusters are estimated on it, each result in its
// cluster's slot: the same objects in the same order as without.
// workspace: when given, the filling-rate points come from it (made once per
// configuration); the result is the same as without.
std::vector<ObjectEstimate> estimate_objects(const Segmentation& segmentation, const CloudView& cloud,
                                             const EstimatorConfig& config, WorkerPool* pool = nullptr,
                                             PerceptionWorkspace* workspace = nullptr);
ObjectEstimate estimate_object(const Cluster& cluster, const Plane& table, const EstimatorConfig& config,
                               std::uint32_t id = 0);

// Everything, with per-stage timing.
// pool: see segment() and estimate_objects(); null = everything on the caller's thread.
// workspace: see estimate_objects(); a caller that perceives frame after frame
// (the component) keeps one.
SceneEstimate perceive(const CloudView& cloud, const PerceptionConfig& config, WorkerPool* pool = nullptr,
                       PerceptionWorkspace* workspace = nullptr);

// The mixed-pixel test of MixedPixelFilterConfig: the pixel indices of an organized
// cloud that it rejects, ascending (empty for an unorganized cloud).
// Throws std::invalid_argument when max_ray_angle_deg is outside (0, 45].
std::vector<std::uint32_t> find_mixed_pixels(const CloudView& cloud, const MixedPixelFilterConfig& config);

// ---------------------------------------------------------------- configuration I/O

// Reads the segmenter parameters from `params` (a graph node's params map; names
// are the field names above: crop_min_m: [x,y,z], leaf_size_m, ransac_distance_m,
// ransac_iterations, ransac_seed, use_up_direction, up_direction_ccs,
// up_tolerance_deg, max_plane_candidates, min_table_area_m2, min_table_fraction,
// min_table_height_m,
// min_object_height_m,
// max_object_height_m, cluster_tolerance_m, cluster_min_points,
// cluster_max_points, split_touching,
// split_normal_angle_deg, flag_merged_suspected, join_occluded, attach_side_walls, join_surface_fragments,
// max_input_points, regrid_unorganized,
// method). Bounds-checked; errors
// (vacgrasp::ConfigError) name the file, line and value.
SegmenterConfig segmenter_config_from_params(const Params& params);
// Estimator parameters: fill_samples, fill_seed, raster_cell_m,
// silhouette_close_cells, footprint_method, top_surface_tolerance_m,
// top_surface_max_slope_deg, max_top_tilt_deg, min_reliable_points,
// cylinder_refinement, material (default material name), known_mass_kg,
// materials_file (path to a materials YAML, default none: built-in table),
// materials (inline map {name: {density_kg_m3, hollow, wall_thickness_m}}),
// cell_file (cell config with T_rcs_ccs), catalogue ([{name, dimensions_m: [l, w, h],
// tolerance_m (default 0.015), material}]). Implemented in target
// vacgrasp_perception_params (links the SDK's Params; vacgrasp_perception stays middleware-free).
EstimatorConfig estimator_config_from_params(const Params& params);
// A combined map: {segmenter: {...}, object_estimator: {...}} or one flat map
// holding both sets of names.
PerceptionConfig config_from_params(const Params& params);

// config/materials.yaml: {materials: {name: {density_kg_m3, hollow, wall_thickness_m}}, default: name}
std::map<std::string, Material> load_materials(const std::string& path);
// A cell config: {T_rcs_ccs: [16 numbers, row-major]} (identity when absent).
Eigen::Matrix4d load_cell_extrinsic(const std::string& path);

}  // namespace vacgrasp::perception
