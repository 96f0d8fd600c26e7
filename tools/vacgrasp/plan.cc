// `vacgrasp plan CLOUD --json` (see plan_command.hpp).
#include "vacgrasp/perception/plan_command.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"

#ifdef VACGRASP_PLAN_HAS_PARAMS
#include <vacgrasp/params.hpp>
#endif
#ifdef VACGRASP_PLAN_HAS_GRASP
#include <filesystem>
#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/grasp/solver.hpp>
#endif

namespace vacgrasp::perception {

namespace {

using nlohmann::json;

const char* kUsage =
    "usage: vacgrasp plan CLOUD [--json] [--cell FILE] [--intrinsics fx,fy,cx,cy | --intrinsics FILE.yaml]\n"
    "                     [--depth-scale M_PER_UNIT] [--set NAME.PARAM=VALUE]... [--image OUT.png]\n"
    "                     [--gripper FILE.yaml] [--solver lp|ipopt] [--no-grasp]\n"
    "  CLOUD: .pcd, .ply or 16-bit depth .png (needs --intrinsics; --depth-scale default 0.001)\n"
    "  NAME:  segmenter | object_estimator (the component ids of the graph)\n"
    "  grasp: planned per object with --gripper (default config/grippers/paper_two_cup.yaml when present)\n";

struct Grasp {
  bool planned = false;
  bool feasible = false;
  std::string reason;
  double x_m = 0, y_m = 0, yaw_rad = 0;
  std::vector<Eigen::Vector2d> cups_scs;
  double cup_radius_m = 0;
  nlohmann::json json;
};

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }

json scs_json(const Pose& p) {
  return {{"origin_m", vec(p.position)},
          {"x_axis", vec(p.rotation.col(0))},
          {"y_axis", vec(p.rotation.col(1))},
          {"z_axis", vec(p.rotation.col(2))}};
}

json pose_json(const Pose& p) {
  const Eigen::Quaterniond q = p.quaternion();
  return {{"position_m", vec(p.position)}, {"orientation_xyzw", json::array({q.x(), q.y(), q.z(), q.w()})}};
}

CameraIntrinsics parse_intrinsics(const std::string& text) {
  CameraIntrinsics k;
  if (text.find(',') != std::string::npos) {
    std::vector<double> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
      try {
        v.push_back(std::stod(item));
      } catch (const std::exception&) {
        throw std::runtime_error("--intrinsics: expected 4 numbers fx,fy,cx,cy, got '" + text + "'");
      }
    }
    if (v.size() != 4) throw std::runtime_error("--intrinsics: expected 4 numbers fx,fy,cx,cy, got " + std::to_string(v.size()));
    k = {v[0], v[1], v[2], v[3]};
  } else {
    YAML::Node n;
    try {
      n = YAML::LoadFile(text);
    } catch (const std::exception& e) {
      throw std::runtime_error("--intrinsics " + text + ": " + e.what());
    }
    if (n["intrinsics"]) n = n["intrinsics"];
    for (const char* key : {"fx", "fy", "cx", "cy"})
      if (!n[key]) throw std::runtime_error(text + ": intrinsics: missing '" + std::string(key) + "'");
    k = {n["fx"].as<double>(), n["fy"].as<double>(), n["cx"].as<double>(), n["cy"].as<double>()};
  }
  if (!k.valid()) throw std::runtime_error("--intrinsics: fx and fy must be > 0");
  return k;
}

// Pinhole model for the picture: the given intrinsics, else a least-squares fit on the cloud.
CameraIntrinsics picture_intrinsics(const Cloud& cloud) {
  if (cloud.intrinsics.valid() || !cloud.view().organized()) return cloud.intrinsics;
  // u = fx * x/z + cx, v = fy * y/z + cy
  Eigen::Matrix2d Au = Eigen::Matrix2d::Zero(), Av = Eigen::Matrix2d::Zero();
  Eigen::Vector2d bu = Eigen::Vector2d::Zero(), bv = Eigen::Vector2d::Zero();
  const std::size_t n = cloud.view().size();
  for (std::size_t i = 0; i < n; i += 37) {
    const float* p = &cloud.xyz[3 * i];
    if (!std::isfinite(p[2]) || p[2] <= 0) continue;
    const double u = static_cast<double>(i % cloud.width), v = static_cast<double>(i / cloud.width);
    const Eigen::Vector2d ru(p[0] / p[2], 1.0), rv(p[1] / p[2], 1.0);
    Au += ru * ru.transpose(); bu += ru * u;
    Av += rv * rv.transpose(); bv += rv * v;
  }
  if (std::abs(Au.determinant()) < 1e-12 || std::abs(Av.determinant()) < 1e-12) return {};
  const Eigen::Vector2d su = Au.ldlt().solve(bu), sv = Av.ldlt().solve(bv);
  return {su(0), sv(0), su(1), sv(1)};
}

void write_picture(const std::string& path, const Cloud& cloud, const SceneEstimate& scene, const std::vector<Grasp>& grasps) {
  const CloudView view = cloud.view();
  if (!view.organized()) throw std::runtime_error("--image: needs an organized cloud (an image), got an unorganized one");
  const int W = static_cast<int>(cloud.width), H = static_cast<int>(cloud.height);
  cv::Mat gray(H, W, CV_8UC1, cv::Scalar(0));
  float zmin = 1e30f, zmax = -1e30f;
  for (std::size_t i = 0; i < view.size(); ++i) {
    const float z = cloud.xyz[3 * i + 2];
    if (std::isfinite(z)) { zmin = std::min(zmin, z); zmax = std::max(zmax, z); }
  }
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const float z = cloud.xyz[3 * (static_cast<std::size_t>(v) * W + u) + 2];
      if (std::isfinite(z) && zmax > zmin) gray.at<unsigned char>(v, u) = static_cast<unsigned char>(255 - 200 * (z - zmin) / (zmax - zmin));
    }
  cv::Mat img;
  cv::cvtColor(gray, img, cv::COLOR_GRAY2BGR);
  const CameraIntrinsics k = picture_intrinsics(cloud);
  auto project = [&](const Eigen::Vector3d& p) { return cv::Point(static_cast<int>(std::lround(k.fx * p.x() / p.z() + k.cx)), static_cast<int>(std::lround(k.fy * p.y() / p.z() + k.cy))); };
  const cv::Scalar colors[] = {{0, 200, 255}, {255, 128, 0}, {0, 255, 0}, {255, 0, 255}, {255, 255, 0}, {0, 128, 255}};
  for (const ObjectEstimate& o : scene.objects) {
    cv::Mat mask(H, W, CV_8UC1, cv::Scalar(0));
    for (std::uint32_t i : o.indices) mask.at<unsigned char>(static_cast<int>(i / W), static_cast<int>(i % W)) = 255;
    cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {7, 7}));
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_SIMPLE);
    cv::drawContours(img, contours, -1, colors[o.id % 6], 2);
    if (!k.valid()) continue;
    const Eigen::Vector3d c = o.scs_in_ccs.position;
    const double len = 0.05;
    cv::arrowedLine(img, project(c), project(c + len * o.scs_in_ccs.rotation.col(0)), {0, 0, 255}, 2);
    cv::arrowedLine(img, project(c), project(c + len * o.scs_in_ccs.rotation.col(1)), {0, 255, 0}, 2);
    cv::arrowedLine(img, project(c), project(c + len * o.scs_in_ccs.rotation.col(2)), {255, 0, 0}, 2);
    cv::putText(img, std::to_string(o.id), project(c) + cv::Point(6, -6), cv::FONT_HERSHEY_SIMPLEX, 0.6, colors[o.id % 6], 2);
    if (o.id < grasps.size() && grasps[o.id].planned) {
      const Grasp& g = grasps[o.id];
      for (const Eigen::Vector2d& cup : g.cups_scs) {
        std::vector<cv::Point> ring;
        for (int k = 0; k < 24; ++k) {
          const double a = 2 * M_PI * k / 24;
          const Eigen::Vector3d q(cup.x() + g.cup_radius_m * std::cos(a), cup.y() + g.cup_radius_m * std::sin(a), 0.0);
          ring.push_back(project(c + o.scs_in_ccs.rotation * q));
        }
        cv::polylines(img, ring, true, g.feasible ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), 2);
      }
    }
  }
  if (!cv::imwrite(path, img)) throw std::runtime_error("--image " + path + ": cannot write the picture");
}

}  // namespace

int run_plan_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string cloud_path, cell_path, image_path, intrinsics_text, debug_height_path, gripper_path, solver_name = "lp";
  bool no_grasp = false;
  double depth_scale = 0.001;
  std::vector<std::string> sets;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    auto value = [&](const char* opt) -> std::string {
      if (i + 1 >= args.size()) throw std::runtime_error(std::string(opt) + ": missing value");
      return args[++i];
    };
    try {
      if (a == "--json") continue;
      if (a == "-h" || a == "--help") { out << kUsage; return 0; }
      if (a == "--cell") cell_path = value("--cell");
      else if (a == "--image") image_path = value("--image");
      else if (a == "--debug-height") debug_height_path = value("--debug-height");  // undocumented: height above the table, 1 grey level per mm
      else if (a == "--intrinsics") intrinsics_text = value("--intrinsics");
      else if (a == "--depth-scale") depth_scale = std::stod(value("--depth-scale"));
      else if (a == "--set") sets.push_back(value("--set"));
      else if (a == "--gripper") gripper_path = value("--gripper");
      else if (a == "--solver") solver_name = value("--solver");
      else if (a == "--no-grasp") no_grasp = true;
      else if (a.rfind("--", 0) == 0) throw std::runtime_error("unknown option '" + a + "'");
      else if (cloud_path.empty()) cloud_path = a;
      else throw std::runtime_error("more than one cloud given ('" + cloud_path + "', '" + a + "')");
    } catch (const std::exception& e) {
      err << "vacgrasp plan: " << e.what() << "\n" << kUsage;
      return 2;
    }
  }
  if (cloud_path.empty()) {
    err << "vacgrasp plan: no cloud file given\n" << kUsage;
    return 2;
  }
  try {
    PerceptionConfig config;
#ifdef VACGRASP_PLAN_HAS_PARAMS
    {
      Params segp("component 'segmenter'"), estp("component 'object_estimator'");
      for (const std::string& s : sets) {
        const auto eq = s.find('=');
        const auto dot = s.find('.');
        if (eq == std::string::npos || dot == std::string::npos || dot > eq)
          throw std::runtime_error("--set: expected NAME.PARAM=VALUE, got '" + s + "'");
        const std::string name = s.substr(0, dot), param = s.substr(dot + 1, eq - dot - 1), val = s.substr(eq + 1);
        if (name == "segmenter") segp.set_from_text(param, val);
        else if (name == "object_estimator") estp.set_from_text(param, val);
        else throw std::runtime_error("--set " + s + ": unknown component '" + name + "' (expected segmenter or object_estimator)");
      }
      config.segmenter = segmenter_config_from_params(segp);
      config.estimator = estimator_config_from_params(estp);
      for (const Params* p : {&segp, &estp})
        for (const std::string& key : p->unread_keys())
          throw std::runtime_error("--set: " + p->owner() + ": unknown parameter '" + key + "'");
    }
#else
    if (!sets.empty()) throw std::runtime_error("--set: this build has no parameter support (vacgrasp_sdk missing)");
#endif
    if (!cell_path.empty()) config.estimator.T_rcs_ccs = load_cell_extrinsic(cell_path);
    CameraIntrinsics intr;
    if (!intrinsics_text.empty()) intr = parse_intrinsics(intrinsics_text);
    const Cloud cloud = read_cloud_file(cloud_path, intr, depth_scale);
    const SceneEstimate scene = perceive(cloud.view(), config);

    std::vector<std::string> warnings = scene.warnings;
    std::vector<Grasp> grasps(scene.objects.size());
#ifdef VACGRASP_PLAN_HAS_GRASP
    if (!no_grasp) {
      if (gripper_path.empty() && std::filesystem::exists("config/grippers/paper_two_cup.yaml"))
        gripper_path = "config/grippers/paper_two_cup.yaml";
      if (gripper_path.empty()) {
        warnings.push_back("no grasp planned: no --gripper given and config/grippers/paper_two_cup.yaml not found");
      } else {
        const grasp::GripperConfig gripper = grasp::parse_gripper_file(gripper_path);
        const std::unique_ptr<grasp::GraspSolver> solver = grasp::make_solver(solver_name);
        for (std::size_t i = 0; i < scene.objects.size(); ++i) {
          const ObjectEstimate& o = scene.objects[i];
          Grasp& g = grasps[i];
          g.cup_radius_m = gripper.gripper.cup_radius_m;
          grasp::GraspProblem problem;
          problem.mass_kg = o.mass_kg;
          problem.com_scs_m = {o.com_scs_m.x(), o.com_scs_m.y(), o.com_scs_m.z()};
          for (const auto& p : o.top_surface_polygon_scs) problem.surface_polygon_m.push_back({p.x(), p.y()});
          problem.gripper = gripper.gripper;
          try {
            const grasp::GraspSolution sol = solver->solve(problem);
            g.planned = sol.pose.has_value();
            g.feasible = sol.feasible;
            json gj = {{"feasible", sol.feasible}, {"reason", sol.reason}, {"solver", sol.solver}, {"solve_ms", sol.solve_ms}};
            if (sol.pose) {
              g.x_m = sol.pose->x_m;
              g.y_m = sol.pose->y_m;
              g.yaw_rad = sol.pose->yaw_rad;
              gj["pose"] = {{"x_m", g.x_m}, {"y_m", g.y_m}, {"yaw_deg", g.yaw_rad * 180.0 / M_PI}};
              const auto cups = grasp::cup_centers(*sol.pose, gripper.gripper.cup_distance_m);
              gj["cup_centers_m"] = json::array();
              for (const auto& c : cups) {
                g.cups_scs.emplace_back(c.x, c.y);
                gj["cup_centers_m"].push_back({c.x, c.y});
              }
            } else {
              gj["pose"] = nullptr;
            }
            gj["vacuum_force_min_n"] = sol.vacuum_force_min_n ? json(*sol.vacuum_force_min_n) : json(nullptr);
            gj["vacuum_level"] = sol.vacuum_level ? json{{"name", sol.vacuum_level->name},
                                                         {"pressure_bar", sol.vacuum_level->pressure_bar},
                                                         {"force_n", sol.vacuum_level->force_n}}
                                                  : json(nullptr);
            if (o.quality_flags & kMergedSuspected) {
              // Same words as the grasp components (components/grasp_solver_lp).
              const std::string warning =
                  "perception suspects this cluster holds several touching objects (QUALITY_MERGED_SUSPECTED): planned as one";
              gj["reason"] = sol.reason.empty() ? warning : sol.reason + "; " + warning;
            }
            g.json = gj;
          } catch (const std::exception& e) {
            g.json = {{"feasible", false}, {"reason", std::string("no grasp problem for this object: ") + e.what()}};
          }
        }
      }
    }
#else
    if (!no_grasp) warnings.push_back("no grasp planned: this build has no grasp solver (libs/grasp)");
#endif

    json j;
    j["objects"] = json::array();
    json robot_objects = json::array();
    for (const ObjectEstimate& o : scene.objects) {
      json poly = json::array();
      for (const auto& p : o.top_surface_polygon_scs) poly.push_back({p.x(), p.y()});
      j["objects"].push_back({{"id", o.id},
                              {"points", o.point_count},
                              {"centroid_m", vec(o.g_obj_ccs)},
                              {"dimensions_m", vec(o.dimensions_m)},
                              {"volume_m3", o.volume_m3},
                              {"mass_kg", o.mass_kg},
                              {"mass_source", to_string(o.mass_source)},
                              {"material", o.material},
                              {"fill_rate", o.fill_rate},
                              {"com_scs_m", vec(o.com_scs_m)},
                              {"scs", scs_json(o.scs_in_ccs)},
                              {"ocs", pose_json(o.ocs_in_ccs)},
                              {"top_surface_polygon_scs_m", poly},
                              {"quality_flags", o.quality_flags}});
      if (!grasps[o.id].json.is_null()) j["objects"].back()["grasp"] = grasps[o.id].json;
      robot_objects.push_back({{"id", o.id},
                               {"centroid_m", vec(o.ocs_in_rcs.position)},
                               {"scs", scs_json(o.scs_in_rcs)},
                               {"ocs", pose_json(o.ocs_in_rcs)}});
    }
    j["table"] = {{"found", scene.table_found}, {"normal", vec(scene.table.normal)}, {"d", scene.table.d}};
    j["timing_ms"] = {{"crop", scene.timing.crop_ms},       {"downsample", scene.timing.downsample_ms},
                      {"table", scene.timing.table_ms},     {"cluster", scene.timing.cluster_ms},
                      {"estimate", scene.timing.estimate_ms}, {"total", scene.timing.total_ms}};
    json T = json::array();
    for (int r = 0; r < 4; ++r) {
      json row = json::array();
      for (int c = 0; c < 4; ++c) row.push_back(config.estimator.T_rcs_ccs(r, c));
      T.push_back(row);
    }
    j["robot"] = {{"frame", "rcs"}, {"T_rcs_ccs", T}, {"objects", robot_objects}};
    j["status"] = scene.status;
    j["warnings"] = warnings;
    if (!image_path.empty()) write_picture(image_path, cloud, scene, grasps);
    if (!debug_height_path.empty() && scene.table_found && cloud.view().organized()) {
      cv::Mat img(static_cast<int>(cloud.height), static_cast<int>(cloud.width), CV_8UC3, cv::Scalar(0, 0, 0));
      for (std::size_t i = 0; i < cloud.view().size(); ++i) {
        const Eigen::Vector3d p(cloud.xyz[3 * i], cloud.xyz[3 * i + 1], cloud.xyz[3 * i + 2]);
        if (!p.allFinite()) continue;
        const double h = scene.table.distance(p) * 1000.0;
        cv::Vec3b& px = img.at<cv::Vec3b>(static_cast<int>(i / cloud.width), static_cast<int>(i % cloud.width));
        if (h < -10) px = cv::Vec3b(128, 0, 0);
        else if (h < 12) px = cv::Vec3b(0, 128, 0);
        else px = cv::Vec3b(0, 0, static_cast<unsigned char>(std::min(255.0, 60 + h)));
      }
      cv::imwrite(debug_height_path, img);
    }
    out << j.dump() << "\n";
    for (const std::string& w : warnings) err << "vacgrasp plan: warning: " << w << "\n";
    return 0;
  } catch (const std::exception& e) {
    err << "vacgrasp plan: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace vacgrasp::perception
