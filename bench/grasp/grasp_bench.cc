// Grasp solver timings (plain timed loops, one thread): the fixed-pose LP in
// each backend and the optimal pose with each solver. Prints the median and
// the 90th percentile per case. Usage: vacgrasp_grasp_bench [repetitions]
// [--glibc-defaults]. By default the process runs under the allocator policy
// of the vacgrasp runtime, where the solver components live (without it,
// glibc grows and trims the heap around Clp's larger blocks on every solve:
// measured 0.22 -> 1.2 ms for the lp solver's box).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include <vacgrasp/grasp/fixed_pose.hpp>
#include <vacgrasp/grasp/solver.hpp>
#include <vacgrasp/runtime/allocator.hpp>

#include "../../tests/libs/grasp/fixtures.hpp"

using namespace vacgrasp::grasp;

namespace {

// The tests' Table III rolling pin, with the load cases of each benchmark.
GraspProblem rolling_pin(ContactModel model, std::vector<LoadCase> cases) {
  GraspProblem p = testing::rolling_pin(model);
  p.load_cases = std::move(cases);
  return p;
}

GraspProblem box(ContactModel model) {
  GraspProblem p = rolling_pin(model, {LoadCase::tilt_x(0), LoadCase::gravity({0, 0, -9.81}, {3.0, 0.0, 0.0})});
  p.mass_kg = 1.2;
  p.com_scs_m = {0.01, -0.005, -0.06};
  p.surface_polygon_m = {{-0.1, -0.07}, {0.1, -0.07}, {0.1, 0.07}, {-0.1, 0.07}};
  p.gripper.min_contact_force_n = 0.5;
  return p;
}

void report(const std::string& name, int reps, const std::function<void()>& body) {
  std::vector<double> us;
  body();  // warm-up
  for (int i = 0; i < reps; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    body();
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  std::printf("%-58s median %10.2f us   p90 %10.2f us   (n=%d)\n", name.c_str(), us[us.size() / 2],
              us[us.size() * 9 / 10], reps);
}

}  // namespace

int main(int argc, char** argv) {
  int reps = 200;
  bool glibc_defaults = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--glibc-defaults") glibc_defaults = true;
    else reps = std::max(5, std::atoi(arg.c_str()));
  }
  if (!glibc_defaults) vacgrasp::tune_allocator_for_large_samples();
  std::printf("allocator: %s\n", glibc_defaults ? "glibc defaults" : "vacgrasp runtime policy");
  const SurfacePose offset{0.04, 0.0, 0.0};
  for (ContactModel model : {ContactModel::point, ContactModel::ring}) {
    const std::string m = to_string(model);
    const GraspProblem p = rolling_pin(model, {LoadCase::tilt_x(0)});
    for (auto [backend, bname] : {std::pair{LpBackend::closed_form, "closed_form"}, std::pair{LpBackend::glpk, "glpk"},
                                  std::pair{LpBackend::clp, "clp"}}) {
      report("fixed-pose LP, " + m + ", 1 case, " + bname, backend == LpBackend::closed_form ? reps * 50 : reps,
             [&] { volatile double f = min_vacuum_force(p, offset, backend, false).vacuum_force_min_n; (void)f; });
    }
    const GraspProblem two = box(model);
    report("fixed-pose LP, " + m + ", 2 cases, closed_form", reps * 50,
           [&] { volatile double f = min_vacuum_force(two, offset, LpBackend::closed_form, false).vacuum_force_min_n; (void)f; });
  }
  const int solve_reps = std::max(5, reps / 10);
  for (const std::string solver : {"ipopt", "lp"}) {
    auto s = make_solver(solver);
    for (ContactModel model : {ContactModel::point, ContactModel::ring}) {
      const std::string m = to_string(model);
      const GraspProblem pin = rolling_pin(model, {LoadCase::tilt_x(0)});
      report("optimal pose, " + solver + ", " + m + ", rolling pin, static", solve_reps, [&] { s->solve(pin); });
      const GraspProblem b = box(model);
      report("optimal pose, " + solver + ", " + m + ", box, static + 3 m/s^2 sideways", solve_reps, [&] { s->solve(b); });
    }
  }
  // One solve each of 500 random problems (the agreement test's generator:
  // boxes and chamfered boxes, 1-3 load cases, both contact models): the
  // distribution over objects rather than repetitions of one.
  for (const std::string solver : {"ipopt", "lp"}) {
    auto s = make_solver(solver);
    std::mt19937 rng(2024);
    std::vector<double> us, us_ring, us_point;
    for (int i = 0; i < 500; ++i) {
      const GraspProblem p = testing::random_problem(rng);
      const auto t0 = std::chrono::steady_clock::now();
      s->solve(p);
      const double t = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count();
      us.push_back(t);
      (p.gripper.contact_model == ContactModel::ring ? us_ring : us_point).push_back(t);
    }
    for (auto* v : {&us, &us_point, &us_ring}) std::sort(v->begin(), v->end());
    auto line = [&](const char* what, const std::vector<double>& v) {
      std::printf("%-58s median %10.2f us   p90 %10.2f us   (n=%zu)\n",
                  ("optimal pose, " + solver + ", random problems, " + what).c_str(), v[v.size() / 2],
                  v[v.size() * 9 / 10], v.size());
    };
    line("all", us);
    line("point", us_point);
    line("ring", us_ring);
  }
  return 0;
}
