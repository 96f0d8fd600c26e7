#include <vacgrasp/grasp/problem_file.hpp>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include <vacgrasp/config_file.hpp>
#include <vacgrasp/params.hpp>

#include <vacgrasp/grasp/geometry.hpp>

#include "format.hpp"

namespace vacgrasp::grasp {

namespace {

// Input values are shown as given (1e-300 is not "0"), unlike fmt's rounding
// for the reasons of a solution.
std::string given(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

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

  // A number within [lo, hi] (or (lo, hi] when lo_exclusive), located at the value.
  double ranged(const YAML::Node& node, const std::string& field, double lo, double hi, bool lo_exclusive = false) const {
    const double v = number(node, field);
    if (lo_exclusive ? !(v > lo) : !(v >= lo))
      fail(node, field, std::string("expected ") + (lo_exclusive ? "> " : ">= ") + given(lo) + ", got " + given(v));
    if (!(v <= hi)) fail(node, field, "expected <= " + given(hi) + " (a plausible value), got " + given(v));
    return v;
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

  // `max_abs` bounds each coordinate (located at it).
  Vec3 vec3(const YAML::Node& node, const std::string& field, double max_abs = kMaxLengthM) const {
    const auto v = numbers(node, field, 3);
    for (int i = 0; i < 3; ++i) ranged(node[i], field + "[" + std::to_string(i) + "]", -max_abs, max_abs);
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
  YAML::Node root;
  try {
    root = YAML::Load(text);
    check_unique_keys(root, source);
  } catch (const YAML::ParserException& e) {
    std::ostringstream s;
    s << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": YAML syntax error: " << e.msg;
    throw ProblemFileError(s.str());
  } catch (const ConfigError& e) {
    throw ProblemFileError(e.what());
  }
  return root;
}

// Bounded, regular files only (a gripper_file of /dev/zero is refused).
std::string read_file(const std::string& path) {
  try {
    return read_config_file(path);
  } catch (const ConfigError& e) {
    throw ProblemFileError(e.what());
  }
}

GripperConfig read_gripper(const Reader& r, const YAML::Node& node, const std::string& where) {
  r.only_keys(node, where,
              {"cup_radius_m", "cup_distance_m", "friction", "min_contact_force_n", "contact_model", "vacuum_levels",
               "stand_off_m", "description"});
  GripperConfig cfg;
  Gripper& g = cfg.gripper;
  auto field = [&](const std::string& k) { return Reader::join(where, k); };
  r.required(node, where, "cup_radius_m");
  g.cup_radius_m = r.ranged(node["cup_radius_m"], field("cup_radius_m"), 0.0, kMaxLengthM, true);
  r.required(node, where, "cup_distance_m");
  g.cup_distance_m = r.ranged(node["cup_distance_m"], field("cup_distance_m"), 0.0, kMaxLengthM, true);
  r.check(g.cup_distance_m >= 2 * g.cup_radius_m, node["cup_distance_m"], field("cup_distance_m"),
          "expected >= 2 * cup_radius_m = " + given(2 * g.cup_radius_m) + " (the cups would overlap), got " +
              given(g.cup_distance_m));
  r.required(node, where, "friction");
  g.friction = r.ranged(node["friction"], field("friction"), 0.0, kMaxFriction);
  if (node["min_contact_force_n"].IsDefined())
    g.min_contact_force_n = r.ranged(node["min_contact_force_n"], field("min_contact_force_n"), 0.0, kMaxForceN);
  if (node["contact_model"].IsDefined()) {
    const YAML::Node m = node["contact_model"];
    const std::string model = m.IsScalar() ? m.Scalar() : "";
    if (model == "point") g.contact_model = ContactModel::point;
    else if (model == "ring") g.contact_model = ContactModel::ring;
    else r.fail(m, field("contact_model"), "expected point or ring, got '" + model + "'");
  }
  if (node["stand_off_m"].IsDefined())
    cfg.stand_off_m = r.ranged(node["stand_off_m"], field("stand_off_m"), 0.0, kMaxLengthM);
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
    for (std::size_t j = 0; j < g.vacuum_levels.size(); ++j)
      if (g.vacuum_levels[j].name == v.name)
        r.fail(l["name"], lw + ".name", "'" + v.name + "' is already the name of " + field("vacuum_levels") + "[" +
                                            std::to_string(j) + "] (names must be unique)");
    r.required(l, lw, "pressure_bar");
    v.pressure_bar = r.ranged(l["pressure_bar"], lw + ".pressure_bar", 0.0, kMaxPressureBar);
    r.required(l, lw, "force_n");
    v.force_n = r.ranged(l["force_n"], lw + ".force_n", 0.0, kMaxForceN, true);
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
    const Vec3 accel = c["accel_scs_mps2"].IsDefined() ? r.vec3(c["accel_scs_mps2"], where + ".accel_scs_mps2", kMaxAccelMps2) : Vec3{};
    LoadCase lc;
    if (tilt) {
      lc = LoadCase::tilt_x(r.ranged(c["tilt_x_deg"], where + ".tilt_x_deg", -360.0, 360.0), accel);
    } else if (grav) {
      lc = LoadCase::gravity(r.vec3(c["gravity_scs_mps2"], where + ".gravity_scs_mps2", kMaxAccelMps2), accel);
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
  r.required(obj, "object", "mass_kg");
  p.mass_kg = r.ranged(obj["mass_kg"], "object.mass_kg", 0.0, kMaxMassKg, true);
  if (!obj["com_scs_m"].IsDefined()) r.fail(obj, "object.com_scs_m", "missing (required)");
  p.com_scs_m = r.vec3(obj["com_scs_m"], "object.com_scs_m");
  if (p.com_scs_m.z > 0)
    r.fail(obj["com_scs_m"][2], "object.com_scs_m[2]",
           "expected <= 0 (the centre of mass lies at or below the top surface, SCS z up), got " + given(p.com_scs_m.z));
  const YAML::Node poly = obj["surface_polygon_m"];
  if (!poly.IsDefined()) r.fail(obj, "object.surface_polygon_m", "missing (required)");
  if (!poly.IsSequence()) r.fail(poly, "object.surface_polygon_m", "expected a list of [x, y] points");
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto v = r.numbers(poly[i], "object.surface_polygon_m[" + std::to_string(i) + "]", 2);
    for (int k = 0; k < 2; ++k)
      r.ranged(poly[i][k], "object.surface_polygon_m[" + std::to_string(i) + "][" + std::to_string(k) + "]",
               -kMaxLengthM, kMaxLengthM);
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

  if (root["safety_factor"].IsDefined())
    p.safety_factor = r.ranged(root["safety_factor"], "safety_factor", 1.0, kMaxSafetyFactor);
  if (root["load_cases"].IsDefined()) {
    p.load_cases = read_load_cases(r, root["load_cases"]);
    if (p.load_cases.empty()) r.fail(root["load_cases"], "load_cases", "expected at least one load case (or omit the key)");
  }
  if (root["pose"].IsDefined()) {
    const YAML::Node pose = root["pose"];
    r.only_keys(pose, "pose", {"x_m", "y_m", "yaw_deg"});
    SurfacePose sp;
    for (const char* k : {"x_m", "y_m", "yaw_deg"}) r.required(pose, "pose", k);
    sp.x_m = r.ranged(pose["x_m"], "pose.x_m", -kMaxLengthM, kMaxLengthM);
    sp.y_m = r.ranged(pose["y_m"], "pose.y_m", -kMaxLengthM, kMaxLengthM);
    sp.yaw_rad = r.ranged(pose["yaw_deg"], "pose.yaw_deg", -360.0, 360.0) * M_PI / 180.0;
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
