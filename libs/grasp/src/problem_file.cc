#include <vacgrasp/grasp/problem_file.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include <vacgrasp/grasp/geometry.hpp>

#include "format.hpp"

namespace vacgrasp::grasp {

namespace {

// Locates messages at a node: "file:line:col: field: message".
class Reader {
 public:
  explicit Reader(std::string source) : source_(std::move(source)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& field, const std::string& message) const {
    std::ostringstream s;
    s << source_;
    if (at.IsDefined() && at.Mark().line >= 0) s << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
    s << ": " << (field.empty() ? "" : field + ": ") << message;
    throw ProblemFileError(s.str());
  }

  // Every key of `map` must be one of `allowed`.
  void only_keys(const YAML::Node& map, const std::string& where, const std::set<std::string>& allowed) const {
    if (!map.IsMap()) fail(map, where, "expected a map");
    for (const auto& kv : map) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list;
        for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(kv.first, join(where, key), "unknown field (expected one of: " + list + ")");
      }
    }
  }

  static std::string join(const std::string& where, const std::string& key) {
    return where.empty() ? key : where + "." + key;
  }

  double number(const YAML::Node& node, const std::string& field) const {
    if (!node.IsDefined() || node.IsNull()) fail(node, field, "missing");
    if (!node.IsScalar()) fail(node, field, "expected a number");
    try {
      const double v = node.as<double>();
      if (!std::isfinite(v)) fail(node, field, "expected a finite number, got " + node.Scalar());
      return v;
    } catch (const YAML::Exception&) {
      fail(node, field, "expected a number, got '" + node.Scalar() + "'");
    }
  }

  double required(const YAML::Node& map, const std::string& where, const std::string& key) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined()) fail(map, join(where, key), "missing (required)");
    return number(n, join(where, key));
  }

  double optional(const YAML::Node& map, const std::string& where, const std::string& key, double fallback) const {
    const YAML::Node n = map[key];
    if (!n.IsDefined()) return fallback;
    return number(n, join(where, key));
  }

  std::vector<double> numbers(const YAML::Node& node, const std::string& field, std::size_t size) const {
    if (!node.IsSequence()) fail(node, field, "expected a list of " + std::to_string(size) + " numbers");
    if (node.size() != size)
      fail(node, field, "expected " + std::to_string(size) + " numbers, got " + std::to_string(node.size()));
    std::vector<double> out;
    for (std::size_t i = 0; i < node.size(); ++i) out.push_back(number(node[i], field + "[" + std::to_string(i) + "]"));
    return out;
  }

  Vec3 vec3(const YAML::Node& node, const std::string& field) const {
    const auto v = numbers(node, field, 3);
    return {v[0], v[1], v[2]};
  }

  void check(bool ok, const YAML::Node& at, const std::string& field, const std::string& message) const {
    if (!ok) fail(at, field, message);
  }

  const std::string& source() const { return source_; }

 private:
  std::string source_;
};

YAML::Node load(const std::string& text, const std::string& source) {
  try {
    return YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    std::ostringstream s;
    s << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": YAML syntax error: " << e.msg;
    throw ProblemFileError(s.str());
  }
}

std::string read_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ProblemFileError(path + ": cannot open file");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

GripperConfig read_gripper(const Reader& r, const YAML::Node& node, const std::string& where) {
  r.only_keys(node, where,
              {"cup_radius_m", "cup_distance_m", "friction", "min_contact_force_n", "contact_model", "vacuum_levels",
               "stand_off_m", "description"});
  GripperConfig cfg;
  Gripper& g = cfg.gripper;
  auto field = [&](const std::string& k) { return Reader::join(where, k); };
  g.cup_radius_m = r.required(node, where, "cup_radius_m");
  r.check(g.cup_radius_m > 0, node["cup_radius_m"], field("cup_radius_m"), "expected > 0, got " + fmt(g.cup_radius_m));
  g.cup_distance_m = r.required(node, where, "cup_distance_m");
  r.check(g.cup_distance_m >= 2 * g.cup_radius_m, node["cup_distance_m"], field("cup_distance_m"),
          "expected >= 2 * cup_radius_m = " + fmt(2 * g.cup_radius_m) + " (the cups would overlap), got " +
              fmt(g.cup_distance_m));
  g.friction = r.required(node, where, "friction");
  r.check(g.friction >= 0, node["friction"], field("friction"), "expected >= 0, got " + fmt(g.friction));
  g.min_contact_force_n = r.optional(node, where, "min_contact_force_n", 0.0);
  r.check(g.min_contact_force_n >= 0, node["min_contact_force_n"], field("min_contact_force_n"),
          "expected >= 0, got " + fmt(g.min_contact_force_n));
  if (node["contact_model"].IsDefined()) {
    const YAML::Node m = node["contact_model"];
    const std::string model = m.IsScalar() ? m.Scalar() : "";
    if (model == "point") g.contact_model = ContactModel::point;
    else if (model == "ring") g.contact_model = ContactModel::ring;
    else r.fail(m, field("contact_model"), "expected point or ring, got '" + model + "'");
  }
  cfg.stand_off_m = r.optional(node, where, "stand_off_m", cfg.stand_off_m);
  r.check(cfg.stand_off_m >= 0, node["stand_off_m"], field("stand_off_m"), "expected >= 0, got " + fmt(cfg.stand_off_m));
  if (node["description"].IsDefined()) cfg.description = node["description"].as<std::string>();
  const YAML::Node levels = node["vacuum_levels"];
  if (!levels.IsDefined()) r.fail(node, field("vacuum_levels"), "missing (required)");
  if (!levels.IsSequence() || levels.size() == 0)
    r.fail(levels, field("vacuum_levels"), "expected a non-empty list of {name, pressure_bar, force_n}");
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const YAML::Node l = levels[i];
    const std::string lw = field("vacuum_levels") + "[" + std::to_string(i) + "]";
    r.only_keys(l, lw, {"name", "pressure_bar", "force_n"});
    VacuumLevel v;
    if (!l["name"].IsDefined() || !l["name"].IsScalar() || l["name"].Scalar().empty())
      r.fail(l, lw + ".name", "missing (required)");
    v.name = l["name"].Scalar();
    v.pressure_bar = r.required(l, lw, "pressure_bar");
    r.check(v.pressure_bar >= 0, l["pressure_bar"], lw + ".pressure_bar", "expected >= 0, got " + fmt(v.pressure_bar));
    v.force_n = r.required(l, lw, "force_n");
    r.check(v.force_n > 0, l["force_n"], lw + ".force_n", "expected > 0, got " + fmt(v.force_n));
    g.vacuum_levels.push_back(v);
  }
  return cfg;
}

std::vector<LoadCase> read_load_cases(const Reader& r, const YAML::Node& node) {
  std::vector<LoadCase> cases;
  if (!node.IsSequence()) r.fail(node, "load_cases", "expected a list of load cases");
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node c = node[i];
    const std::string where = "load_cases[" + std::to_string(i) + "]";
    r.only_keys(c, where, {"tilt_x_deg", "gravity_scs_mps2", "accel_scs_mps2"});
    const bool tilt = c["tilt_x_deg"].IsDefined(), grav = c["gravity_scs_mps2"].IsDefined();
    if (tilt && grav) {
      r.fail(c["gravity_scs_mps2"], where,
             "give tilt_x_deg or gravity_scs_mps2, not both (tilt_x_deg sets gravity 9.81 (0, -sin b, -cos b))");
    }
    const Vec3 accel = c["accel_scs_mps2"].IsDefined() ? r.vec3(c["accel_scs_mps2"], where + ".accel_scs_mps2") : Vec3{};
    LoadCase lc;
    if (tilt) {
      lc = LoadCase::tilt_x(r.number(c["tilt_x_deg"], where + ".tilt_x_deg"), accel);
    } else if (grav) {
      lc = LoadCase::gravity(r.vec3(c["gravity_scs_mps2"], where + ".gravity_scs_mps2"), accel);
    } else {
      lc = LoadCase::gravity({0.0, 0.0, -kStandardGravityMps2}, accel);
      lc.label = "gravity (0, 0, -9.81)";
    }
    if (accel.x != 0.0 || accel.y != 0.0 || accel.z != 0.0) {
      lc.label += ", accel_scs_mps2 [" + fmt(accel.x) + ", " + fmt(accel.y) + ", " + fmt(accel.z) + "]";
    }
    cases.push_back(lc);
  }
  return cases;
}

std::string dir_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : path.substr(0, slash);
}

}  // namespace

GripperConfig parse_gripper_text(const std::string& text, const std::string& source) {
  const Reader r(source);
  const YAML::Node root = load(text, source);
  if (!root.IsMap()) r.fail(root, "", "expected a map of gripper fields");
  return read_gripper(r, root, "");
}

GripperConfig parse_gripper_file(const std::string& path) { return parse_gripper_text(read_file(path), path); }

std::vector<LoadCase> parse_load_cases_text(const std::string& text, const std::string& source) {
  const Reader r(source);
  return read_load_cases(r, load(text, source));
}

GraspProblem parse_problem_text(const std::string& text, const std::string& source, const std::string& base_dir) {
  const Reader r(source);
  const YAML::Node root = load(text, source);
  if (!root.IsMap()) r.fail(root, "", "expected a map with object, gripper, load_cases ...");
  r.only_keys(root, "", {"object", "gripper", "gripper_file", "safety_factor", "load_cases", "pose"});
  GraspProblem p;
  const YAML::Node obj = root["object"];
  if (!obj.IsDefined()) r.fail(root, "object", "missing (required)");
  r.only_keys(obj, "object", {"mass_kg", "com_scs_m", "surface_polygon_m"});
  p.mass_kg = r.required(obj, "object", "mass_kg");
  r.check(p.mass_kg > 0, obj["mass_kg"], "object.mass_kg", "expected > 0, got " + fmt(p.mass_kg));
  if (!obj["com_scs_m"].IsDefined()) r.fail(obj, "object.com_scs_m", "missing (required)");
  p.com_scs_m = r.vec3(obj["com_scs_m"], "object.com_scs_m");
  const YAML::Node poly = obj["surface_polygon_m"];
  if (!poly.IsDefined()) r.fail(obj, "object.surface_polygon_m", "missing (required)");
  if (!poly.IsSequence()) r.fail(poly, "object.surface_polygon_m", "expected a list of [x, y] points");
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto v = r.numbers(poly[i], "object.surface_polygon_m[" + std::to_string(i) + "]", 2);
    p.surface_polygon_m.push_back({v[0], v[1]});
  }
  try {
    check_convex_ccw(p.surface_polygon_m);
  } catch (const std::invalid_argument& e) {
    r.fail(poly, "object", e.what());
  }

  const bool inline_gripper = root["gripper"].IsDefined(), file_gripper = root["gripper_file"].IsDefined();
  if (inline_gripper && file_gripper) r.fail(root["gripper_file"], "gripper_file", "give gripper or gripper_file, not both");
  if (inline_gripper) {
    p.gripper = read_gripper(r, root["gripper"], "gripper").gripper;
  } else if (file_gripper) {
    std::string path = root["gripper_file"].as<std::string>();
    if (!path.empty() && path[0] != '/') path = base_dir + "/" + path;
    p.gripper = parse_gripper_file(path).gripper;
  } else {
    r.fail(root, "gripper", "missing (required; or gripper_file)");
  }

  p.safety_factor = r.optional(root, "", "safety_factor", 1.0);
  r.check(p.safety_factor >= 1.0, root["safety_factor"], "safety_factor", "expected >= 1, got " + fmt(p.safety_factor));
  if (root["load_cases"].IsDefined()) {
    p.load_cases = read_load_cases(r, root["load_cases"]);
    if (p.load_cases.empty()) r.fail(root["load_cases"], "load_cases", "expected at least one load case (or omit the key)");
  }
  if (root["pose"].IsDefined()) {
    const YAML::Node pose = root["pose"];
    r.only_keys(pose, "pose", {"x_m", "y_m", "yaw_deg"});
    SurfacePose sp;
    sp.x_m = r.required(pose, "pose", "x_m");
    sp.y_m = r.required(pose, "pose", "y_m");
    sp.yaw_rad = r.required(pose, "pose", "yaw_deg") * M_PI / 180.0;
    p.fixed_pose = sp;
  }
  try {
    validate(p);
  } catch (const std::invalid_argument& e) {
    r.fail(root, "", e.what());
  }
  return p;
}

GraspProblem parse_problem_file(const std::string& path) {
  return parse_problem_text(read_file(path), path, dir_of(path));
}

}  // namespace vacgrasp::grasp
