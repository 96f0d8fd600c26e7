// The grasp problem file parser (`vacgrasp solve`, libs/grasp), and on the
// problems it accepts, the closed-form/LP solver: a parsed problem must never
// give a non-finite answer.
#include <vacgrasp/grasp/problem_file.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include <cmath>

#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  vgfuzz::expect_located_error_only([&] {
    const auto problem = vacgrasp::grasp::parse_problem_text(text, "p.yaml", "/nonexistent");
    if (problem.surface_polygon_m.size() > 64) return;  // keep one run short
    vacgrasp::grasp::SolveOptions options;
    options.yaw_samples = 12;
    const auto s = vacgrasp::grasp::make_solver("lp")->solve(problem, options);
    if (s.pose && !(std::isfinite(s.pose->x_m) && std::isfinite(s.pose->y_m) && std::isfinite(s.pose->yaw_rad)))
      std::abort();
    if (s.vacuum_force_min_n && !std::isfinite(*s.vacuum_force_min_n)) std::abort();
  });
  return 0;
}
