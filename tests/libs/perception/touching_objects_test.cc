// Objects that touch: split where a height step says so (organized and voxel
// path), QUALITY_MERGED_SUSPECTED where only the footprint shape says so, and
// no flag on single objects. Scenes rendered by libs/synthetic (Kinect-class
// noise); real mOSD scans when ../shared/data/real is present.
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "mosd_score.hpp"
#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "synthetic_cloud.hpp"

namespace vp = vacgrasp::perception;
namespace vs = vacgrasp::synthetic;

namespace {

const std::string kSource = VACGRASP_SOURCE_DIR;

vp::Cloud to_cloud(const vs::Frame& f, bool organized) {
  vp::Cloud c = vg_test::cloud_of(f);
  if (!organized) {
    // An unorganized cloud of the valid points (what a fused or filtered cloud looks like).
    std::vector<float> xyz;
    for (std::size_t i = 0; i < c.xyz.size(); i += 3)
      if (std::isfinite(c.xyz[i + 2])) xyz.insert(xyz.end(), c.xyz.begin() + i, c.xyz.begin() + i + 3);
    c.xyz.swap(xyz);
    c.width = static_cast<std::uint32_t>(c.xyz.size() / 3);
    c.height = 1;
    c.intrinsics = {};
  }
  return c;
}

// The segmenter on the path a test names: the voxel path for the unorganized
// cloud (not re-gridded: regrid_test.cc covers re-gridding), the organized one else.
vp::SegmenterConfig path_config(bool organized) {
  vp::SegmenterConfig c;
  c.regrid_unorganized = organized;
  return c;
}

// For an unorganized cloud the labels follow the valid points.
std::vector<std::int32_t> labels_of(const vs::Frame& f, bool organized) {
  if (organized) return f.labels;
  std::vector<std::int32_t> out;
  for (std::size_t i = 0; i < f.labels.size(); ++i)
    if (std::isfinite(f.xyz[3 * i + 2])) out.push_back(f.labels[i]);
  return out;
}

// Share of object `label`'s pixels in each cluster, and each cluster's size.
struct Overlap {
  std::vector<std::map<int, std::size_t>> per_cluster;  // label -> pixels
  std::map<int, std::size_t> object_pixels;
};

Overlap overlap(const vp::Segmentation& seg, const std::vector<std::int32_t>& labels) {
  Overlap o;
  for (std::int32_t l : labels)
    if (l >= 0) ++o.object_pixels[l];
  for (const auto& c : seg.clusters) {
    std::map<int, std::size_t> m;
    for (std::uint32_t i : c.indices)
      if (labels[i] >= 0) ++m[labels[i]];
    o.per_cluster.push_back(m);
  }
  return o;
}

// Object `label` is found when one cluster holds >= 70 % of its pixels and
// those are >= 70 % of the cluster.
bool found_alone(const vp::Segmentation& seg, const Overlap& o, int label) {
  for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
    const auto it = o.per_cluster[c].find(label);
    if (it == o.per_cluster[c].end()) continue;
    const double of_object = static_cast<double>(it->second) / o.object_pixels.at(label);
    const double of_cluster = static_cast<double>(it->second) / seg.clusters[c].indices.size();
    if (of_object >= 0.7 && of_cluster >= 0.7) return true;
  }
  return false;
}

vs::Scene load(const std::string& name) { return vs::load_scene(kSource + "/config/scenes/" + name); }

vs::SceneObject box(const std::string& name, double l, double w, double h, double x, double y, double yaw_deg = 0) {
  vs::SceneObject o;
  o.name = name;
  o.type = vs::ObjectType::kBox;
  o.box_size_m = {l, w, h};
  o.x_m = x;
  o.y_m = y;
  o.yaw_rad = yaw_deg * M_PI / 180.0;
  return o;
}

vs::Scene scene_of(std::vector<vs::SceneObject> objects, double distance_m, double elevation_deg = 55,
                   double azimuth_deg = 0) {
  vs::Scene sc;
  sc.name = "touching";
  sc.camera = vs::CameraPose::orbit(Eigen::Vector3d::Zero(), distance_m, elevation_deg, azimuth_deg);
  sc.objects = std::move(objects);
  return sc;
}

std::string describe(const vp::Segmentation& seg) {
  std::string s;
  for (const auto& c : seg.clusters)
    s += "[" + std::to_string(c.points.size()) + " pts" + (c.merged_suspected ? " SUSPECTED" : "") +
         (c.merge_reason.empty() ? "" : ": " + c.merge_reason) + "] ";
  return s;
}

}  // namespace

namespace {

// Renders `sc`, segments it on the organized and on the voxel path, and
// expects every object of the scene to be its own cluster, none of them
// flagged (a notch hidden by the neighbour is occlusion, not two objects).
void expect_every_object_alone(const vs::Scene& sc, const std::string& context, std::uint64_t seed = 0) {
  const vs::Frame f = vs::render(sc, seed);
  for (bool organized : {true, false}) {
    const vp::Segmentation seg = vp::segment(to_cloud(f, organized).view(), path_config(organized));
    ASSERT_TRUE(seg.table_found) << context << ": " << seg.status;
    const Overlap o = overlap(seg, labels_of(f, organized));
    for (std::size_t label = 0; label < sc.objects.size(); ++label)
      EXPECT_TRUE(found_alone(seg, o, static_cast<int>(label)))
          << context << (organized ? ", organized: " : ", voxel: ") << sc.objects[label].name
          << " is not its own cluster; " << describe(seg);
    for (const auto& c : seg.clusters)
      EXPECT_FALSE(c.merged_suspected) << context << (organized ? ", organized: " : ", voxel: ") << describe(seg);
  }
}

}  // namespace

TEST(TouchingObjects, BoxesWithAHeightStepAndABottleSplitIntoThreeOnBothPaths) {
  // config/scenes/touching_objects.yaml: two boxes with flush front faces
  // (8 and 14 cm tall) and a bottle against the taller one.
  expect_every_object_alone(load("touching_objects.yaml"), "touching_objects.yaml");
}

TEST(TouchingObjects, FlushBoxesWithAStepSplitAtEveryDistanceOnBothPaths) {
  // Same front plane, 6 cm and 11 cm tall, seen from 0.7 to 1.3 m and from the side.
  for (double distance : {0.7, 1.0, 1.3})
    for (double azimuth : {0.0, 30.0})
      expect_every_object_alone(
          scene_of({box("low", 0.18, 0.12, 0.06, -0.09, 0.0), box("high", 0.14, 0.12, 0.11, 0.07, 0.0)}, distance, 55,
                   azimuth),
          std::to_string(distance) + " m, azimuth " + std::to_string(azimuth) + " deg");
}

// A flush stack: a box resting on a larger one with their front faces in one
// plane. Seen from the front, the lower box's front face lies under the upper
// box's front edge (in the top view, nearest to the upper top), but the upper
// box stands on the lower one's top (seen around it), so its walls end there:
// the face is the lower box's. Each box's cluster is >= 95 % that box (on
// ce4d6eb the upper cluster was 80-83 % upper). The upper box centred on the
// lower top at 0.7 and 1.0 m (at 1.0 m the upper box cuts the lower top in two
// arms on the organized path), and flush at the lower box's side too (an L
// of lower top around it) on the voxel path: on the organized path that L's
// side arm is another cluster when the split runs (joined across the occluder
// later), and the rest of the lower top, a strip behind the upper box, does
// not tell a stack from a tall box in front of a low one.
TEST(TouchingObjects, TheLowerBoxsFrontFaceInAFlushStackGoesToTheLowerBox) {
  struct Case {
    double distance_m, upper_x_m;
    bool organized;
  };
  for (const Case& k : {Case{0.7, 0.0, true}, Case{0.7, 0.0, false}, Case{1.0, 0.0, true}, Case{1.0, 0.0, false},
                        Case{0.7, 0.06, false}, Case{1.0, 0.06, false}}) {
    vs::SceneObject upper = box("upper", 0.12, 0.08, 0.06, k.upper_x_m, -0.04);  // front at y = -0.08, as the lower's
    upper.base_z_m = 0.06;
    const vs::Scene sc = scene_of({box("lower", 0.24, 0.16, 0.06, 0.0, 0.0), upper}, k.distance_m);
    const vs::Frame f = vs::render(sc, 1);
    const std::string where = std::to_string(k.distance_m) + " m, upper at x " + std::to_string(k.upper_x_m) +
                              (k.organized ? ", organized: " : ", voxel: ");
    const vp::Segmentation seg = vp::segment(to_cloud(f, k.organized).view(), path_config(k.organized));
    ASSERT_TRUE(seg.table_found) << where << seg.status;
    const Overlap o = overlap(seg, labels_of(f, k.organized));
    for (int label : {0, 1}) {
      std::size_t best = 0, best_n = 0;  // the cluster holding most of the box
      for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
        const auto it = o.per_cluster[c].find(label);
        if (it != o.per_cluster[c].end() && it->second > best_n) { best = c; best_n = it->second; }
      }
      ASSERT_GT(best_n, 0u) << where << describe(seg);
      EXPECT_GE(static_cast<double>(best_n) / seg.clusters[best].indices.size(), 0.95)
          << where << sc.objects[label].name << "'s cluster holds the other box's face; " << describe(seg);
      EXPECT_GE(static_cast<double>(best_n) / o.object_pixels.at(label), 0.7)
          << where << sc.objects[label].name << " is not one cluster; " << describe(seg);
    }
  }
}

TEST(TouchingObjects, StackedBoxesSplitOnTheVoxelPathToo) {
  // config/scenes/stacked_boxes.yaml: a small box on a big one, a rolling pin beside.
  for (std::uint64_t seed : {1u, 2u, 3u})
    expect_every_object_alone(load("stacked_boxes.yaml"), "stacked_boxes.yaml, seed " + std::to_string(seed), seed);
}

namespace {

// Renders a two-object scene and expects, on both paths, exactly one cluster
// holding (a quarter or more of) both objects (else the scene says nothing),
// flagged merged_suspected, and the flag in the estimates.
void expect_one_flagged_merge(const vs::Scene& sc, const std::string& context) {
  const vs::Frame f = vs::render(sc);
  for (bool organized : {true, false}) {
    const std::string where = context + (organized ? ", organized: " : ", voxel: ");
    const vp::Cloud cloud = to_cloud(f, organized);
    const vp::Segmentation seg = vp::segment(cloud.view(), path_config(organized));
    ASSERT_TRUE(seg.table_found) << where << seg.status;
    const Overlap o = overlap(seg, labels_of(f, organized));
    int merged = 0;
    for (std::size_t c = 0; c < seg.clusters.size(); ++c) {
      const auto& m = o.per_cluster[c];
      const bool holds_both = m.count(0) && m.count(1) && m.at(0) > o.object_pixels.at(0) / 4 &&
                              m.at(1) > o.object_pixels.at(1) / 4;
      if (!holds_both) continue;
      ++merged;
      EXPECT_TRUE(seg.clusters[c].merged_suspected) << where << describe(seg);
    }
    EXPECT_EQ(merged, 1) << where << "the scene must merge them: " << describe(seg);
    int flagged = 0;
    for (const auto& e : vp::estimate_objects(seg, cloud.view(), {})) flagged += (e.quality_flags & vp::kMergedSuspected) ? 1 : 0;
    EXPECT_EQ(flagged, 1) << where;
  }
}

}  // namespace

TEST(TouchingObjects, FlushEqualHeightBoxesInAnLAreFlaggedMergedSuspected) {
  // Two 8 cm boxes, the second against the end of the first: an L footprint
  // with one flat top and no seam a depth camera can see; seen from the front
  // at 0.8 and 1.2 m and from 30 deg aside; and a T of two 7 cm boxes.
  const std::vector<vs::SceneObject> l_shape = {box("long", 0.24, 0.08, 0.08, 0.0, 0.0),
                                                box("leg", 0.08, 0.16, 0.08, 0.08, 0.12)};
  const std::vector<vs::SceneObject> t_shape = {box("bar", 0.30, 0.08, 0.07, 0.0, 0.04),
                                                box("stem", 0.08, 0.14, 0.07, 0.0, -0.07)};
  expect_one_flagged_merge(scene_of(l_shape, 0.8), "L at 0.8 m");
  expect_one_flagged_merge(scene_of(l_shape, 1.2), "L at 1.2 m");
  expect_one_flagged_merge(scene_of(l_shape, 1.0, 55, 30), "L at 1.0 m, 30 deg azimuth");
  expect_one_flagged_merge(scene_of(t_shape, 0.9), "T at 0.9 m");
}

TEST(TouchingObjects, FlushLSceneFileGivesOneFlaggedEstimateOnBothPaths) {
  // config/scenes/touching_flush_l.yaml, all the way to the estimates.
  const vs::Scene sc = load("touching_flush_l.yaml");
  for (bool organized : {true, false}) {
    const vp::SceneEstimate s = vp::perceive(to_cloud(vs::render(sc), organized).view(), {path_config(organized), {}, {}});
    ASSERT_EQ(s.objects.size(), 1u) << (organized ? "organized" : "voxel");
    EXPECT_TRUE(s.objects[0].quality_flags & vp::kMergedSuspected) << (organized ? "organized" : "voxel");
  }
}

TEST(TouchingObjects, EqualBoxesWithAGapBetweenTheirTopsAreFlagged) {
  // 14 mm apart (closer than the 15 mm clustering tolerance): one cluster, two
  // disjoint flat tops at one height. (A gap narrower than a raster cell,
  // 5-8 mm here, is not resolved: such boxes look like one.)
  expect_one_flagged_merge(
      scene_of({box("left", 0.15, 0.12, 0.08, -0.082, 0.0), box("right", 0.15, 0.12, 0.08, 0.082, 0.0)}, 0.9),
      "14 mm gap");
}

TEST(TouchingObjects, FlagCanBeTurnedOff) {
  const vs::Scene sc = scene_of({box("long", 0.24, 0.08, 0.08, 0.0, 0.0), box("leg", 0.08, 0.16, 0.08, 0.08, 0.12)}, 0.9);
  vp::SegmenterConfig cfg;
  cfg.flag_merged_suspected = false;
  const vp::Segmentation seg = vp::segment(to_cloud(vs::render(sc), true).view(), cfg);
  ASSERT_FALSE(seg.clusters.empty());
  for (const auto& c : seg.clusters) EXPECT_FALSE(c.merged_suspected);
}

TEST(TouchingObjects, SingleObjectsAreNotFlagged) {
  // False positives are costly too: a single box, a standing cylinder, a cup-sized
  // cylinder, each seen from 0.6 to 1.4 m, and the Table I objects.
  std::vector<std::pair<std::string, vs::Scene>> scenes;
  for (double distance : {0.6, 1.0, 1.4}) {
    const std::string at = " at " + std::to_string(distance) + " m";
    scenes.emplace_back("box" + at, scene_of({box("box", 0.20, 0.12, 0.10, 0.0, 0.0, 20)}, distance));
    vs::SceneObject can;
    can.name = "can";
    can.type = vs::ObjectType::kStandingCylinder;
    can.radius_m = 0.045;
    can.height_m = 0.18;
    scenes.emplace_back("standing cylinder" + at, scene_of({can}, distance));
    vs::SceneObject pin;
    pin.name = "pin";
    pin.type = vs::ObjectType::kLyingCylinder;
    pin.radius_m = 0.04;
    pin.length_m = 0.3;
    pin.yaw_rad = 0.5;
    scenes.emplace_back("lying cylinder" + at, scene_of({pin}, distance));
  }
  for (const char* name : {"board_box_0deg.yaml", "rolling_pin_0deg.yaml", "pvc_pipe_0deg.yaml", "wood_stick_0deg.yaml",
                           "plastic_bottle_0deg.yaml"})
    scenes.emplace_back(name, load(name));
  for (const auto& [name, sc] : scenes)
    for (std::uint64_t seed : {1u, 2u})
      for (bool organized : {true, false}) {
        const vs::Frame f = vs::render(sc, seed);
        const vp::Cloud cloud = to_cloud(f, organized);
        const vp::SceneEstimate s = vp::perceive(cloud.view(), {path_config(organized), {}, {}});
        ASSERT_TRUE(s.table_found) << name << ": " << s.status;
        const vp::Segmentation seg = vp::segment(cloud.view(), path_config(organized));
        // Objects with enough points to be estimated (FEW_POINTS fragments are not objects).
        std::size_t reliable = 0;
        for (const auto& o : s.objects) reliable += (o.quality_flags & vp::kFewPoints) ? 0 : 1;
        EXPECT_EQ(reliable, sc.objects.size()) << name << (organized ? " organized" : " voxel") << ": "
                                                        << describe(seg);
        for (const auto& o : s.objects)
          EXPECT_FALSE(o.quality_flags & vp::kMergedSuspected)
              << name << (organized ? " organized" : " voxel") << " seed " << seed << ": " << describe(seg);
      }
}

TEST(TouchingObjects, RealStackedMosdBoxesAreSplitOrFlaggedAndSeparateBoxesAreNot) {
  const std::string dir = kSource + "/../shared/data/real/mosd";
  if (!std::filesystem::exists(dir))
    GTEST_SKIP() << "real data not found at " << dir << " (../shared/data/real is not part of the project)";
  // learn0: two separate boxes: no flag. learn17, learn20: stacked boxes: each
  // box its own cluster, or the cluster holding both flagged.
  std::map<std::string, int> flags, merged_unflagged, found;
  for (const char* name : {"learn0", "learn17", "learn20"}) {
    const std::string path = dir + "/" + name + ".pcd";
    if (!std::filesystem::exists(path)) GTEST_SKIP() << path << " missing";
    const vp::Cloud cloud = vp::read_cloud_file(path, {}, 0.001);
    const std::vector<int> labels = vp::read_pcd_labels(path);
    const vp::Segmentation seg = vp::segment(cloud.view(), {});
    ASSERT_TRUE(seg.table_found) << name << ": " << seg.status;
    std::vector<std::vector<std::uint32_t>> clusters;
    for (const auto& c : seg.clusters) {
      clusters.push_back(c.indices);
      flags[name] += c.merged_suspected ? 1 : 0;
      std::map<int, std::size_t> objects;
      for (std::uint32_t i : c.indices)
        if (labels[i] >= 20) ++objects[labels[i] / 10];
      int big = 0;
      for (const auto& [id, n] : objects) big += n * 4 >= c.indices.size() ? 1 : 0;
      if (big >= 2 && !c.merged_suspected) ++merged_unflagged[name];
    }
    found[name] = vg_test::score_segmentation(labels, clusters).found;
    std::printf("%s: %zu clusters, %d flagged merged_suspected, %d found; %s\n", name, seg.clusters.size(), flags[name],
                found[name], describe(seg).c_str());
  }
  EXPECT_EQ(flags["learn0"], 0);
  for (const char* name : {"learn17", "learn20"}) {
    EXPECT_EQ(merged_unflagged[name], 0) << name;
    EXPECT_EQ(found[name], 2) << name;
  }
}
