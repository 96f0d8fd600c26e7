// The grasp planner on what perception really publishes: renders the e2e
// scenes (config/scenes/e2e_*.yaml, the synthetic Kinect-class camera), runs
// perception with the e2e bench's parameters, and plans each frame's
// ObjectEstimate with the seal check on the measured top-surface points, as
// grasp_solver_* does in a graph. Prints markdown: wall time of one plan() per
// frame and the planner's CPU per object (this thread's and the pool's CPU,
// from clock_gettime), median over frames x repetitions.
//
// Usage: vacgrasp_planner_scene_bench [--scenes 1,5,20] [--frames 3] [--reps 5]
//          [--solvers ipopt,lp] [--workers 1] [--dump DIR]
//   --dump DIR  writes DIR/<scene>_<solver>.txt: every grasp of every frame
//               (poses and forces with 17 digits, reasons): the before/after
//               comparison of a planner change (diff the files).
//   --plan-only  renders and perceives once, then only plans (for callgrind:
//               valgrind --tool=callgrind --toggle-collect='*plan_grasps*' ...)
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>
#include <vacgrasp/runtime/allocator.hpp>

#include "vacgrasp/perception/perception.hpp"
#include "vacgrasp/perception/to_message.hpp"
#include "vacgrasp/synthetic/synthetic_camera.hpp"

#include "synthetic_cloud.hpp"  // tests/libs/perception

using namespace vacgrasp;

namespace {

double process_cpu_ms() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

std::vector<std::string> split(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string scene_path(const std::string& objects) {
  return std::string(VACGRASP_SOURCE_DIR) + "/config/scenes/e2e_" + objects + (objects == "1" ? "_object" : "_objects") +
         ".yaml";
}

// The estimate perception publishes for frame `index` of the scene.
vg::ObjectEstimate perceive_frame(const synthetic::Scene& scene, const perception::PerceptionConfig& config,
                                  std::uint64_t index) {
  const synthetic::Frame frame = synthetic::render(scene, scene.seed, index);
  const perception::SceneEstimate estimate = perception::perceive(vg_test::view_of(frame), config);
  vg::ObjectEstimate out;
  perception::to_message(estimate, out);
  out.header().source_stamp().sec(static_cast<std::int32_t>(index));
  return out;
}

void dump(std::ostream& out, std::size_t frame, const vg::GraspCommand& cmd, const std::vector<std::string>& notes) {
  char line[512];
  for (const vg::Grasp& g : cmd.grasps()) {
    std::snprintf(line, sizeof line, "frame %zu rank %u object %u feasible %d flags %u x %.17g y %.17g yaw %.17g F %.17g level %s\n",
                  frame, g.rank(), g.object_id(), g.feasible() ? 1 : 0, g.reject_flags(), g.x_scs_m(), g.y_scs_m(),
                  g.yaw_rad(), g.vacuum_force_min_n(), g.vacuum_level().name().c_str());
    out << line << "  reason: " << g.reason() << "\n";
    const auto& t = g.tcp_in_rcs();
    std::snprintf(line, sizeof line, "  tcp %.17g %.17g %.17g  q %.17g %.17g %.17g %.17g\n", t.position().x(),
                  t.position().y(), t.position().z(), t.orientation().x(), t.orientation().y(), t.orientation().z(),
                  t.orientation().w());
    out << line;
  }
  for (const std::string& n : notes) out << "  note: " << n << "\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> scenes{"1", "5", "20"}, solvers{"ipopt", "lp"};
  int frames = 3, reps = 5, workers = 1;
  std::string dump_dir;
  bool plan_only = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s: expected a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--scenes") scenes = split(value());
    else if (a == "--solvers") solvers = split(value());
    else if (a == "--frames") frames = std::max(1, std::atoi(value().c_str()));
    else if (a == "--reps") reps = std::max(1, std::atoi(value().c_str()));
    else if (a == "--workers") workers = std::max(1, std::atoi(value().c_str()));
    else if (a == "--dump") dump_dir = value();
    else if (a == "--plan-only") plan_only = true;
    else {
      std::fprintf(stderr, "unknown argument %s (see the header of bench/grasp/planner_scene_bench.cc)\n", a.c_str());
      return 2;
    }
  }
  tune_allocator_for_large_samples();  // as in the vacgrasp runtime
  const std::string src = VACGRASP_SOURCE_DIR;
  // The e2e bench's parameters (bench/e2e/e2e_bench.cc, graph_text).
  const perception::PerceptionConfig pconfig = perception::config_from_params(Params::from_yaml_text(
      "object_estimator: {cell_file: " + src + "/config/cells/default.yaml, materials_file: " + src +
          "/config/materials.yaml}\n",
      "bench", "component 'perception'"));
  const grasp_planner::PlannerConfig config = grasp_planner::read_config(Params::from_yaml_text(
      "gripper_file: " + src + "/config/grippers/paper_two_cup.yaml\npick_order: highest_first\n", "bench",
      "component 'grasp_solver'"));
  if (!plan_only) {
    std::printf("| scene | solver | workers | objects planned (feasible) | plan() wall median / p90 | CPU per object median |\n");
    std::printf("|---|---|---|---|---|---|\n");
  }
  for (const std::string& objects : scenes) {
    const synthetic::Scene scene = synthetic::load_scene(scene_path(objects));
    std::vector<vg::ObjectEstimate> estimates;
    for (int f = 0; f < frames; ++f) estimates.push_back(perceive_frame(scene, pconfig, static_cast<std::uint64_t>(f)));
    for (const std::string& solver : solvers) {
      grasp_planner::ParallelPlanner planner(solver, workers);
      std::ofstream out;
      if (!dump_dir.empty()) out.open(dump_dir + "/e2e_" + objects + "_" + solver + ".txt");
      std::vector<double> wall, cpu_per_object;
      std::size_t planned = 0, feasible = 0;
      for (std::size_t f = 0; f < estimates.size(); ++f) {
        for (int r = 0; r < (plan_only ? 1 : reps); ++r) {
          std::vector<std::string> notes;
          const double c0 = process_cpu_ms();
          const auto t0 = std::chrono::steady_clock::now();
          const vg::GraspCommand cmd = planner.plan(estimates[f], config, &notes);
          wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
          cpu_per_object.push_back((process_cpu_ms() - c0) / std::max<std::size_t>(1, cmd.grasps().size()));
          if (r == 0) {
            planned += cmd.grasps().size();
            for (const vg::Grasp& g : cmd.grasps()) feasible += g.feasible() ? 1 : 0;
            if (out.is_open()) dump(out, f, cmd, notes);
          }
        }
      }
      if (plan_only) continue;
      std::sort(wall.begin(), wall.end());
      std::sort(cpu_per_object.begin(), cpu_per_object.end());
      std::printf("| e2e_%s | %s | %d | %zu (%zu) | %.2f / %.2f ms | %.3f ms |\n", objects.c_str(), solver.c_str(),
                  planner.workers(), planned, feasible, wall[wall.size() / 2],
                  wall[std::min(wall.size() - 1, wall.size() * 9 / 10)], cpu_per_object[cpu_per_object.size() / 2]);
      std::fflush(stdout);
    }
  }
  if (!plan_only)
    std::printf("\n%d frame(s) per scene (rendered with the scene's seed, frame index 0..), %d repetition(s) each.\n",
                frames, reps);
  return 0;
}
