// Pick success of the closed loop (issue 10), without DDS: the same pick-cycle
// state machine (libs/cell), the same commanded gripper judging every grasp
// on the TRUE objects (libs/gripper_sim), the same perception and planner
// (libs/perception, libs/grasp_planner) as the cell_controller graph, on
// random table scenes of the synthetic camera. Each scene's objects are picked
// in turn (a placed part leaves the scene) until the table is empty, nothing
// feasible is left, or a job fails twice in a row.
//
//   pick_success_bench [--scenes N] [--seed S] [--safety-factor F] [--out FILE.md]
//   pick_success_bench --tables [--out FILE.md]   the paper's Tables II and III as outcomes
//
// Time: the cycle runs on a simulated clock; perception and planning advance it
// by their measured wall time, the gripper by its 10 ms steps; the simulated
// lift/transfer (lift_time_s) is excluded from the cycle times and stated.
#include <vacgrasp/cell/pick_cycle.hpp>
#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/grasp_planner/grasp_planner.hpp>
#include <vacgrasp/gripper_sim/commanded_gripper.hpp>
#include <vacgrasp/gripper_sim/messages.hpp>
#include <vacgrasp/perception/perception.hpp>
#include <vacgrasp/perception/to_message.hpp>
#include <vacgrasp/synthetic/synthetic_camera.hpp>

#include "synthetic_cloud.hpp"  // tests/libs/perception

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace vs = vacgrasp::synthetic;
namespace vp = vacgrasp::perception;
namespace gs = vacgrasp::gripper_sim;
namespace gp = vacgrasp::grasp_planner;
namespace vc = vacgrasp::cell;

namespace {

constexpr std::int64_t kMs = 1000000;
constexpr double kPi = 3.14159265358979323846;
const std::string kSrc = VACGRASP_SOURCE_DIR;

// ------------------------------------------------------------ the catalogue
// The parts of the benchmark cell: the paper's five objects and other boxes and
// cylinders. Perception knows them by their extents (its catalogue) and gets
// each one's nominal material; the truth's density varies +-10 % around it.
struct Part {
  const char* name;
  vs::ObjectType type;
  double a, b, c;          // box: l, w, h; lying cylinder / pipe: diameter, length, wall; standing: diameter, height
  const char* material;
  double density;
  double wall;             // hollow shell wall (boxes), 0 solid
};
const Part kParts[] = {
    {"board_box", vs::ObjectType::kBox, 0.25, 0.18, 0.10, "carton", 150, 0.004},
    {"rolling_pin", vs::ObjectType::kLyingCylinder, 0.05, 0.40, 0, "beech", 690, 0},
    {"pvc_pipe", vs::ObjectType::kHollowPipe, 0.09, 0.35, 0.0043, "pvc", 1400, 0},
    {"wood_stick", vs::ObjectType::kLyingCylinder, 0.04, 0.45, 0, "oak", 750, 0},
    {"plastic_bottle", vs::ObjectType::kStandingCylinder, 0.08, 0.25, 0, "water_filled", 1000, 0},
    {"small_box", vs::ObjectType::kBox, 0.12, 0.10, 0.06, "carton", 150, 0.004},
    {"book", vs::ObjectType::kBox, 0.22, 0.15, 0.04, "paper", 800, 0},
    {"wood_block", vs::ObjectType::kBox, 0.15, 0.08, 0.05, "pine", 500, 0},
    {"can", vs::ObjectType::kStandingCylinder, 0.066, 0.115, 0, "water_filled", 1000, 0},
    {"plastic_rod", vs::ObjectType::kLyingCylinder, 0.06, 0.25, 0, "hdpe", 950, 0},
};

Eigen::Vector3d part_extents(const Part& p) {
  switch (p.type) {
    case vs::ObjectType::kBox: return {p.a, p.b, p.c};
    case vs::ObjectType::kLyingCylinder:
    case vs::ObjectType::kHollowPipe: return {p.b, p.a, p.a};
    case vs::ObjectType::kStandingCylinder: return {p.a, p.a, p.b};
  }
  return {};
}

double footprint_radius(const Part& p) {
  const Eigen::Vector3d e = part_extents(p);
  return 0.5 * std::hypot(e.x(), e.y());
}

vs::SceneObject make_object(const Part& p, double x, double y, double yaw, double density_scale) {
  vs::SceneObject o;
  o.name = p.name;
  o.type = p.type;
  o.x_m = x;
  o.y_m = y;
  o.yaw_rad = yaw;
  o.material.name = p.material;
  o.material.density_kg_m3 = p.density * density_scale;
  o.material.wall_thickness_m = p.wall;
  switch (p.type) {
    case vs::ObjectType::kBox: o.box_size_m = {p.a, p.b, p.c}; break;
    case vs::ObjectType::kLyingCylinder: o.radius_m = p.a / 2; o.length_m = p.b; break;
    case vs::ObjectType::kHollowPipe: o.radius_m = p.a / 2; o.length_m = p.b; o.pipe_wall_m = p.c; break;
    case vs::ObjectType::kStandingCylinder: o.radius_m = p.a / 2; o.height_m = p.b; break;
  }
  return o;
}

vs::Scene base_scene(std::uint64_t seed) {
  vs::Scene s = vs::load_scene(kSrc + "/config/scenes/demo_three_objects.yaml");  // camera, table, noise
  s.name = "bench_" + std::to_string(seed);
  s.seed = seed;
  s.objects.clear();
  return s;
}

// 1-8 parts at random poses, some touching, some stacked.
vs::Scene random_scene(std::uint64_t seed, std::string* kind) {
  std::mt19937_64 rng(seed * 7919 + 17);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  vs::Scene s = base_scene(seed);
  const int n = 1 + static_cast<int>(U(rng) * 8);
  const int nparts = static_cast<int>(sizeof kParts / sizeof kParts[0]);
  struct Disk { double x, y, r; };
  std::vector<Disk> placed;
  *kind = "separate";
  const double roll = U(rng);
  for (int i = 0; i < n; ++i) {
    const Part& p = kParts[static_cast<int>(U(rng) * nparts) % nparts];
    const double scale = 0.9 + 0.2 * U(rng);
    if (i == 1 && roll < 0.15 && s.objects[0].type == vs::ObjectType::kBox) {
      // Stacked: a small box on the first box.
      vs::SceneObject top = make_object(kParts[5], s.objects[0].x_m, s.objects[0].y_m, s.objects[0].yaw_rad + 0.4, scale);
      top.base_z_m = s.objects[0].box_size_m.z();
      s.objects.push_back(top);
      *kind = "stacked";
      continue;
    }
    if (i == 1 && roll >= 0.15 && roll < 0.3 && s.objects[0].type == vs::ObjectType::kBox && p.type == vs::ObjectType::kBox) {
      // Touching: flush against the first box's side, same yaw.
      const vs::SceneObject& a = s.objects[0];
      const double d = 0.5 * (a.box_size_m.y() + p.b);
      vs::SceneObject o = make_object(p, a.x_m - d * std::sin(a.yaw_rad), a.y_m + d * std::cos(a.yaw_rad), a.yaw_rad, scale);
      s.objects.push_back(o);
      placed.push_back({o.x_m, o.y_m, footprint_radius(p)});
      *kind = "touching";
      continue;
    }
    for (int tries = 0; tries < 60; ++tries) {
      const double r = footprint_radius(p);
      const double x = -0.38 + 0.76 * U(rng), y = -0.2 + 0.45 * U(rng);
      bool free = std::abs(x) + r < 0.55 && std::abs(y) + r < 0.38;
      for (const Disk& d : placed) free = free && std::hypot(x - d.x, y - d.y) > r + d.r + 0.01;
      if (!free) continue;
      s.objects.push_back(make_object(p, x, y, kPi * (U(rng) - 0.5), scale));
      placed.push_back({x, y, r});
      break;
    }
    if (i == 0 && s.objects.empty()) --i;  // never an empty table
  }
  return s;
}

// ------------------------------------------------------------ the loop
vp::PerceptionConfig perception_config(const Eigen::Isometry3d& T_rcs_ccs) {
  std::ostringstream y;
  y << "object_estimator:\n  materials:\n";
  std::map<std::string, std::pair<double, double>> mats;
  for (const Part& p : kParts) mats[p.material] = {p.density, p.wall};
  mats["pvc"] = {1400, 0.0043};  // perception's hollow model of the pipe: the wall
  for (const auto& [name, m] : mats)
    y << "    " << name << ": {density_kg_m3: " << m.first
      << (m.second > 0 ? ", hollow: true, wall_thickness_m: " + std::to_string(m.second) : std::string()) << "}\n";
  y << "  material: carton\n  catalogue:\n";
  for (const Part& p : kParts) {
    const Eigen::Vector3d e = part_extents(p);
    y << "    - {name: " << p.name << ", dimensions_m: [" << e.x() << ", " << e.y() << ", " << e.z()
      << "], tolerance_m: 0.02, material: " << p.material << "}\n";
  }
  vp::PerceptionConfig c = vp::config_from_params(vacgrasp::Params::from_yaml_text(y.str(), "bench", "perception"));
  c.estimator.T_rcs_ccs = T_rcs_ccs.matrix();
  return c;
}

gp::PlannerConfig planner_config(double safety_factor) {
  const std::string y = "gripper_file: " + kSrc + "/config/grippers/paper_two_cup.yaml\n"
                        "pick_order: highest_first\n"
                        "safety_factor: " + std::to_string(safety_factor) + "\n"
                        "load_cases: [{tilt_x_deg: 0}, {tilt_x_deg: 0, accel_scs_mps2: [0, 0, 2.0]}]\n";
  return gp::read_config(vacgrasp::Params::from_yaml_text(y, "bench", "grasp_solver"));
}

vg::Time stamp(std::int64_t ns) {
  vg::Time t;
  t.sec(static_cast<std::int32_t>(ns / 1000000000));
  t.nanosec(static_cast<std::uint32_t>(ns % 1000000000));
  return t;
}

vg::VacuumStatus to_msg(const gs::GripperStatus& s, std::int64_t now) {
  vg::VacuumStatus m;
  m.header().stamp(stamp(now));
  gs::to_message(s, m);
  return m;
}

struct Stats {
  int scenes = 0, objects = 0, jobs_with_attempts = 0, placed_first = 0, placed_retry = 0, objects_placed = 0;
  std::map<std::string, int> attempt_fail;   // failed attempts by cause
  std::map<std::string, int> left;           // objects never picked, by why
  std::map<std::string, int> scene_kinds;
  std::vector<double> cycle_ms;
  std::vector<std::string> examples;         // one line per failure class seen first
  std::string last_level;                    // of the last placed part
  double compute_ms = 0;
};

void merge(Stats& into, const Stats& from) {
  into.scenes += from.scenes;
  into.objects += from.objects;
  into.jobs_with_attempts += from.jobs_with_attempts;
  into.placed_first += from.placed_first;
  into.placed_retry += from.placed_retry;
  into.objects_placed += from.objects_placed;
  for (const auto& [k, v] : from.attempt_fail) into.attempt_fail[k] += v;
  for (const auto& [k, v] : from.left) into.left[k] += v;
  for (const auto& [k, v] : from.scene_kinds) into.scene_kinds[k] += v;
  into.cycle_ms.insert(into.cycle_ms.end(), from.cycle_ms.begin(), from.cycle_ms.end());
  for (const auto& e : from.examples) {
    const std::string cause = e.substr(0, e.find(": "));
    bool seen = false;
    for (const auto& x : into.examples) seen = seen || x.rfind(cause + ":", 0) == 0;
    if (!seen) into.examples.push_back(e);
  }
  into.compute_ms += from.compute_ms;
}

std::string classify_attempt(const gs::GraspOutcome& o, bool merged) {
  if (merged) return "merged cluster";
  if (!o.seal.sealed) return o.seal.object < 0 ? "perception miss (no object under the cups)" : "no seal";
  if (o.hold && !o.hold->holds) return o.hold->cause == "moment" ? "drop: moment" : "drop: force";
  return "other";
}

class Loop {
 public:
  Loop(double safety_factor)
      : planner_(planner_config(safety_factor)), solver_(vacgrasp::grasp::make_solver("lp")) {
    cycle_config_.max_attempts = 3;
    cycle_config_.status_period_s = 0;
    cycle_config_.lift_acceleration_mps2 = 2.0;
    for (const auto& l : planner_.gripper.gripper.vacuum_levels) {
      vg::VacuumLevel v;
      v.name(l.name);
      v.pressure_bar(l.pressure_bar);
      v.force_n(l.force_n);
      cycle_config_.vacuum_levels.push_back(v);
    }
    pressure_.evacuation_time_constant_s = 0.05;
    pressure_.release_time_constant_s = 0.03;
    judge_.cup_radius_m = planner_.gripper.gripper.cup_radius_m;
    judge_.cup_distance_m = planner_.gripper.gripper.cup_distance_m;
  }

  // Picks the scene's objects in turn, adding to `st`.
  void run_scene(const vs::Scene& scene, const std::string& kind, Stats& st) {
    const Eigen::Isometry3d T_rcs_ccs = scene.camera.T_world_camera;  // the robot frame is the world's
    const vp::PerceptionConfig pc = perception_config(T_rcs_ccs);
    gs::CommandedGripper gripper(pressure_, judge_, planner_.gripper.gripper.vacuum_levels,
                                 gs::world_from_scene(scene, T_rcs_ccs, planner_.gripper.gripper.friction));
    vc::PickCycle cycle(cycle_config_);
    ++st.scenes;
    ++st.scene_kinds[kind];
    st.objects += static_cast<int>(scene.objects.size());
    std::int64_t now = 1000000 * kMs;
    int failed_in_a_row = 0, last_code = 0;
    const int max_jobs = static_cast<int>(scene.objects.size()) + 3;
    for (int job = 0; job < max_jobs; ++job) {
      vs::Scene visible = scene;
      visible.objects.clear();
      for (std::size_t i = 0; i < scene.objects.size(); ++i)
        if (!gripper.world()[i].removed) visible.objects.push_back(scene.objects[i]);
      if (visible.objects.empty()) break;
      vg::CellTrigger trigger;
      trigger.request_id(static_cast<std::uint32_t>(job + 1));
      const std::int64_t t0 = now;
      cycle.on_trigger(trigger, now);
      now += kMs;
      const vs::Frame frame = vs::render(visible, scene.seed, static_cast<std::uint64_t>(job));
      const auto c0 = std::chrono::steady_clock::now();
      const vp::SceneEstimate est = vp::perceive(vg_test::view_of(frame), pc);
      vg::ObjectEstimate msg;
      vp::to_message(est, msg);
      msg.header().source_stamp(stamp(now));
      vg::GraspCommand grasps = gp::plan_grasps(msg, planner_, *solver_);
      grasps.header().source_stamp(stamp(now));
      const double compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
      st.compute_ms += compute_ms;
      cycle.on_frame(now, now);
      now += static_cast<std::int64_t>(compute_ms * kMs);
      vc::Actions a = cycle.on_estimate(msg, now);
      a.append(cycle.on_grasps(grasps, now));
      std::uint32_t attempts_seen = 0;
      while (true) {
        for (const auto& g : a.gripper) {
          const gs::GripperAction ga = gs::from_message(g);
          // An attempt ends at its RELEASE after a failure: classify it before the gripper forgets.
          if (ga.kind == gs::GripperAction::kRelease) record_failed_attempt(a, msg, gripper, st, g);
          gripper.command(ga);
        }
        for (const auto& s : a.status)
          if (s.state() == vg::CELL_GRASPING) attempts_seen = s.attempt();
        if (!cycle.busy()) break;
        now += 10 * kMs;
        gripper.step(0.01);
        a = cycle.on_gripper(to_msg(gripper.status(), now), now);
        a.append(cycle.tick(now));
      }
      gripper.take_placed();
      const vg::CellStatus& end = cycle.status();
      last_code = end.code();
      const auto attempts = cycle.take_attempts();
      if (end.state() == vg::CELL_DONE) {
        if (!attempts.empty()) st.last_level = attempts.back().level_name;
        ++st.objects_placed;
        ++st.jobs_with_attempts;
        (end.attempt() == 1 ? st.placed_first : st.placed_retry)++;
        st.cycle_ms.push_back((now - t0) / 1e6 - cycle_config_.lift_time_s * 1000.0);
        failed_in_a_row = 0;
        continue;
      }
      if (attempts_seen > 0) ++st.jobs_with_attempts;
      if (end.code() == vg::CELL_CODE_NO_OBJECT || end.code() == vg::CELL_CODE_NO_FEASIBLE_GRASP ||
          end.code() == vg::CELL_CODE_NO_TABLE)
        break;
      if (++failed_in_a_row >= 2) break;
    }
    int left = 0;
    for (const auto& o : gripper.world()) left += o.removed ? 0 : 1;
    if (left > 0) {
      const std::string why = last_code == vg::CELL_CODE_NO_FEASIBLE_GRASP ? "planner: no feasible grasp"
                              : last_code == vg::CELL_CODE_NO_OBJECT       ? "perception miss (not seen)"
                                                                           : "attempts failed twice";
      st.left[why] += left;
      note(st, "left: " + why, scene.name + ": " + cycle.status().text());
    }
  }

 private:
  void record_failed_attempt(const vc::Actions& a, const vg::ObjectEstimate& msg, const gs::CommandedGripper& g, Stats& st,
                             const vg::GripperCommand& release) {
    bool failed = false;
    for (const auto& s : a.status) failed = failed || s.state() == vg::CELL_ATTEMPT_FAILED ||
                                            (s.state() == vg::CELL_FAILED && s.attempt() > 0);
    if (!failed || release.attempt() == 0) return;
    bool merged = false;
    for (const auto& o : msg.objects())
      if (o.id() == release.object_id()) merged = (o.quality_flags() & vg::QUALITY_MERGED_SUSPECTED) != 0;
    const std::string cause = classify_attempt(g.last_outcome(), merged && !g.last_outcome().seal.sealed);
    ++st.attempt_fail[cause];
    std::string detail = g.last_outcome().seal.reason;
    if (g.last_outcome().hold && !g.last_outcome().hold->holds) detail = g.last_outcome().hold->reason;
    note(st, cause, detail);
  }

  void note(Stats& st, const std::string& cause, const std::string& detail) {
    for (const auto& e : st.examples)
      if (e.rfind(cause + ":", 0) == 0) return;
    st.examples.push_back(cause + ": " + detail);
  }

  gp::PlannerConfig planner_;
  std::unique_ptr<vacgrasp::grasp::GraspSolver> solver_;
  vc::CycleConfig cycle_config_;
  gs::GripperParameters pressure_;
  gs::JudgeParameters judge_;
};

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5))];
}

std::string pct(int a, int b) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f %% (%d/%d)", b ? 100.0 * a / b : 0.0, a, b);
  return buf;
}

std::string success_table(const Stats& st, double sf, int n, std::uint64_t seed) {
  std::ostringstream o;
  o << "| safety factor " << sf << ", " << n << " scenes (seed " << seed << ") | value |\n|---|---|\n";
  o << "| scenes (separate / touching / stacked) | " << st.scenes << " ("
    << (st.scene_kinds.count("separate") ? st.scene_kinds.at("separate") : 0) << " / "
    << (st.scene_kinds.count("touching") ? st.scene_kinds.at("touching") : 0) << " / "
    << (st.scene_kinds.count("stacked") ? st.scene_kinds.at("stacked") : 0) << ") |\n";
  o << "| objects on the tables | " << st.objects << " |\n";
  o << "| objects placed | " << pct(st.objects_placed, st.objects) << " |\n";
  o << "| jobs with an attempt: placed at the first attempt | " << pct(st.placed_first, st.jobs_with_attempts) << " |\n";
  o << "| jobs with an attempt: placed within 3 attempts | " << pct(st.placed_first + st.placed_retry, st.jobs_with_attempts)
    << " |\n";
  for (const auto& [cause, k] : st.attempt_fail) o << "| failed attempts: " << cause << " | " << k << " |\n";
  for (const auto& [why, k] : st.left) o << "| objects left on the table: " << why << " | " << k << " |\n";
  char buf[160];
  std::snprintf(buf, sizeof buf, "| cycle time trigger -> released, median / p99 (lift excluded) | %.0f / %.0f ms |\n",
                percentile(st.cycle_ms, 0.5), percentile(st.cycle_ms, 0.99));
  o << buf;
  return o.str();
}

// ------------------------------------------------------------ Tables II / III
std::string tables() {
  std::ostringstream o;
  gs::JudgeParameters j;  // ring lip, the paper's cups
  const auto levels = std::vector<std::pair<std::string, double>>{{"I", 4.0}, {"II", 8.0}, {"III", 11.0}};
  // Masses assumed (the paper gives none): see docs/benchmarks.md.
  struct Obj { const char* name; double mass; double com_z; const char* paper[3]; };
  const Obj objs[] = {{"board box", 0.60, -0.05, {"OK", "OK", "OK"}},
                      {"rolling pin", 0.544, -0.025, {"OK", "OK", "OK"}},
                      {"PVC pipe", 1.20, -0.045, {"Fail", "OK", "OK"}},
                      {"plastic bottle", 2.05, -0.16, {"Fail", "Fail", "OK"}},
                      {"wood stick", 1.80, -0.025, {"Fail", "Fail", "OK"}}};
  o << "Table II (gripper at the SCS, static hold judged on the true object; ours | paper):\n\n";
  o << "| level | force per cup | pressure |";
  for (const Obj& b : objs) o << " " << b.name << " (" << b.mass << " kg) | paper |";
  o << "\n|---|---|---|";
  for (std::size_t i = 0; i < std::size(objs); ++i) o << "---|---|";
  o << "\n";
  const double bars[] = {0.6, 0.8, 1.4};
  for (int l = 0; l < 3; ++l) {
    o << "| " << levels[l].first << " | " << levels[l].second << " N | " << bars[l] << " bar |";
    for (const Obj& b : objs) {
      gs::TrueObject t;
      t.name = b.name;
      t.polygon_scs = {{-0.1, -0.03}, {0.1, -0.03}, {0.1, 0.03}, {-0.1, 0.03}};
      t.mass_kg = b.mass;
      t.com_scs_m = {0, 0, b.com_z};
      const auto h = gs::judge_hold(t, {0, 0, 0}, levels[l].second, 0.0, 0.0, j);
      o << " " << (h.holds ? "OK" : "Fail") << " | " << b.paper[l] << " |";
    }
    o << "\n";
  }
  o << "\nTable III (rolling pin, 0.544 kg, COM 25 mm below the top line; ours | paper):\n\n";
  o << "Each cell: ring lip (the simulator's default) / point contacts (the paper's model) / the paper.\n\n";
  o << "| position | beta | 0.6 bar | 0.8 bar | 1.4 bar | F_v,min per cup ring / point |\n|---|---|---|---|---|---|\n";
  struct Row { double x; double beta_deg; const char* paper[3]; };
  const Row rows[] = {{0.0, 0, {"OK", "OK", "OK"}}, {0.04, 0, {"Fail", "Fail", "OK"}}, {0.0, 30, {"Fail", "Fail", "OK"}}};
  for (const Row& r : rows) {
    gs::TrueObject pin;
    pin.name = "rolling pin";
    pin.top = gs::TrueObject::Top::kCylinder;
    pin.length_m = 0.40;
    pin.radius_m = 0.025;
    pin.mass_kg = 0.544;
    pin.com_scs_m = {0, 0, -0.025};
    char head[64];
    std::snprintf(head, sizeof head, "| %.1f cm | %.0f deg |", r.x * 100, r.beta_deg);
    o << head;
    gs::JudgeParameters point = j;
    point.contact_model = vacgrasp::grasp::ContactModel::point;
    double need_ring = 0, need_point = 0;
    bool point_feasible = true;
    for (int l = 0; l < 3; ++l) {
      const auto h = gs::judge_hold(pin, {r.x, 0, 0}, levels[l].second, 0.0, r.beta_deg * kPi / 180, j);
      const auto hp = gs::judge_hold(pin, {r.x, 0, 0}, levels[l].second, 0.0, r.beta_deg * kPi / 180, point);
      need_ring = h.required_force_n;
      need_point = hp.required_force_n;
      point_feasible = hp.cause != "moment";
      o << " " << (h.holds ? "OK" : "Fail") << " / " << (hp.holds ? "OK" : "Fail") << " / " << r.paper[l] << " |";
    }
    char tail[96];
    if (point_feasible)
      std::snprintf(tail, sizeof tail, " %.2f / %.2f N |\n", need_ring, need_point);
    else
      std::snprintf(tail, sizeof tail, " %.2f N / none (a tilt about the cup line) |\n", need_ring);
    o << tail;
  }
  // Our planner on the paper's hollow objects, closed loop on the truth.
  o << "\nOur planner on the hollow objects (perception with the hollow materials, one pick each, judged on the truth):\n\n";
  o << "| scene | true mass | planned level | outcome |\n|---|---|---|---|\n";
  for (const char* sc : {"board_box_0deg", "board_box_45deg", "pvc_pipe_0deg", "pvc_pipe_45deg"}) {
    vs::Scene scene = vs::load_scene(kSrc + "/config/scenes/" + std::string(sc) + ".yaml");
    Loop loop(1.2);
    Stats st;
    loop.run_scene(scene, "separate", st);
    const auto truth = vs::compute_truth(scene);
    char line[256];
    std::snprintf(line, sizeof line, "| %s | %.3f kg | %s | %s |\n", sc, truth.objects[0].mass_kg, st.last_level.c_str(),
                  st.objects_placed == 1 ? (st.placed_first ? "held, placed at the first attempt" : "placed after a retry")
                                         : "not placed");
    o << line;
  }
  return o.str();
}

}  // namespace

int main(int argc, char** argv) {
  int scenes = 500;
  std::uint64_t seed = 1;
  double sf = 1.2;
  std::string out;
  bool do_tables = false;
  int threads = 1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenes") scenes = std::stoi(next());
    else if (a == "--seed") seed = std::stoull(next());
    else if (a == "--safety-factor") sf = std::stod(next());
    else if (a == "--out") out = next();
    else if (a == "--tables") do_tables = true;
    else if (a == "--threads") threads = std::max(1, std::stoi(next()));
    else {
      std::fprintf(stderr, "usage: %s [--scenes N] [--seed S] [--safety-factor F] [--threads T] [--out FILE.md] | --tables\n",
                   argv[0]);
      return 2;
    }
  }
  std::string text;
  if (do_tables) {
    text = tables();
  } else {
    // Scene k goes to worker k % threads; each worker has its own loop (planner, solver).
    std::vector<Stats> per(static_cast<std::size_t>(threads));
    std::vector<std::thread> workers;
    for (int w = 0; w < threads; ++w) {
      workers.emplace_back([&, w] {
        Loop loop(sf);
        for (int k = w; k < scenes; k += threads) {
          std::string kind;
          const vs::Scene scene = random_scene(seed + static_cast<std::uint64_t>(k), &kind);
          loop.run_scene(scene, kind, per[static_cast<std::size_t>(w)]);
        }
        std::fprintf(stderr, "worker %d: %d scenes done\n", w, per[static_cast<std::size_t>(w)].scenes);
      });
    }
    for (auto& t : workers) t.join();
    Stats st;
    for (const Stats& s : per) merge(st, s);
    text = success_table(st, sf, scenes, seed) + "\nFirst example of each failure class:\n\n";
    for (const auto& e : st.examples) text += "- " + e + "\n";
    char buf[128];
    std::snprintf(buf, sizeof buf, "\nperception + planning: %.0f ms per job on average (wall time)\n",
                  st.jobs_with_attempts ? st.compute_ms / std::max(1, st.jobs_with_attempts) : 0.0);
    text += buf;
  }
  std::fputs(text.c_str(), stdout);
  if (!out.empty()) std::ofstream(out) << text;
  return 0;
}
