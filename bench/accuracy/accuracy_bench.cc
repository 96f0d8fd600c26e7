// Reproduces the paper's Table I (position error of the SCS origin) on synthetic
// scenes of its five objects at its rotations, over several noise seeds and
// camera distances, with the project's perception (perceive()).
//
//   vacgrasp_bench_accuracy [--scenes DIR] [--seeds N] [--distances 0.6,0.7,...]
//                           [--elevation-deg 50] [--lateral-px 0] [--noise kinect|tof|active_stereo|none]
//                           [--[no-]mixed-pixel-filter] [--only NAME_PART] [--verbose] [--no-join] [--no-side-walls] [--no-fragments]
//   vacgrasp_bench_accuracy --scene config/scenes/touching_objects.yaml [--seeds N]
//
// Errors are measured in the TRUE SCS axes (x along the object's major axis,
// y minor, z the top normal = height), the frame in which the paper's X/Y/Z
// grasp-position errors are meaningful; medians over seeds x distances.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "synthetic_cloud.hpp"  // tests/libs/perception

namespace vs = vacgrasp::synthetic;
namespace vp = vacgrasp::perception;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct PaperRow {
  const char* scene;
  const char* label;
  double x_mm, y_mm, z_mm;
};

constexpr double kNoPaper = std::numeric_limits<double>::quiet_NaN();

// Table I of the paper.
const PaperRow kPaper[] = {
    {"board_box_0deg", "Board box 0", 3.5, 2.4, 1.3},       {"board_box_45deg", "Board box 45", 1.9, 4.8, 2.4},
    {"rolling_pin_0deg", "Rolling pin 0", 4.2, 1.1, 2.2},   {"rolling_pin_45deg", "Rolling pin 45", 3.3, 3.6, 1.8},
    {"pvc_pipe_0deg", "PVC pipe 0", 7.2, 1.8, 20.6},        {"pvc_pipe_45deg", "PVC pipe 45", 10.2, 10.4, 20.5},
    {"wood_stick_0deg", "Wood stick 0", 4.1, 1.1, 1.9},     {"wood_stick_30deg", "Wood stick 30", 3.8, 1.9, 1.1},
    {"plastic_bottle_0deg", "Plastic bottle 0", 5.3, 2.2, 2.1},
    // Issue 13's thin objects (not in the paper): their width must be within 2 mm too.
    {"thin_stick_2cm_0deg", "Thin stick 2cm 0", kNoPaper, kNoPaper, kNoPaper},
    {"thin_batten_2cm_30deg", "Thin batten 2cm 30", kNoPaper, kNoPaper, kNoPaper},
};

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(q * v.size())) - 1);
  return v[i];
}

std::vector<double> parse_list(const std::string& s) {
  std::vector<double> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(std::stod(item));
  return out;
}

struct Samples {
  std::vector<double> ex, ey, ez, normal_deg, mass_pct, axis_deg, render_ms, perceive_ms;
  std::vector<double> width_err_mm;  // MVOBB minor extent - true, signed
  int frames = 0, found = 0;
  bool thin = false;                 // a thin object: its width is part of the target
  bool hollow = false;
  double true_mass = 0.0;
  std::vector<std::string> failures;
};

// --noise: the camera model replacing the scene's ("scene" keeps the scene file's).
void apply_noise_model(const std::string& name, vs::Scene& scene) {
  if (name == "none") scene.noise = vs::NoiseModel::none();
  if (name == "kinect") scene.noise = vs::NoiseModel::kinect();
  if (name == "tof") scene.noise = vs::NoiseModel::time_of_flight();
  if (name == "active_stereo") scene.noise = vs::NoiseModel::active_stereo();
}

// --scene FILE: every object of one scene at the scene's own camera, over the
// seeds: how often each object gets its own estimate (matched by centroid) and
// how far its SCS origin is; and how many estimates each frame produced.
int run_scene(const std::string& path, int seeds, bool verbose, const std::string& noise_model,
              bool mixed_pixel_filter, bool join_occluded, bool attach_side_walls, bool join_fragments) {
  vs::Scene scene;
  try {
    scene = vs::load_scene(path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  }
  apply_noise_model(noise_model, scene);
  vp::PerceptionConfig config;
  config.segmenter.join_occluded = join_occluded;
  config.segmenter.attach_side_walls = attach_side_walls;
  config.segmenter.join_surface_fragments = join_fragments;
  config.mixed_pixels.enabled = mixed_pixel_filter;
  std::vector<Samples> per_object(scene.objects.size());
  std::vector<double> estimates_per_frame;
  for (int seed = 1; seed <= seeds; ++seed) {
    const vs::Frame frame = vs::render(scene, static_cast<std::uint64_t>(seed));
    const vp::SceneEstimate est = vp::perceive(vg_test::view_of(frame), config);
    estimates_per_frame.push_back(static_cast<double>(est.objects.size()));
    if (verbose) {
      const Eigen::Vector3d n_true = frame.truth.table_ccs.normal;
      std::printf("seed %d: table %s, normal error %.2f deg, offset error %.1f mm; %zu estimates\n", seed,
                  est.table_found ? "found" : "NOT found",
                  std::acos(std::min(1.0, std::abs(est.table.normal.dot(n_true)))) * 180 / kPi,
                  1000 * (est.table.d - frame.truth.table_ccs.d), est.objects.size());
      for (const auto& o : est.objects)
        std::printf("  estimate %u: %u points, centroid %.3f m above the true table, dims %.3f %.3f %.3f\n", o.id,
                    o.point_count, n_true.dot(o.g_obj_ccs) + frame.truth.table_ccs.d, o.dimensions_m.x(),
                    o.dimensions_m.y(), o.dimensions_m.z());
    }
    for (std::size_t k = 0; k < frame.truth.objects.size(); ++k) {
      const vs::ObjectTruth& t = frame.truth.objects[k];
      Samples& s = per_object[k];
      ++s.frames;
      const vp::ObjectEstimate* best = nullptr;
      double best_d = 0.10;
      for (const auto& o : est.objects) {
        const double d = (o.g_obj_ccs - t.centroid_ccs).norm();
        if (d < best_d) {
          best_d = d;
          best = &o;
        }
      }
      if (!best) continue;
      ++s.found;
      const Eigen::Vector3d e = t.T_ccs_scs.linear().transpose() * (best->scs_in_ccs.position - t.scs_origin_ccs);
      s.ex.push_back(std::abs(e.x()) * 1000);
      s.ey.push_back(std::abs(e.y()) * 1000);
      s.ez.push_back(std::abs(e.z()) * 1000);
      s.axis_deg.push_back(100.0 * (best->dimensions_m.x() - t.dimensions_m.x()) / t.dimensions_m.x());
    }
  }
  std::printf("%s: %zu objects, %d seeds, estimates per frame: median %.0f (min %.0f, max %.0f)\n", path.c_str(),
              scene.objects.size(), seeds, median(estimates_per_frame),
              *std::min_element(estimates_per_frame.begin(), estimates_per_frame.end()),
              *std::max_element(estimates_per_frame.begin(), estimates_per_frame.end()));
  // No mass column: perception applies one material to every object of a frame.
  std::printf("%-16s | found | median SCS error X/Y/Z mm | length err %%\n", "object");
  for (std::size_t k = 0; k < per_object.size(); ++k) {
    const Samples& s = per_object[k];
    std::printf("%-16s | %2d/%-2d | %6.1f %6.1f %6.1f       | %+8.1f\n", scene.objects[k].name.c_str(), s.found,
                s.frames, median(s.ex), median(s.ey), median(s.ez), median(s.axis_deg));
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string scene_dir = std::string(VACGRASP_SOURCE_DIR) + "/config/scenes";
  int seeds = 5;
  std::vector<double> distances = {0.6, 0.7, 0.8, 0.9, 1.0};
  double elevation_deg = 50.0;
  double lateral_px = 0.0;
  bool verbose = false;
  bool join_occluded = true;
  bool attach_side_walls = true;
  bool join_fragments = true;
  std::string noise_model = "kinect";
  // --mixed-pixel-filter / --no-mixed-pixel-filter: perception with / without it (default: the library's).
  bool mixed_pixel_filter = vp::MixedPixelFilterConfig{}.enabled;
  std::string single_scene;  // --scene FILE: score every object of one scene instead of Table I
  std::string only;  // run only the scenes whose name contains this
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenes") scene_dir = next();
    else if (a == "--seeds") seeds = std::stoi(next());
    else if (a == "--distances") distances = parse_list(next());
    else if (a == "--elevation-deg") elevation_deg = std::stod(next());
    else if (a == "--lateral-px") lateral_px = std::stod(next());
    else if (a == "--verbose") verbose = true;
    else if (a == "--no-join") join_occluded = false;  // the occlusion join off: what it changes
    else if (a == "--no-side-walls") attach_side_walls = false;  // the side-wall pass off: what it changes
    else if (a == "--no-fragments") join_fragments = false;  // the surface-fragment pass off: what it changes
    else if (a == "--only") only = next();
    else if (a == "--noise") noise_model = next();
    else if (a == "--scene") single_scene = next();
    else if (a == "--no-mixed-pixel-filter") mixed_pixel_filter = false;
    else if (a == "--mixed-pixel-filter") mixed_pixel_filter = true;
    else {
      std::fprintf(stderr,
                   "usage: %s [--scenes DIR] [--seeds N] [--distances a,b,..] [--elevation-deg E] "
                   "[--lateral-px S] [--noise kinect|tof|active_stereo|none] [--[no-]mixed-pixel-filter] [--only NAME_PART] [--verbose] [--no-join] [--no-side-walls] [--no-fragments] | --scene FILE [--seeds N]\n",
                   argv[0]);
      return 2;
    }
  }
  if (noise_model != "kinect" && noise_model != "none" && noise_model != "tof" && noise_model != "active_stereo" &&
      noise_model != "scene") {
    std::fprintf(stderr, "--noise: expected kinect, tof, active_stereo, none or scene, got '%s'\n", noise_model.c_str());
    return 2;
  }
  if (seeds < 1 || distances.empty()) {
    std::fprintf(stderr, "--seeds must be >= 1 and --distances non-empty\n");
    return 2;
  }
  if (!single_scene.empty()) return run_scene(single_scene, seeds, verbose, noise_model == "kinect" ? "scene" : noise_model,
                                               mixed_pixel_filter, join_occluded, attach_side_walls, join_fragments);

  std::printf("Perception accuracy on synthetic Table I scenes: %d seeds x %zu distances (", seeds, distances.size());
  for (std::size_t i = 0; i < distances.size(); ++i) std::printf("%s%.2f", i ? "," : "", distances[i]);
  std::printf(" m camera to SCS origin), elevation %.0f deg, noise model %s%s\n", elevation_deg,
              noise_model.c_str(), lateral_px > 0 ? " + lateral jitter" : "");

  std::map<std::string, Samples> results;
  for (const PaperRow& row : kPaper) {
    if (!only.empty() && std::string(row.scene).find(only) == std::string::npos) continue;
    const std::string path = scene_dir + "/" + row.scene + ".yaml";
    vs::Scene scene;
    try {
      scene = vs::load_scene(path);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "%s\n", e.what());
      return 1;
    }
    apply_noise_model(noise_model, scene);
    scene.noise.lateral_sigma_px = lateral_px;
    const vs::SceneObject& obj = scene.objects.at(0);
    Samples& s = results[row.scene];
    s.thin = std::isnan(row.x_mm);
    const vs::SceneTruth truth0 = vs::compute_truth(scene);
    s.hollow = truth0.objects[0].hollow;
    s.true_mass = truth0.objects[0].mass_kg;

    vp::PerceptionConfig config;
    config.segmenter.join_occluded = join_occluded;
    config.segmenter.attach_side_walls = attach_side_walls;
    config.segmenter.join_surface_fragments = join_fragments;
    config.mixed_pixels.enabled = mixed_pixel_filter;
    // The material as an operator would declare it in config: density, and for the
    // board box and the pipe hollow with the wall thickness.
    vp::Material mat;
    mat.name = obj.material.name;
    mat.density_kg_m3 = obj.material.density_kg_m3;
    mat.hollow = truth0.objects[0].hollow;
    mat.wall_thickness_m = obj.type == vs::ObjectType::kHollowPipe ? obj.pipe_wall_m : obj.material.wall_thickness_m;
    config.estimator.materials = {{mat.name, mat}};
    config.estimator.default_material = mat.name;

    for (double distance : distances) {
      // Orbit around the true SCS origin (in world: the object's top).
      const Eigen::Vector3d target_world = truth0.T_world_camera * truth0.objects[0].scs_origin_ccs;
      scene.camera = vs::CameraPose::orbit(target_world, distance, elevation_deg, 0.0);
      for (int seed = 1; seed <= seeds; ++seed) {
        const auto t0 = std::chrono::steady_clock::now();
        const vs::Frame frame = vs::render(scene, static_cast<std::uint64_t>(seed));
        const auto t1 = std::chrono::steady_clock::now();
        const vp::SceneEstimate est = vp::perceive(vg_test::view_of(frame), config);
        const auto t2 = std::chrono::steady_clock::now();
        s.render_ms.push_back(std::chrono::duration<double, std::milli>(t1 - t0).count());
        s.perceive_ms.push_back(std::chrono::duration<double, std::milli>(t2 - t1).count());
        ++s.frames;
        const vs::ObjectTruth& t = frame.truth.objects[0];
        // The estimate whose centroid is nearest to the true centroid, within 10 cm
        // (matching on the centroid keeps a wrong SCS origin in the statistics).
        const vp::ObjectEstimate* best = nullptr;
        double best_d = 0.10;
        for (const auto& o : est.objects) {
          const double d = (o.g_obj_ccs - t.centroid_ccs).norm();
          if (d < best_d) {
            best_d = d;
            best = &o;
          }
        }
        if (!best) {
          std::ostringstream os;
          os << "d=" << distance << " seed=" << seed << ": not found (" << est.objects.size()
             << " objects, status '" << est.status << "'";
          for (const auto& o : est.objects)
            os << "; object " << o.id << " SCS origin " << 1000 * (o.scs_in_ccs.position - t.scs_origin_ccs).norm()
               << " mm off, centroid " << 1000 * (o.g_obj_ccs - t.centroid_ccs).norm() << " mm off, dims "
               << o.dimensions_m.transpose();
          os << ")";
          s.failures.push_back(os.str());
          continue;
        }
        ++s.found;
        const Eigen::Vector3d err_ccs = best->scs_in_ccs.position - t.scs_origin_ccs;
        const Eigen::Vector3d err_scs = t.T_ccs_scs.linear().transpose() * err_ccs;
        s.ex.push_back(std::abs(err_scs.x()) * 1000);
        s.ey.push_back(std::abs(err_scs.y()) * 1000);
        s.ez.push_back(std::abs(err_scs.z()) * 1000);
        const Eigen::Vector3d n_est = best->scs_in_ccs.rotation.col(2);
        s.normal_deg.push_back(std::acos(std::min(1.0, std::abs(n_est.dot(t.scs_z_ccs)))) * 180 / kPi);
        const Eigen::Vector3d x_est = best->scs_in_ccs.rotation.col(0);
        s.axis_deg.push_back(std::acos(std::min(1.0, std::abs(x_est.dot(t.scs_x_ccs)))) * 180 / kPi);
        s.mass_pct.push_back(100.0 * (best->mass_kg - t.mass_kg) / t.mass_kg);
        s.width_err_mm.push_back(1000.0 * (best->dimensions_m.y() - t.dimensions_m.y()));
        if (verbose) {
          // Where the top surface was found, in the estimate's SCS x (along the major axis).
          double top_min = 1e9, top_max = -1e9, top_ymin = 1e9, top_ymax = -1e9;
          for (const auto& q : best->top_surface_points_scs) {
            top_min = std::min<double>(top_min, q.x());
            top_max = std::max<double>(top_max, q.x());
            top_ymin = std::min<double>(top_ymin, q.y());
            top_ymax = std::max<double>(top_ymax, q.y());
          }
          const Eigen::Vector3d g_err = t.T_ccs_scs.linear().transpose() * (best->g_obj_ccs - t.centroid_ccs);
          std::printf("  %-20s d=%.2f seed=%d err_scs_mm=(%+.1f %+.1f %+.1f) n=%.2f deg axis=%.1f deg mass %.3f/%.3f kg (%s) "
                      "pts=%u dims=(%.3f %.3f %.3f)/(%.3f %.3f %.3f) top_x=[%+.3f %+.3f] top_y=[%+.3f %+.3f] n_top=%zu G_obj_err_mm=(%+.1f %+.1f %+.1f) fill=%.3f/%.3f flags=%u\n",
                      row.scene, distance, seed, err_scs.x() * 1000, err_scs.y() * 1000, err_scs.z() * 1000,
                      s.normal_deg.back(), s.axis_deg.back(), best->mass_kg, t.mass_kg,
                      vp::to_string(best->mass_source), best->point_count, best->dimensions_m.x(),
                      best->dimensions_m.y(), best->dimensions_m.z(), t.dimensions_m.x(), t.dimensions_m.y(),
                      t.dimensions_m.z(), top_min, top_max, top_ymin, top_ymax, best->top_surface_points_scs.size(), g_err.x() * 1000,
                      g_err.y() * 1000, g_err.z() * 1000, best->fill_rate,
                      t.envelope_volume_m3 / t.dimensions_m.prod(), best->quality_flags);
        }
      }
    }
  }

  std::printf("\n%-18s | %-17s | %-24s | %-6s | %-6s | %-19s | %-13s | %-5s | %s\n", "object rot(deg)",
              "paper X/Y/Z mm", "ours median X/Y/Z mm", "p90 mm", "n deg", "mass |err| sgn %", "width err mm", "found",
              "target");
  std::printf("%s\n", std::string(144, '-').c_str());
  int failed_targets = 0;
  for (const PaperRow& row : kPaper) {
    if (results.count(row.scene) == 0) continue;
    const Samples& s = results[row.scene];
    const double mx = median(s.ex), my = median(s.ey), mz = median(s.ez);
    std::vector<double> norms;
    for (std::size_t i = 0; i < s.ex.size(); ++i)
      norms.push_back(std::sqrt(s.ex[i] * s.ex[i] + s.ey[i] * s.ey[i] + s.ez[i] * s.ez[i]));
    std::vector<double> abs_mass;
    for (double m : s.mass_pct) abs_mass.push_back(std::abs(m));
    const double mass_med = median(s.mass_pct), mass_abs_med = median(abs_mass);
    const double n_med = median(s.normal_deg);
    const double mass_tol = s.hollow ? 15.0 : 5.0;
    std::string verdict;
    if (s.found < s.frames) verdict += "missed " + std::to_string(s.frames - s.found) + " ";
    if (!(mx <= 2.0)) verdict += "X ";
    if (!(my <= 2.0)) verdict += "Y ";
    if (!(mz <= 2.0)) verdict += "Z ";
    if (!(n_med <= 1.0)) verdict += "normal ";
    if (!(mass_abs_med <= mass_tol)) verdict += "mass ";
    std::vector<double> abs_width;
    for (double w : s.width_err_mm) abs_width.push_back(std::abs(w));
    const double width_abs_med = median(abs_width), width_med = median(s.width_err_mm);
    if (s.thin && !(width_abs_med <= 2.0)) verdict += "width ";
    if (verdict.empty()) verdict = "PASS";
    else {
      verdict = "FAIL: " + verdict;
      ++failed_targets;
    }
    char paper[64], ours[64], mass[64], width[64];
    if (s.thin) std::snprintf(paper, sizeof paper, "  (not in paper)");
    else std::snprintf(paper, sizeof paper, "%4.1f %4.1f %4.1f", row.x_mm, row.y_mm, row.z_mm);
    std::snprintf(width, sizeof width, "%5.1f %+6.1f", width_abs_med, width_med);
    std::snprintf(ours, sizeof ours, "%5.2f %5.2f %5.2f", mx, my, mz);
    std::snprintf(mass, sizeof mass, "%5.1f %+6.1f %s", mass_abs_med, mass_med, s.hollow ? "hollow" : "solid");
    std::printf("%-18s | %-17s | %-24s | %6.2f | %6.2f | %-19s | %-13s | %2d/%-2d | %s\n", row.label, paper, ours,
                percentile(norms, 0.9), n_med, mass, width, s.found, s.frames, verdict.c_str());
  }
  std::vector<double> render_all, perceive_all;
  for (const auto& kv : results) {
    render_all.insert(render_all.end(), kv.second.render_ms.begin(), kv.second.render_ms.end());
    perceive_all.insert(perceive_all.end(), kv.second.perceive_ms.begin(), kv.second.perceive_ms.end());
  }
  std::printf("\nmedian render %.1f ms/frame, median perceive %.1f ms/frame (wall clock, shared machine)\n",
              median(render_all), median(perceive_all));
  for (const auto& kv : results)
    for (std::size_t i = 0; i < std::min<std::size_t>(3, kv.second.failures.size()); ++i)
      std::printf("  %s: %s\n", kv.first.c_str(), kv.second.failures[i].c_str());
  std::printf("p90 mm: 90th percentile of the 3-D error; mass: median |error| and median signed error, %%; width: "
              "MVOBB minor extent - true, median |error| and median signed, mm\n");
  std::printf("targets: median |error| <= 2 mm per axis, normal <= 1 deg, mass <= 5 %% solid / 15 %% hollow, thin "
              "objects' width <= 2 mm: %d of %zu rows fail\n",
              failed_targets, results.size());
  return 0;
}
