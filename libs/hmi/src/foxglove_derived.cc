#include <vacgrasp/hmi/foxglove_derived.hpp>

#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include <vacgrasp/hmi/foxglove_protocol.hpp>
#include <vacgrasp/hmi/geometry.hpp>

namespace vacgrasp {
namespace foxglove {

using nlohmann::json;
using hmi::Quat;
using hmi::Transform;
using hmi::Vec3;

namespace {

json time_json(const vg::Time& t) { return {{"sec", t.sec() < 0 ? 0 : t.sec()}, {"nsec", t.nanosec()}}; }
json vec_json(const Vec3& v) { return {{"x", v.x}, {"y", v.y}, {"z", v.z}}; }
json quat_json(const Quat& q) { return {{"x", q.x}, {"y", q.y}, {"z", q.z}, {"w", q.w}}; }
json pose_json(const Transform& T) { return {{"position", vec_json(T.t)}, {"orientation", quat_json(T.q)}}; }
json colour(double r, double g, double b, double a) { return {{"r", r}, {"g", g}, {"b", b}, {"a", a}}; }

json entity(const vg::Time& stamp, const std::string& frame, const std::string& id) {
  return {{"timestamp", time_json(stamp)}, {"frame_id", frame},        {"id", id},
          {"lifetime", {{"sec", 0}, {"nsec", 0}}}, {"frame_locked", false}, {"metadata", json::array()},
          {"arrows", json::array()},  {"cubes", json::array()},     {"spheres", json::array()},
          {"cylinders", json::array()}, {"lines", json::array()},   {"triangles", json::array()},
          {"texts", json::array()},   {"models", json::array()}};
}

}  // namespace

std::string point_cloud_json(const vg::PointCloud& cloud, std::uint32_t stride) {
  stride = stride == 0 ? 1 : stride;
  const std::uint32_t w = cloud.width(), h = cloud.height();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const bool coloured = cloud.rgb().size() == 3 * n;
  const std::size_t point_bytes = coloured ? 16 : 12;
  std::vector<std::uint8_t> data;
  data.reserve(point_bytes * (n / (static_cast<std::size_t>(stride) * stride) + w + 1));
  const auto& xyz = cloud.xyz();
  if (xyz.size() >= 3 * n) {
    // An unorganized cloud (height 1) is thinned along its one row.
    for (std::uint32_t r = 0; r < h; r += (h > 1 ? stride : 1)) {
      for (std::uint32_t c = 0; c < w; c += stride) {
        const std::size_t i = static_cast<std::size_t>(r) * w + c;
        const float* p = &xyz[3 * i];
        if (!std::isfinite(p[0]) || !std::isfinite(p[1]) || !std::isfinite(p[2])) continue;
        const std::size_t at = data.size();
        data.resize(at + point_bytes);
        std::memcpy(&data[at], p, 12);  // little-endian float32 x y z, as the schema wants
        if (coloured) {
          data[at + 12] = cloud.rgb()[3 * i];
          data[at + 13] = cloud.rgb()[3 * i + 1];
          data[at + 14] = cloud.rgb()[3 * i + 2];
          data[at + 15] = 255;
        }
      }
    }
  }
  json fields = json::array({{{"name", "x"}, {"offset", 0}, {"type", 7}},
                             {{"name", "y"}, {"offset", 4}, {"type", 7}},
                             {{"name", "z"}, {"offset", 8}, {"type", 7}}});
  if (coloured) {
    const char* names[] = {"red", "green", "blue", "alpha"};
    for (int k = 0; k < 4; ++k) fields.push_back({{"name", names[k]}, {"offset", 12 + k}, {"type", 1}});
  }
  std::string text = json{{"timestamp", time_json(cloud.header().stamp())},
                          {"frame_id", cloud.header().frame_id().empty() ? "ccs" : cloud.header().frame_id()},
                          {"pose", pose_json(Transform{})},
                          {"point_stride", point_bytes},
                          {"fields", fields}}
                         .dump();
  // The base64 text needs no escaping: appended as is, not through the JSON
  // writer, which would copy and scan its megabyte character by character.
  text.pop_back();  // the closing brace
  text += ",\"data\":\"";
  text += base64(data.data(), data.size());
  text += "\"}";
  return text;
}

std::string scene_update_json(const vg::ObjectEstimate& objects, const vg::GraspCommand* grasps, double cup_radius_m) {
  const vg::Time& stamp = objects.header().stamp();
  json entities = json::array();
  for (const auto& o : objects.objects()) {
    json e = entity(stamp, "ccs", "object_" + std::to_string(o.id()));
    const bool unsure = o.quality_flags() != 0;
    const auto& d = o.dimensions_m();
    e["cubes"].push_back({{"pose", pose_json(hmi::to_transform(o.ocs_in_ccs()))},
                          {"size", {{"x", d.x()}, {"y", d.y()}, {"z", d.z()}}},
                          {"color", unsure ? colour(1.0, 0.6, 0.1, 0.45) : colour(0.2, 0.6, 1.0, 0.45)}});
    Transform label = hmi::to_transform(o.scs_in_ccs());
    e["texts"].push_back({{"pose", pose_json(label)},
                          {"billboard", true},
                          {"font_size", 14},
                          {"scale_invariant", true},
                          {"color", colour(1, 1, 1, 1)},
                          {"text", "#" + std::to_string(o.id()) + " " + o.material() + (unsure ? " (unsure)" : "")}});
    e["metadata"].push_back({{"key", "mass_kg"}, {"value", std::to_string(o.mass_kg())}});
    e["metadata"].push_back({{"key", "quality_flags"}, {"value", std::to_string(o.quality_flags())}});
    entities.push_back(e);
  }
  if (grasps) {
    for (const auto& g : grasps->grasps()) {
      if (!g.feasible()) continue;
      json e = entity(stamp, "rcs", "grasp_" + std::to_string(g.object_id()));
      // Both cups share the tool's orientation: its z axis goes into the surface,
      // along the cylinder's axis.
      const Quat q = hmi::to_transform(g.tcp_in_rcs()).q;
      for (const auto& c : g.cup_centers_rcs()) {
        e["cylinders"].push_back({{"pose", pose_json(Transform{q, hmi::to_vec(c)})},
                                  {"size", {{"x", 2 * cup_radius_m}, {"y", 2 * cup_radius_m}, {"z", 0.01}}},
                                  {"bottom_scale", 1},
                                  {"top_scale", 1},
                                  {"color", g.rank() == 0 ? colour(0.1, 0.9, 0.3, 0.9) : colour(0.9, 0.9, 0.2, 0.7)}});
      }
      e["metadata"].push_back({{"key", "rank"}, {"value", std::to_string(g.rank())}});
      e["metadata"].push_back({{"key", "vacuum_force_min_n"}, {"value", std::to_string(g.vacuum_force_min_n())}});
      entities.push_back(e);
    }
  }
  // Each update replaces the whole scene: objects of the previous frame go.
  json deletions = json::array({{{"timestamp", time_json(stamp)}, {"type", 1}, {"id", ""}}});
  return json{{"deletions", deletions}, {"entities", entities}}.dump();
}

std::string frame_transforms_json(const vg::ObjectEstimate& objects) {
  if (objects.objects().empty()) return {};
  // T_rcs_ccs = T_rcs_ocs * T_ccs_ocs^-1: where the camera is in the robot frame.
  const Transform rcs_ccs = hmi::inverse(hmi::ccs_from_rcs(objects.objects().front()));
  json t = {{"timestamp", time_json(objects.header().stamp())},
            {"parent_frame_id", "rcs"},
            {"child_frame_id", "ccs"},
            {"translation", vec_json(rcs_ccs.t)},
            {"rotation", quat_json(rcs_ccs.q)}};
  return json{{"transforms", json::array({t})}}.dump();
}

}  // namespace foxglove
}  // namespace vacgrasp
