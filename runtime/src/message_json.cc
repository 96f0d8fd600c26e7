#include <vacgrasp/message_json.hpp>

#include <vacgrasp/messages.hpp>

#include <nlohmann/json.hpp>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace vacgrasp {
namespace {

using nlohmann::json;



json to_json(const vg::Time& t) { return {{"sec", t.sec()}, {"nanosec", t.nanosec()}}; }
json to_json(const vg::Header& h) {
  return {{"stamp", to_json(h.stamp())}, {"frame_id", h.frame_id()}, {"seq", h.seq()},
          {"source_stamp", to_json(h.source_stamp())}};
}
json to_json(const vg::Vector3& v) { return {{"x", v.x()}, {"y", v.y()}, {"z", v.z()}}; }
json to_json(const vg::Quaternion& q) { return {{"x", q.x()}, {"y", q.y()}, {"z", q.z()}, {"w", q.w()}}; }
json to_json(const vg::Pose& p) { return {{"position", to_json(p.position())}, {"orientation", to_json(p.orientation())}}; }
json to_json(const vg::Point2& p) { return {{"x", p.x()}, {"y", p.y()}}; }

template <class T>
json sequence(const std::vector<T>& v, std::size_t max_elements) {
  json a = json::array();
  const std::size_t n = max_elements == 0 ? v.size() : std::min(v.size(), max_elements);
  for (std::size_t i = 0; i < n; ++i) {
    if constexpr (std::is_floating_point_v<T>) {
      a.push_back(std::isfinite(v[i]) ? json(v[i]) : json(nullptr));  // JSON has no NaN
    } else if constexpr (std::is_arithmetic_v<T>) {
      a.push_back(static_cast<std::int64_t>(v[i]));
    } else {
      a.push_back(to_json(v[i]));
    }
  }
  if (n < v.size()) a.push_back("... " + std::to_string(v.size() - n) + " more of " + std::to_string(v.size()));
  return a;
}

const char* mass_source_name(vg::MassSource s) {
  switch (s) {
    case vg::MASS_SOLID_FILL_RATE: return "MASS_SOLID_FILL_RATE";
    case vg::MASS_HOLLOW_WALL: return "MASS_HOLLOW_WALL";
    case vg::MASS_GIVEN: return "MASS_GIVEN";
  }
  return "unknown";
}

const char* gripper_state_name(vg::GripperState s) {
  switch (s) {
    case vg::GRIPPER_IDLE: return "GRIPPER_IDLE";
    case vg::GRIPPER_EVACUATING: return "GRIPPER_EVACUATING";
    case vg::GRIPPER_HOLDING: return "GRIPPER_HOLDING";
    case vg::GRIPPER_RELEASED: return "GRIPPER_RELEASED";
    case vg::GRIPPER_FAULT: return "GRIPPER_FAULT";
  }
  return "unknown";
}

json to_json(const vg::PointCloud& m, std::size_t max_elements) {
  const auto& k = m.intrinsics();
  return {{"header", to_json(m.header())},
          {"width", m.width()},
          {"height", m.height()},
          {"is_dense", m.is_dense()},
          {"xyz", sequence(m.xyz(), max_elements)},
          {"rgb", sequence(m.rgb(), max_elements)},
          {"intrinsics", {{"fx", k.fx()}, {"fy", k.fy()}, {"cx", k.cx()}, {"cy", k.cy()}}}};
}

json to_json(const vg::EstimatedObject& o, std::size_t max_elements) {
  return {{"id", o.id()},
          {"ocs_in_ccs", to_json(o.ocs_in_ccs())},
          {"scs_in_ccs", to_json(o.scs_in_ccs())},
          {"ocs_in_rcs", to_json(o.ocs_in_rcs())},
          {"scs_in_rcs", to_json(o.scs_in_rcs())},
          {"top_surface_polygon_scs", sequence(o.top_surface_polygon_scs(), max_elements)},
          {"top_surface_points_scs", sequence(o.top_surface_points_scs(), max_elements)},
          {"dimensions_m", to_json(o.dimensions_m())},
          {"volume_m3", o.volume_m3()},
          {"mass_kg", o.mass_kg()},
          {"fill_rate", o.fill_rate()},
          {"mass_source", mass_source_name(o.mass_source())},
          {"material", o.material()},
          {"com_scs_m", to_json(o.com_scs_m())},
          {"point_count", o.point_count()},
          {"quality_flags", o.quality_flags()}};
}

json to_json(const vg::ObjectEstimate& m, std::size_t max_elements) {
  json objects = json::array();
  for (const auto& o : m.objects()) objects.push_back(to_json(o, max_elements));
  return {{"header", to_json(m.header())},
          {"table_ccs", {{"normal", to_json(m.table_ccs().normal())}, {"d", m.table_ccs().d()}}},
          {"table_found", m.table_found()},
          {"objects", objects},
          {"perception_ms", m.perception_ms()},
          {"status", m.status()}};
}

json to_json(const vg::Grasp& g) {
  json cups = json::array();
  for (const auto& c : g.cup_centers_rcs()) cups.push_back(to_json(c));
  return {{"object_id", g.object_id()},
          {"rank", g.rank()},
          {"feasible", g.feasible()},
          {"reason", g.reason()},
          {"reject_flags", g.reject_flags()},
          {"tcp_in_rcs", to_json(g.tcp_in_rcs())},
          {"pre_grasp_in_rcs", to_json(g.pre_grasp_in_rcs())},
          {"x_scs_m", g.x_scs_m()},
          {"y_scs_m", g.y_scs_m()},
          {"yaw_rad", g.yaw_rad()},
          {"cup_centers_rcs", cups},
          {"vacuum_force_min_n", g.vacuum_force_min_n()},
          {"has_vacuum_level", g.has_vacuum_level()},
          {"vacuum_level",
           {{"name", g.vacuum_level().name()},
            {"pressure_bar", g.vacuum_level().pressure_bar()},
            {"force_n", g.vacuum_level().force_n()}}},
          {"solver", g.solver()},
          {"solve_ms", g.solve_ms()}};
}

json to_json(const vg::GraspCommand& m, std::size_t) {
  json grasps = json::array();
  for (const auto& g : m.grasps()) grasps.push_back(to_json(g));
  return {{"header", to_json(m.header())}, {"grasps", grasps}, {"pick_order", m.pick_order()}};
}

json to_json(const vg::VacuumStatus& m, std::size_t) {
  return {{"header", to_json(m.header())},
          {"state", gripper_state_name(m.state())},
          {"commanded_level", m.commanded_level()},
          {"commanded_pressure_bar", m.commanded_pressure_bar()},
          {"cup_pressure_bar", {m.cup_pressure_bar()[0], m.cup_pressure_bar()[1]}},
          {"seal_ok", {m.seal_ok()[0], m.seal_ok()[1]}},
          {"part_present", m.part_present()},
          {"fault_code", m.fault_code()},
          {"fault_text", m.fault_text()}};
}

json to_json(const vg::Clock& m, std::size_t) { return {{"now", to_json(m.now())}}; }

json to_json(const vg::ComponentHealth& c) {
  return {{"id", c.id()},
          {"plugin", c.plugin()},
          {"samples_in", c.samples_in()},
          {"dropped", c.dropped()},
          {"errors", c.errors()},
          {"queue_depth", c.queue_depth()},
          {"callbacks", c.callbacks()},
          {"callback_p50_ms", c.callback_p50_ms()},
          {"callback_p99_ms", c.callback_p99_ms()},
          {"callback_max_ms", c.callback_max_ms()}};
}

json to_json(const vg::ProcessHealth& m, std::size_t) {
  json components = json::array();
  for (const auto& c : m.components()) components.push_back(to_json(c));
  return {{"header", to_json(m.header())}, {"process", m.process()}, {"host", m.host()},
          {"pid", m.pid()},                {"graph", m.graph()},     {"window_s", m.window_s()},
          {"components", components}};
}

template <class T>
json decode(const std::vector<std::uint8_t>& cdr, std::size_t max_elements) {
  T message;
  deserialize_message(cdr, message);
  return to_json(message, max_elements);
}

json decode_any(const std::string& type_name, const std::vector<std::uint8_t>& cdr, std::size_t max_elements) {
  if (type_name == "vg::PointCloud") return decode<vg::PointCloud>(cdr, max_elements);
  if (type_name == "vg::ObjectEstimate") return decode<vg::ObjectEstimate>(cdr, max_elements);
  if (type_name == "vg::GraspCommand") return decode<vg::GraspCommand>(cdr, max_elements);
  if (type_name == "vg::VacuumStatus") return decode<vg::VacuumStatus>(cdr, max_elements);
  if (type_name == "vg::Clock") return decode<vg::Clock>(cdr, max_elements);
  if (type_name == "vg::ProcessHealth") return decode<vg::ProcessHealth>(cdr, max_elements);
  throw std::invalid_argument("no decoder for type '" + type_name + "'");
}

void emit_yaml(std::ostream& out, const json& j, int indent, bool in_list_item) {
  const std::string pad(indent, ' ');
  if (j.is_object()) {
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      if (!(first && in_list_item)) out << pad;
      first = false;
      out << it.key() << ":";
      const json& v = it.value();
      if ((v.is_object() && !v.empty()) || (v.is_array() && !v.empty() && !v.front().is_primitive())) {
        out << "\n";
        emit_yaml(out, v, indent + 2, false);
      } else {
        out << " ";
        emit_yaml(out, v, 0, false);
        out << "\n";
      }
    }
  } else if (j.is_array()) {
    if (!j.empty() && !j.front().is_primitive()) {
      for (const auto& e : j) {
        out << pad << "- ";
        if (e.is_object()) emit_yaml(out, e, indent + 2, true);
        else {
          emit_yaml(out, e, 0, false);
          out << "\n";
        }
      }
    } else {
      out << "[";
      for (std::size_t i = 0; i < j.size(); ++i) out << (i ? ", " : "") << (j[i].is_string() ? "'" + j[i].get<std::string>() + "'" : j[i].dump());
      out << "]";
    }
  } else if (j.is_string()) {
    out << "'" << j.get<std::string>() << "'";
  } else if (j.is_null()) {
    out << ".nan";
  } else {
    out << j.dump();
  }
}

}  // namespace

std::string message_to_json(const std::string& type_name, const std::vector<std::uint8_t>& cdr,
                            std::size_t max_elements, int indent) {
  return decode_any(type_name, cdr, max_elements).dump(indent);
}

std::string message_to_yaml(const std::string& type_name, const std::vector<std::uint8_t>& cdr,
                            std::size_t max_elements) {
  std::ostringstream out;
  emit_yaml(out, decode_any(type_name, cdr, max_elements), 0, false);
  return out.str();
}

}  // namespace vacgrasp
