// vacgrasp plan CLOUD [--graph G.yaml]: perception and the grasp planner on one
// cloud file, as JSON (objects in CCS and RCS, table, timing, one grasp per
// object), optionally a picture. The grasps come from the one planner the
// grasp solver components run (libs/grasp_planner) on the ObjectEstimate the
// perception component would publish (perception::to_message), so a cloud
// gets the same grasps here as in a running graph.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include <vacgrasp/config_file.hpp>
#include <vacgrasp/params.hpp>
#include <vacgrasp/runtime/graph.hpp>

#include "vacgrasp/perception/cloud_io.hpp"
#include "vacgrasp/perception/perception.hpp"

#ifdef VACGRASP_PLAN_HAS_GRASP
#include <vacgrasp/grasp_planner/grasp_planner.hpp>

#include "vacgrasp/perception/to_message.hpp"
#endif

#include "cli_support.hpp"
#include "commands.hpp"

namespace vacgrasp {
// Defined by libs/params (a friend of Params): wraps a parsed YAML map.
Params make_params_from_node(const YAML::Node& node, const std::string& source, const std::string& owner);
}  // namespace vacgrasp

namespace vacgrasp::cli {

namespace {

using namespace vacgrasp::perception;
using nlohmann::json;

const char* kAbout =
    "perceives one cloud file and plans a grasp per object (the perception and grasp solver\n"
    "components' algorithms), prints JSON.\n"
    "  CLOUD: .pcd, .ply or 16-bit depth .png (needs --intrinsics; --depth-scale default 0.001)\n"
    "  --graph: the parameters of the graph's perception and grasp_solver_* components (and its\n"
    "  file_sensor's intrinsics and depth scale for a depth PNG);\n"
    "  without it the defaults, with --gripper (default config/grippers/paper_two_cup.yaml when present)";

struct Grasp {
  bool planned = false;
  bool feasible = false;
  std::string reason;
  double x_m = 0, y_m = 0, yaw_rad = 0;
  std::vector<Eigen::Vector2d> cups_scs;
  double cup_radius_m = 0;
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
      n = vacgrasp::parse_yaml_text(vacgrasp::read_config_file(text), text);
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

// The first component of `graph` whose plugin satisfies `match`, or null.
template <class Match>
const ComponentConfig* find_plugin(const Graph& graph, Match match) {
  for (const auto& c : graph.components)
    if (match(c.plugin)) return &c;
  return nullptr;
}

#ifdef VACGRASP_PLAN_HAS_GRASP
// A vg::Grasp (the solver components' output) as plan's JSON grasp, in SCS as
// before, plus the robot-frame cups and the rank.
json grasp_json(const vg::Grasp& g, double cup_distance_m, Grasp& drawn) {
  const auto& q = g.tcp_in_rcs().orientation();
  // The planner sets a (unit) TCP orientation exactly when the solver found a pose.
  const bool has_pose = q.x() * q.x() + q.y() * q.y() + q.z() * q.z() + q.w() * q.w() > 0.5;
  drawn.planned = has_pose;
  drawn.feasible = g.feasible();
  json gj = {{"feasible", g.feasible()}, {"reason", g.reason()}, {"solver", g.solver()}, {"solve_ms", g.solve_ms()}};
  if (has_pose) {
    drawn.x_m = g.x_scs_m();
    drawn.y_m = g.y_scs_m();
    drawn.yaw_rad = g.yaw_rad();
    gj["pose"] = {{"x_m", g.x_scs_m()}, {"y_m", g.y_scs_m()}, {"yaw_deg", g.yaw_rad() * 180.0 / M_PI}};
    gj["cup_centers_m"] = json::array();
    for (const auto& c : grasp::cup_centers({g.x_scs_m(), g.y_scs_m(), g.yaw_rad()}, cup_distance_m)) {
      drawn.cups_scs.emplace_back(c.x, c.y);
      gj["cup_centers_m"].push_back({c.x, c.y});
    }
    gj["cup_centers_rcs_m"] = json::array();
    for (const auto& c : g.cup_centers_rcs()) gj["cup_centers_rcs_m"].push_back({c.x(), c.y(), c.z()});
    gj["vacuum_force_min_n"] = g.vacuum_force_min_n();
  } else {
    gj["pose"] = nullptr;
    gj["vacuum_force_min_n"] = nullptr;
  }
  gj["vacuum_level"] = g.has_vacuum_level() ? json{{"name", g.vacuum_level().name()},
                                                   {"pressure_bar", g.vacuum_level().pressure_bar()},
                                                   {"force_n", g.vacuum_level().force_n()}}
                                            : json(nullptr);
  gj["rank"] = g.rank();
  gj["reject_flags"] = g.reject_flags();
  return gj;
}
#endif

}  // namespace

int plan_command(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  std::string cloud_path, cell_path, image_path, intrinsics_text, debug_height_path, gripper_path, graph_path;
  std::string solver_name;  // empty: the graph's solver plugin, else lp
  bool no_grasp = false, json_flag = false;
  double depth_scale = 0.001;
  std::vector<std::string> sets;
  CLI::App app(kAbout, "vacgrasp plan");
  app.add_option("CLOUD", cloud_path, "the cloud file");
  app.add_flag("--json", json_flag, "print JSON (the default and only format)");
  app.add_option("--graph", graph_path, "take the perception and grasp solver parameters of this graph")
      ->type_name("G.yaml");
  app.add_option("--cell", cell_path, "cell file with T_rcs_ccs (overrides the graph's cell_file)")->type_name("FILE");
  app.add_option("--intrinsics", intrinsics_text, "pinhole intrinsics of a depth PNG")
      ->type_name("fx,fy,cx,cy|FILE.yaml");
  app.add_option("--depth-scale", depth_scale, "metres per depth PNG unit (default 0.001)")
      ->check(number_at_least(0, true))->type_name("M_PER_UNIT");
  app.add_option("--set", sets, "override a parameter; NAME: segmenter | object_estimator")
      ->allow_extra_args(false)->type_name("NAME.PARAM=VALUE");
  app.add_option("--image", image_path, "draw the objects and cups on the depth image")->type_name("OUT.png");
  app.add_option("--debug-height", debug_height_path, "")->group("");  // height above the table, 1 grey level per mm
  app.add_option("--gripper", gripper_path, "gripper file (overrides the graph's gripper_file)")->type_name("FILE.yaml");
  app.add_option("--solver", solver_name, "grasp solver (default: the graph's plugin, else lp)")
      ->check(one_of({"lp", "ipopt"}));
  app.add_flag("--no-grasp", no_grasp, "perception only");
  try {
    if (!parse_args(app, args, out)) return 0;
    if (cloud_path.empty()) {
      err << "vacgrasp plan: no cloud file given\n" << app.help();
      return 2;
    }
  } catch (const UsageError& e) {
    return usage_error(err, "plan", e.what());
  }
  (void)json_flag;
  try {
    std::optional<Graph> graph;
    if (!graph_path.empty()) graph = load_graph_file(graph_path);
    // --set NAME.PARAM=VALUE, split.
    struct Override {
      std::string name, param, value, text;
    };
    std::vector<Override> overrides;
    for (const std::string& s : sets) {
      const auto eq = s.find('=');
      const auto dot = s.find('.');
      if (eq == std::string::npos || dot == std::string::npos || dot > eq)
        throw std::runtime_error("--set: expected NAME.PARAM=VALUE, got '" + s + "'");
      Override o{s.substr(0, dot), s.substr(dot + 1, eq - dot - 1), s.substr(eq + 1), s};
      if (o.name != "segmenter" && o.name != "object_estimator")
        throw std::runtime_error("--set " + s + ": unknown component '" + o.name + "' (expected segmenter or object_estimator)");
      overrides.push_back(o);
    }
    PerceptionConfig config;
    if (graph) {
      // The perception component's parameters ({segmenter: {...}, object_estimator: {...}}).
      const ComponentConfig* c = find_plugin(*graph, [](const std::string& p) { return p == "perception"; });
      if (!c) throw std::runtime_error("--graph " + graph_path + ": no component of plugin 'perception'");
      Params params = c->params;
      for (const Override& o : overrides) params.set_from_text(o.name + "." + o.param, o.value);
      config = config_from_params(params);
      for (const std::string& key : params.unread_keys())
        throw std::runtime_error(params.owner() + ": unknown parameter '" + key + "'");
    } else {
      Params segp("component 'segmenter'"), estp("component 'object_estimator'");
      for (const Override& o : overrides) (o.name == "segmenter" ? segp : estp).set_from_text(o.param, o.value);
      config.segmenter = segmenter_config_from_params(segp);
      config.estimator = estimator_config_from_params(estp);
      for (const Params* p : {&segp, &estp})
        for (const std::string& key : p->unread_keys())
          throw std::runtime_error("--set: " + p->owner() + ": unknown parameter '" + key + "'");
    }
    if (!cell_path.empty()) config.estimator.T_rcs_ccs = load_cell_extrinsic(cell_path);
    CameraIntrinsics intr;
    if (graph) {
      // A depth PNG is read as the graph's file_sensor reads it: its intrinsics and depth scale.
      if (const ComponentConfig* camera = find_plugin(*graph, [](const std::string& p) { return p == "file_sensor"; })) {
        const Params& cp = camera->params;
        if (intrinsics_text.empty() && cp.has("intrinsics_file")) intrinsics_text = cp.get_path("intrinsics_file", "");
        if (intrinsics_text.empty() && cp.has("intrinsics")) {
          const auto k = cp.get_doubles("intrinsics", {}, 4);
          intr = {k[0], k[1], k[2], k[3]};
        }
        if (!app.count("--depth-scale")) depth_scale = cp.get_double("depth_scale_m", depth_scale, Bounds::positive());
      }
    }
    if (!intrinsics_text.empty()) intr = parse_intrinsics(intrinsics_text);
    const Cloud cloud = read_cloud_file(cloud_path, intr, depth_scale);
    const SceneEstimate scene = perceive(cloud.view(), config);

    std::vector<std::string> warnings = scene.warnings;
    std::vector<Grasp> grasps(scene.objects.size());
    std::vector<json> grasp_jsons(scene.objects.size());
    json pick_order = json::array();
#ifdef VACGRASP_PLAN_HAS_GRASP
    if (!no_grasp) {
      // The grasp solver component's parameters: the graph's, else the gripper file alone.
      std::optional<Params> planner_params;
      std::string solver = solver_name.empty() ? "lp" : solver_name;
      const std::string gripper_abs =
          gripper_path.empty() ? "" : std::filesystem::absolute(gripper_path).lexically_normal().string();
      if (graph) {
        const std::string prefix = "grasp_solver_";
        const ComponentConfig* c = find_plugin(*graph, [&](const std::string& p) { return p.rfind(prefix, 0) == 0; });
        if (!c) throw std::runtime_error("--graph " + graph_path + ": no component of plugin grasp_solver_lp or grasp_solver_ipopt");
        planner_params = c->params;
        if (solver_name.empty()) solver = c->plugin.substr(prefix.size());
        if (!gripper_abs.empty()) {
          // An absolute path, emitted as a YAML scalar: the graph's folder does not apply to it.
          YAML::Emitter scalar;
          scalar << gripper_abs;
          planner_params->set_from_text("gripper_file", scalar.c_str());
        }
      } else {
        std::string gripper = gripper_abs;
        if (gripper.empty() && std::filesystem::exists("config/grippers/paper_two_cup.yaml"))
          gripper = std::filesystem::absolute("config/grippers/paper_two_cup.yaml").lexically_normal().string();
        if (!gripper.empty()) {
          YAML::Node node;
          node["gripper_file"] = gripper;
          planner_params = make_params_from_node(node, "", "component 'grasp_solver'");
        }
      }
      if (!planner_params) {
        warnings.push_back("no grasp planned: no --gripper given and config/grippers/paper_two_cup.yaml not found");
      } else {
        const grasp_planner::PlannerConfig planner = grasp_planner::read_config(*planner_params);
        const std::unique_ptr<grasp::GraspSolver> grasp_solver = grasp::make_solver(solver);
        vg::ObjectEstimate estimate;
        to_message(scene, estimate);  // what the perception component publishes
        std::vector<std::string> notes;
        const vg::GraspCommand command = grasp_planner::plan_grasps(estimate, planner, *grasp_solver, &notes);
        for (const std::string& note : notes) err << "vacgrasp plan: note: " << note << "\n";
        for (const vg::Grasp& g : command.grasps()) {
          for (std::size_t i = 0; i < scene.objects.size(); ++i) {
            if (scene.objects[i].id != g.object_id()) continue;
            grasps[i].cup_radius_m = planner.gripper.gripper.cup_radius_m;
            grasp_jsons[i] = grasp_json(g, planner.gripper.gripper.cup_distance_m, grasps[i]);
          }
          pick_order.push_back(g.object_id());
        }
      }
    }
#else
    if (!no_grasp) warnings.push_back("no grasp planned: this build has no grasp planner (libs/grasp_planner)");
    (void)solver_name;
    (void)gripper_path;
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
      const std::size_t index = static_cast<std::size_t>(&o - scene.objects.data());
      if (!grasp_jsons[index].is_null()) j["objects"].back()["grasp"] = grasp_jsons[index];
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
    if (!pick_order.empty()) j["pick_order"] = pick_order;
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

}  // namespace vacgrasp::cli
