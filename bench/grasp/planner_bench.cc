// The grasp planner on estimates of 1, 5 and 20 objects, one after the other
// (workers 1) and on the pool (grasp_planner::ParallelPlanner, workers 2 = this
// machine's cores), for both solvers: wall time of one plan() per estimate,
// median and p90 over the repetitions. Objects: the grasp tests' random problems
// (tests/libs/grasp/fixtures.hpp: boxes and chamfered boxes of 4-30 cm, 0.05-2.55
// kg) with the paper's gripper, static gravity and a 2 m/s^2 lift.
// Prints markdown. Usage: vacgrasp_planner_bench [repetitions=30]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include <vacgrasp/grasp_planner/grasp_planner.hpp>
#include <vacgrasp/runtime/allocator.hpp>

#include "../../tests/libs/grasp/fixtures.hpp"

using namespace vacgrasp;

namespace {

vg::ObjectEstimate estimate(std::size_t count) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  vg::ObjectEstimate e;
  for (std::size_t i = 0; i < count; ++i) {
    const grasp::GraspProblem p = grasp::testing::random_problem(rng);
    vg::EstimatedObject o;
    o.id(static_cast<std::uint32_t>(i));
    o.mass_kg(std::min(p.mass_kg, 1.0));
    o.com_scs_m().x(p.com_scs_m.x);
    o.com_scs_m().y(p.com_scs_m.y);
    o.com_scs_m().z(p.com_scs_m.z);
    for (const grasp::Vec2& v : p.surface_polygon_m) {
      vg::Point2 q;
      q.x(v.x);
      q.y(v.y);
      o.top_surface_polygon_scs().push_back(q);
    }
    o.scs_in_rcs().position().x(u(rng));
    o.scs_in_rcs().position().z(0.1 * u(rng));
    o.scs_in_rcs().orientation().w(1.0);
    e.objects().push_back(o);
  }
  return e;
}

}  // namespace

int main(int argc, char** argv) {
  const int reps = argc > 1 ? std::max(1, std::atoi(argv[1])) : 30;
  tune_allocator_for_large_samples();  // as in the vacgrasp runtime
  const Params params = Params::from_yaml_text(
      "gripper_file: config/grippers/paper_two_cup.yaml\nload_cases: [{tilt_x_deg: 0}, {accel_scs_mps2: [0, 0, 2]}]\n",
      "bench", "component 'grasp_solver'");
  const grasp_planner::PlannerConfig config = grasp_planner::read_config(params);
  std::printf("| solver | objects | workers 1: median / p90 | workers %d: median / p90 | speed-up (median) |\n",
              grasp_planner::default_workers());
  std::printf("|---|---|---|---|---|\n");
  for (const std::string solver : {"ipopt", "lp"}) {
    for (std::size_t n : {1, 5, 20}) {
      const vg::ObjectEstimate e = estimate(n);
      double median[2] = {0, 0}, p90[2] = {0, 0};
      const int workers[2] = {1, grasp_planner::default_workers()};
      for (int k = 0; k < 2; ++k) {
        grasp_planner::ParallelPlanner planner(solver, workers[k]);
        planner.plan(e, config);  // warm-up
        std::vector<double> ms;
        for (int r = 0; r < reps; ++r) {
          const auto t0 = std::chrono::steady_clock::now();
          planner.plan(e, config);
          ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
        }
        std::sort(ms.begin(), ms.end());
        median[k] = ms[ms.size() / 2];
        p90[k] = ms[std::min(ms.size() - 1, ms.size() * 9 / 10)];
      }
      std::printf("| %s | %zu | %.2f / %.2f ms | %.2f / %.2f ms | %.2fx |\n", solver.c_str(), n, median[0], p90[0],
                  median[1], p90[1], median[0] / median[1]);
      std::fflush(stdout);
    }
  }
  std::printf("\n%d repetitions per cell, wall time of one plan() of the whole estimate.\n", reps);
  return 0;
}
