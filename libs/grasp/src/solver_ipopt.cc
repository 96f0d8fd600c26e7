// The "ipopt" solver: the full nonlinear programme of MODEL.md section 3 in
// Ipopt. Unknowns: the pose (x_v, y_v, yaw), F_v and every contact force and
// lip moment of every load case, together. Objective F_v (plus a 1e-6 N-scale
// pull towards the SCS origin, the paper's tie-break). The moment rows are
// bilinear (cup position x cup force) and the "disk on the surface" rows are
// trigonometric in the yaw; first and second derivatives are exact.
//
// Point model: the feasible poses have zero area, so a start anywhere would
// have to find a thin manifold. The starts are placed on it instead: the yaw
// fixed when the structure fixes it, P on the cup line through the pierce
// point Q otherwise; after the solve P is projected back onto that line so
// the exact LP at the reported pose holds to round-off.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <map>

#include <IpIpoptApplication.hpp>
#include <IpTNLP.hpp>

#include <vacgrasp/grasp/geometry.hpp>
#include <vacgrasp/grasp/solver.hpp>

#include "solver_common.hpp"
#include "structure.hpp"

namespace vacgrasp::grasp {
namespace detail {
namespace {

using Ipopt::Index;
using Ipopt::Number;

constexpr int kX = 0, kY = 1, kYaw = 2, kFv = 3;
constexpr double kBig = 1e19;  // Ipopt's infinity (nlp_lower/upper_bound_inf = +-1e19)

enum class Geom { one, px, py };  // factor: 1, x + s h cos(yaw), y + s h sin(yaw)

struct Term {
  double coef;
  Geom geom;
  double sigma;  // cup side for px/py
  int var;       // -1: constant 1
};

struct Row {
  std::vector<Term> terms;
  double lo, hi;
};

struct Start {
  double x, y, yaw;
  bool yaw_fixed;
  std::vector<double> full;  // a whole previous solution to start from (same layout), or empty
  std::vector<double> z_lower, z_upper, lambda;  // its multipliers (warm start), or empty
};

class GraspNlp final : public Ipopt::TNLP {
 public:
  GraspNlp(const GraspProblem& p, const Start& start) : p_(p), start_(start) { build(); }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = n_;
    m = static_cast<Index>(rows_.size());
    nnz_jac = static_cast<Index>(jac_.size());
    nnz_h = static_cast<Index>(hess_.size());
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) { xl[i] = lo_[i]; xu[i] = hi_[i]; }
    for (Index j = 0; j < m; ++j) { gl[j] = rows_[j].lo; gu[j] = rows_[j].hi; }
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_l, Number* z_u, Index m,
                          bool init_lambda, Number* lambda) override {
    if (init_x) {
      if (start_.full.size() == x0_.size()) std::copy(start_.full.begin(), start_.full.end(), x);
      else std::copy(x0_.begin(), x0_.end(), x);
    }
    if (init_z) {
      if (start_.z_lower.size() != static_cast<std::size_t>(n) || start_.z_upper.size() != static_cast<std::size_t>(n)) return false;
      std::copy(start_.z_lower.begin(), start_.z_lower.end(), z_l);
      std::copy(start_.z_upper.begin(), start_.z_upper.end(), z_u);
    }
    if (init_lambda) {
      if (start_.lambda.size() != static_cast<std::size_t>(m)) return false;
      std::copy(start_.lambda.begin(), start_.lambda.end(), lambda);
    }
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = x[kFv] + eps_ * (x[kX] * x[kX] + x[kY] * x[kY]);
    return true;
  }
  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    std::fill(g, g + n, 0.0);
    g[kFv] = 1.0;
    g[kX] = 2.0 * eps_ * x[kX];
    g[kY] = 2.0 * eps_ * x[kY];
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index m, Number* g) override {
    for (Index j = 0; j < m; ++j) {
      double v = 0.0;
      for (const Term& t : rows_[j].terms) v += t.coef * geom(t, x) * (t.var < 0 ? 1.0 : x[t.var]);
      g[j] = v;
    }
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* irow, Index* jcol, Number* values) override {
    if (!values) {
      for (Index e = 0; e < nele; ++e) { irow[e] = jac_[e].first; jcol[e] = jac_[e].second; }
      return true;
    }
    std::fill(values, values + nele, 0.0);
    const double c = std::cos(x[kYaw]), s = std::sin(x[kYaw]);
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      for (const Term& t : rows_[j].terms) {
        const double v = t.var < 0 ? 1.0 : x[t.var];
        if (t.var >= 0) values[jac_index(j, t.var)] += t.coef * geom(t, x);
        if (t.geom == Geom::px) {
          values[jac_index(j, kX)] += t.coef * v;
          values[jac_index(j, kYaw)] += t.coef * (-t.sigma * h_ * s) * v;
        } else if (t.geom == Geom::py) {
          values[jac_index(j, kY)] += t.coef * v;
          values[jac_index(j, kYaw)] += t.coef * (t.sigma * h_ * c) * v;
        }
      }
    }
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index nele,
              Index* irow, Index* jcol, Number* values) override {
    if (!values) {
      for (Index e = 0; e < nele; ++e) { irow[e] = hess_[e].first; jcol[e] = hess_[e].second; }
      return true;
    }
    std::fill(values, values + nele, 0.0);
    values[hess_index(kX, kX)] += obj_factor * 2.0 * eps_;
    values[hess_index(kY, kY)] += obj_factor * 2.0 * eps_;
    const double c = std::cos(x[kYaw]), s = std::sin(x[kYaw]);
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      const double l = lambda[j];
      if (l == 0.0) continue;
      for (const Term& t : rows_[j].terms) {
        if (t.geom == Geom::one) continue;
        const double v = t.var < 0 ? 1.0 : x[t.var];
        if (t.geom == Geom::px) {
          if (t.var >= 0) {
            values[hess_index(t.var, kX)] += l * t.coef;
            values[hess_index(t.var, kYaw)] += l * t.coef * (-t.sigma * h_ * s);
          }
          values[hess_index(kYaw, kYaw)] += l * t.coef * (-t.sigma * h_ * c) * v;
        } else {
          if (t.var >= 0) {
            values[hess_index(t.var, kY)] += l * t.coef;
            values[hess_index(t.var, kYaw)] += l * t.coef * (t.sigma * h_ * c);
          }
          values[hess_index(kYaw, kYaw)] += l * t.coef * (-t.sigma * h_ * s) * v;
        }
      }
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_l, const Number* z_u,
                         Index m, const Number*, const Number* lambda, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    status_ = status;
    solution_.assign(x, x + n);
    z_lower_.assign(z_l, z_l + n);
    z_upper_.assign(z_u, z_u + n);
    lambda_.assign(lambda, lambda + m);
  }
  const std::vector<double>& z_lower() const { return z_lower_; }
  const std::vector<double>& z_upper() const { return z_upper_; }
  const std::vector<double>& lambda() const { return lambda_; }

  Ipopt::SolverReturn status() const { return status_; }
  const std::vector<double>& solution() const { return solution_; }

 private:
  double geom(const Term& t, const Number* x) const {
    switch (t.geom) {
      case Geom::one: return 1.0;
      case Geom::px: return x[kX] + t.sigma * h_ * std::cos(x[kYaw]);
      case Geom::py: return x[kY] + t.sigma * h_ * std::sin(x[kYaw]);
    }
    return 1.0;
  }

  int add_var(double lo, double hi, double start) {
    lo_.push_back(lo);
    hi_.push_back(hi);
    x0_.push_back(start);
    return n_++;
  }

  void build() {
    const Gripper& g = p_.gripper;
    const bool ring = g.contact_model == ContactModel::ring;
    h_ = 0.5 * g.cup_distance_m;
    double extent = 1e-3;
    for (const Vec2& v : p_.surface_polygon_m) extent = std::max(extent, std::hypot(v.x, v.y));
    const auto cases = effective_load_cases(p_);
    double weight = 0.0;
    for (const LoadCase& lc : cases) {
      const Vec3 f = external_force_n(p_, lc);
      weight = std::max(weight, std::sqrt(f.x * f.x + f.y * f.y + f.z * f.z));
    }
    eps_ = 1e-7 * std::max(1.0, weight) / (extent * extent);
    add_var(-kBig, kBig, start_.x);
    add_var(-kBig, kBig, start_.y);
    if (start_.yaw_fixed) add_var(start_.yaw, start_.yaw, start_.yaw);
    else add_var(start_.yaw - M_PI / 2, start_.yaw + M_PI / 2, start_.yaw);
    const double fv0 = g.min_contact_force_n + weight;
    add_var(0.0, kBig, fv0);
    const double kf = g.friction / std::sqrt(2.0), kt = g.cup_radius_m / (2.0 * std::sqrt(2.0)),
                 kz = g.friction * g.cup_radius_m;
    const double sigma[2] = {-1.0, 1.0};
    const Vec3 c = p_.com_scs_m;
    for (const LoadCase& lc : cases) {
      const Vec3 fe = external_force_n(p_, lc);
      int n[2], tx[2], ty[2], mx[2], my[2], mz[2];
      for (int i = 0; i < 2; ++i) {
        n[i] = add_var(g.min_contact_force_n, kBig, std::max(g.min_contact_force_n, fv0 + fe.z / 2.0) + 0.1 * weight);
        tx[i] = add_var(-kBig, kBig, -fe.x / 2.0);
        ty[i] = add_var(-kBig, kBig, -fe.y / 2.0);
        if (ring) {
          mx[i] = add_var(-kBig, kBig, 0.0);
          my[i] = add_var(-kBig, kBig, 0.0);
          mz[i] = add_var(-kBig, kBig, 0.0);
        }
      }
      rows_.push_back({{{1, Geom::one, 0, tx[0]}, {1, Geom::one, 0, tx[1]}}, -fe.x, -fe.x});
      rows_.push_back({{{1, Geom::one, 0, ty[0]}, {1, Geom::one, 0, ty[1]}}, -fe.y, -fe.y});
      rows_.push_back({{{2, Geom::one, 0, kFv}, {-1, Geom::one, 0, n[0]}, {-1, Geom::one, 0, n[1]}}, -fe.z, -fe.z});
      // Moments about the SCS origin: c x F_e + sum p_i x f_i + sum M_i = 0.
      const Vec3 m0{c.y * fe.z - c.z * fe.y, c.z * fe.x - c.x * fe.z, c.x * fe.y - c.y * fe.x};
      Row rx{{}, -m0.x, -m0.x}, ry{{}, -m0.y, -m0.y}, rz{{}, -m0.z, -m0.z};
      for (int i = 0; i < 2; ++i) {
        rx.terms.push_back({1, Geom::py, sigma[i], kFv});
        rx.terms.push_back({-1, Geom::py, sigma[i], n[i]});
        ry.terms.push_back({-1, Geom::px, sigma[i], kFv});
        ry.terms.push_back({1, Geom::px, sigma[i], n[i]});
        rz.terms.push_back({1, Geom::px, sigma[i], ty[i]});
        rz.terms.push_back({-1, Geom::py, sigma[i], tx[i]});
        if (ring) {
          rx.terms.push_back({1, Geom::one, 0, mx[i]});
          ry.terms.push_back({1, Geom::one, 0, my[i]});
          rz.terms.push_back({1, Geom::one, 0, mz[i]});
        }
      }
      rows_.push_back(rx);
      rows_.push_back(ry);
      rows_.push_back(rz);
      for (int i = 0; i < 2; ++i) {
        auto bound = [&](int var, double k) {
          rows_.push_back({{{1, Geom::one, 0, var}, {-k, Geom::one, 0, n[i]}}, -kBig, 0.0});
          rows_.push_back({{{1, Geom::one, 0, var}, {k, Geom::one, 0, n[i]}}, 0.0, kBig});
        };
        bound(tx[i], kf);
        bound(ty[i], kf);
        if (ring) {
          bound(mx[i], kt);
          bound(my[i], kt);
          bound(mz[i], kz);
        }
      }
    }
    for (const HalfPlane& e : edge_half_planes(p_.surface_polygon_m)) {
      for (int i = 0; i < 2; ++i) {
        rows_.push_back({{{e.normal.x, Geom::px, sigma[i], -1}, {e.normal.y, Geom::py, sigma[i], -1}}, -kBig,
                         e.offset - g.cup_radius_m});
      }
    }
    // Sparsity patterns.
    for (std::size_t j = 0; j < rows_.size(); ++j) {
      for (const Term& t : rows_[j].terms) {
        if (t.var >= 0) add_jac(j, t.var);
        if (t.geom == Geom::px) { add_jac(j, kX); add_jac(j, kYaw); }
        if (t.geom == Geom::py) { add_jac(j, kY); add_jac(j, kYaw); }
        if (t.geom != Geom::one) {
          add_hess(kYaw, kYaw);
          if (t.var >= 0) {
            add_hess(t.var, t.geom == Geom::px ? kX : kY);
            add_hess(t.var, kYaw);
          }
        }
      }
    }
    add_hess(kX, kX);
    add_hess(kY, kY);
  }

  void add_jac(std::size_t row, int col) {
    const auto key = std::make_pair(static_cast<Index>(row), static_cast<Index>(col));
    if (jac_map_.emplace(key, jac_.size()).second) jac_.push_back(key);
  }
  void add_hess(int a, int b) {
    const auto key = std::make_pair(static_cast<Index>(std::max(a, b)), static_cast<Index>(std::min(a, b)));
    if (hess_map_.emplace(key, hess_.size()).second) hess_.push_back(key);
  }
  std::size_t jac_index(std::size_t row, int col) const {
    return jac_map_.at({static_cast<Index>(row), static_cast<Index>(col)});
  }
  std::size_t hess_index(int a, int b) const {
    return hess_map_.at({static_cast<Index>(std::max(a, b)), static_cast<Index>(std::min(a, b))});
  }

  const GraspProblem& p_;
  Start start_;
  double h_ = 0.0, eps_ = 0.0;
  int n_ = 0;
  std::vector<double> lo_, hi_, x0_;
  std::vector<Row> rows_;
  std::vector<std::pair<Index, Index>> jac_, hess_;
  std::map<std::pair<Index, Index>, std::size_t> jac_map_, hess_map_;
  Ipopt::SolverReturn status_ = Ipopt::INTERNAL_ERROR;
  std::vector<double> solution_, z_lower_, z_upper_, lambda_;
};

// The part of the line {q + t u} inside a convex polygon, as its midpoint;
// false when the line misses it.
bool chord_midpoint(const std::vector<Vec2>& region, Vec2 q, double yaw, Vec2& mid) {
  const double ux = std::cos(yaw), uy = std::sin(yaw);
  double t_lo = 1e300, t_hi = -1e300;
  const std::size_t n = region.size();
  if (n == 0) return false;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 a = region[i], b = region[(i + 1) % n];
    const double sa = (a.x - q.x) * uy - (a.y - q.y) * ux, sb = (b.x - q.x) * uy - (b.y - q.y) * ux;
    auto take = [&](Vec2 pt) {
      const double t = (pt.x - q.x) * ux + (pt.y - q.y) * uy;
      t_lo = std::min(t_lo, t);
      t_hi = std::max(t_hi, t);
    };
    if (std::abs(sa) <= 1e-12) take(a);
    if ((sa < 0 && sb > 0) || (sa > 0 && sb < 0)) {
      const double f = sa / (sa - sb);
      take({a.x + f * (b.x - a.x), a.y + f * (b.y - a.y)});
    }
  }
  if (t_lo > t_hi) return false;
  const double t = 0.5 * (t_lo + t_hi);
  mid = {q.x + t * ux, q.y + t * uy};
  return true;
}

class IpoptSolver final : public GraspSolver {
 public:
  IpoptSolver() : app_(IpoptApplicationFactory()) {
    // VACGRASP_IPOPT_PRINT_LEVEL (0-12) shows Ipopt's iterations when debugging.
    const char* level = std::getenv("VACGRASP_IPOPT_PRINT_LEVEL");
    app_->Options()->SetIntegerValue("print_level", level ? std::atoi(level) : 0);
    app_->Options()->SetStringValue("sb", "yes");
    app_->Options()->SetNumericValue("tol", 1e-8);
    app_->Options()->SetNumericValue("constr_viol_tol", 1e-9);
    app_->Options()->SetIntegerValue("max_iter", 200);
    // Monotone barrier updates: on these small, nearly linear programmes the
    // adaptive strategy's extra backsolves per iteration cost more than the
    // iterations they save (measured 1.3-2x slower per solve).
    app_->Options()->SetStringValue("mu_strategy", "monotone");
    // MUMPS reserves 1000 % extra workspace by default, allocated afresh in
    // every factorization; these KKT systems are tiny (Ipopt grows it again
    // if MUMPS ever asks).
    app_->Options()->SetIntegerValue("mumps_mem_percent", 5);
    app_->Options()->SetStringValue("bound_mult_init_method", "mu-based");
    // Ipopt relaxes every bound by 1e-8 by default: a cup computed to touch an
    // edge would then hang 10 nm over it. 1e-10 stays inside the 1 nm slack
    // of the on-surface check.
    app_->Options()->SetNumericValue("bound_relax_factor", 1e-10);
    // No ipopt.opt from the working directory: options are ours alone, unless
    // VACGRASP_IPOPT_OPTIONS_FILE names a file (for tuning experiments).
    const char* options_file = std::getenv("VACGRASP_IPOPT_OPTIONS_FILE");
    app_->Initialize(options_file ? options_file : "");
  }
  std::string name() const override { return "ipopt"; }

  GraspSolution solve(const GraspProblem& problem, const SolveOptions& options) const override {
    const auto start = Clock::now();
    validate(problem);
    if (problem.fixed_pose) return solve_fixed_pose(problem, options, name(), start);
    return finish(problem, search(problem, options), options, name(), start);
  }

 private:
  SearchOutcome search(const GraspProblem& p, const SolveOptions& options) const {
    const std::vector<double> grid = candidate_yaws(p, 36);
    SearchOutcome outcome = structural_failure(p, grid);
    if (!outcome.reason.empty()) return outcome;
    const bool point = p.gripper.contact_model == ContactModel::point;
    // The pierce points guide the ring model's starts too; only the point
    // model is restricted to them.
    YawStructure s = analyse_yaw_structure(p);
    if (!point) s.kind = YawStructure::Kind::any_yaw;
    const std::vector<Start> starts = make_starts(p, s, grid);
    const bool debug = std::getenv("VACGRASP_IPOPT_PRINT_LEVEL") != nullptr;
    // Phase 1: each start with its yaw held (a convex programme in P and the
    // forces: Ipopt finds that yaw's global optimum). Phase 2: from the best
    // phase-1 result with the yaw free (the nonlinear part).
    std::vector<std::pair<double, Start>> phase1;  // (force, the solution as a warm start)
    auto run = [&](const Start& st) -> bool {
      if (debug) std::fprintf(stderr, "ipopt start x %g y %g yaw %g deg fixed %d\n", st.x, st.y, st.yaw * 180 / M_PI, st.yaw_fixed);
      Ipopt::SmartPtr<GraspNlp> nlp = new GraspNlp(p, st);
      auto ok = [](Ipopt::ApplicationReturnStatus status) {
        return status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
      };
      if (!ok(app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp))))) {
        // Rank-deficient equality rows (e.g. a purely sideways load along the
        // cup line makes one moment row a multiple of the force row) stall the
        // restoration phase; always perturbing the constraint block fixes it.
        app_->Options()->SetStringValue("perturb_always_cd", "yes");
        nlp = new GraspNlp(p, st);
        const bool retried = ok(app_->OptimizeTNLP(Ipopt::SmartPtr<Ipopt::TNLP>(GetRawPtr(nlp))));
        app_->Options()->SetStringValue("perturb_always_cd", "no");
        if (!retried) return false;
      }
      const auto& x = nlp->solution();
      if (debug) std::fprintf(stderr, "  -> x %g y %g yaw %g deg F %g\n", x[kX], x[kY], x[kYaw] * 180 / M_PI, x[kFv]);
      SurfacePose pose{x[kX], x[kY], x[kYaw]};
      if (point && !s.points.empty() && s.kind != YawStructure::Kind::inconsistent) {
        // Back onto the exact manifold: P on the cup line through Q.
        const double ux = std::cos(pose.yaw_rad), uy = std::sin(pose.yaw_rad);
        const Vec2 q = s.points[0];
        const double t = (pose.x_m - q.x) * ux + (pose.y_m - q.y) * uy;
        pose.x_m = q.x + t * ux;
        pose.y_m = q.y + t * uy;
      }
      const std::string off = cups_off_surface_reason(p.surface_polygon_m, pose, p.gripper);
      if (!off.empty()) {
        if (debug) std::fprintf(stderr, "ipopt result rejected: %s\n", off.c_str());
        return false;
      }
      const FixedPoseForce f = min_vacuum_force(p, pose, LpBackend::automatic, false);
      if (!f.feasible) {
        if (debug) std::fprintf(stderr, "ipopt result rejected: %s\n", f.reason.c_str());
        return false;
      }
      // Ties: Ipopt stops anywhere on a flat stretch of equal force. Slide P
      // towards the SCS origin (point model: along the cup line, to stay on
      // the manifold) as far as the exact force stays within the tie
      // tolerance; force and "cups on the surface" are convex along the way,
      // so bisection finds the end.
      {
        const double ux = std::cos(pose.yaw_rad), uy = std::sin(pose.yaw_rad);
        Vec2 target{0.0, 0.0};
        if (point) {
          const double t = -(pose.x_m * ux + pose.y_m * uy);
          target = {pose.x_m + t * ux, pose.y_m + t * uy};
        }
        const double limit = f.vacuum_force_min_n + force_tolerance(f.vacuum_force_min_n);
        auto acceptable = [&](double t) {
          const SurfacePose q{pose.x_m + t * (target.x - pose.x_m), pose.y_m + t * (target.y - pose.y_m), pose.yaw_rad};
          if (!cups_off_surface_reason(p.surface_polygon_m, q, p.gripper).empty()) return false;
          const FixedPoseForce fq = min_vacuum_force(p, q, LpBackend::automatic, false);
          return fq.feasible && fq.vacuum_force_min_n <= limit;
        };
        double lo = 0.0, hi = 1.0;
        if (acceptable(1.0)) {
          lo = 1.0;
        } else {
          for (int it = 0; it < 40; ++it) {
            const double mid = 0.5 * (lo + hi);
            (acceptable(mid) ? lo : hi) = mid;
          }
        }
        if (lo > 0.0) {
          pose.x_m += lo * (target.x - pose.x_m);
          pose.y_m += lo * (target.y - pose.y_m);
        }
      }
      const FixedPoseForce f_final = min_vacuum_force(p, pose, LpBackend::automatic, false);
      outcome.candidates.push_back({pose, f_final.feasible ? f_final.vacuum_force_min_n : f.vacuum_force_min_n});
      if (st.yaw_fixed) {
        Start warm{x[kX], x[kY], x[kYaw], false, x, nlp->z_lower(), nlp->z_upper(), nlp->lambda()};
        phase1.emplace_back(f.vacuum_force_min_n, std::move(warm));
      }
      // Ties: Ipopt stops anywhere on a plateau of equal force. Offer the
      // same midpoint at yaw 0 and 90 deg; the exact LP decides.
      for (double yaw : {0.0, M_PI / 2}) {
        const SurfacePose snapped{pose.x_m, pose.y_m, yaw};
        if (!cups_off_surface_reason(p.surface_polygon_m, snapped, p.gripper).empty()) continue;
        const FixedPoseForce fs = min_vacuum_force(p, snapped, LpBackend::automatic, false);
        if (fs.feasible && fs.vacuum_force_min_n <= f.vacuum_force_min_n + force_tolerance(f.vacuum_force_min_n))
          outcome.candidates.push_back({snapped, fs.vacuum_force_min_n});
      }
      return true;
    };
    for (Start st : starts) {
      st.yaw_fixed = true;
      run(st);
    }
    const bool yaw_free = !(point && s.kind == YawStructure::Kind::fixed_yaw);
    if (yaw_free && !phase1.empty()) {
      // From the two best phase-1 optima (different basins of the yaw).
      std::sort(phase1.begin(), phase1.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
      const std::size_t n = std::min<std::size_t>(phase1.size(), 2);
      const auto best_phase1 = phase1;  // run() appends to phase1 only for fixed yaws
      // Warm start: from the phase-1 optimum and its multipliers, Ipopt only
      // has to follow the yaw (a few iterations instead of a cold start's ~15).
      Ipopt::SmartPtr<Ipopt::OptionsList> o = app_->Options();
      o->SetStringValue("warm_start_init_point", "yes");
      o->SetNumericValue("warm_start_bound_push", 1e-9);
      o->SetNumericValue("warm_start_slack_bound_push", 1e-9);
      o->SetNumericValue("warm_start_mult_bound_push", 1e-9);
      o->SetNumericValue("mu_init", 1e-6);
      for (std::size_t i = 0; i < n; ++i) run(best_phase1[i].second);
      o->SetStringValue("warm_start_init_point", "no");
      o->SetNumericValue("mu_init", 0.1);
    }
    if (outcome.candidates.empty()) {
      outcome.reason = explain_no_pose(p, grid, outcome.reject_flags);
      if (outcome.reason == kNoPoseFound) {
        outcome.reason = "Ipopt converged from none of its " + std::to_string(starts.size()) +
                         " starts (the exact-LP solver 'lp' may still find a pose)";
      }
      return outcome;
    }
    std::sort(outcome.candidates.begin(), outcome.candidates.end(), better_candidate);
    if (static_cast<int>(outcome.candidates.size()) > options.max_candidates)
      outcome.candidates.resize(static_cast<std::size_t>(options.max_candidates));
    return outcome;
  }

  // Starts on the structure. A cheap geometric score ranks yaws: how far the
  // cup line must stay from the load's pierce point (the lever arm a ring
  // must carry, or that a point contact cannot).
  std::vector<Start> make_starts(const GraspProblem& p, const YawStructure& s, const std::vector<double>& grid) const {
    const auto edges = edge_half_planes(p.surface_polygon_m);
    const Gripper& g = p.gripper;
    const Vec2 q = !s.points.empty() ? s.points[0] : Vec2{p.com_scs_m.x, p.com_scs_m.y};
    std::vector<Start> starts;
    if (s.kind == YawStructure::Kind::fixed_yaw) {
      const auto region = midpoint_region(edges, g.cup_radius_m, g.cup_distance_m, s.yaw_rad);
      Vec2 mid = polygon_centroid(region);
      if (!s.points.empty() && !chord_midpoint(region, q, s.yaw_rad, mid)) return starts;
      starts.push_back({mid.x, mid.y, s.yaw_rad, true, {}, {}, {}, {}});
      return starts;
    }
    // Any yaw: a coarse exact pre-scan ranks the starts. For each yaw of the
    // grid, the exact fixed-pose force (closed form, a few microseconds) at
    // the region's vertices, its centroid and the point nearest q (point
    // model: the ends, middle and nearest point of the chord through q).
    struct Scored { double force; Start start; };
    std::vector<Scored> scored;
    const bool point = g.contact_model == ContactModel::point;
    for (double yaw : grid) {
      const auto region = midpoint_region(edges, g.cup_radius_m, g.cup_distance_m, yaw);
      if (region.empty()) continue;
      const double ux = std::cos(yaw), uy = std::sin(yaw);
      std::vector<Vec2> trial;
      Vec2 mid;
      const bool on_line = chord_midpoint(region, q, yaw, mid);
      if (point) {
        if (!on_line) continue;  // off the manifold
        // Chord ends: walk from its middle to the region's boundary.
        double t_lo = 1e300, t_hi = -1e300;
        for (const Vec2& v : region) {
          const double t = (v.x - q.x) * ux + (v.y - q.y) * uy;
          t_lo = std::min(t_lo, t);
          t_hi = std::max(t_hi, t);
        }
        const double tm = (mid.x - q.x) * ux + (mid.y - q.y) * uy;
        for (double t : {tm, 0.0, t_lo, t_hi}) {
          const Vec2 cand{q.x + t * ux, q.y + t * uy};
          const Vec2 inside = nearest_point(region, cand);
          // Keep it on the line: project the clamped point back onto it.
          const double tc = (inside.x - q.x) * ux + (inside.y - q.y) * uy;
          trial.push_back({q.x + tc * ux, q.y + tc * uy});
        }
      } else {
        trial = region;
        trial.push_back(polygon_centroid(region));
        trial.push_back(nearest_point(region, q));
        if (on_line) trial.push_back(mid);
      }
      Scored best{std::numeric_limits<double>::infinity(), {}};
      auto force_at = [&](Vec2 t) {
        if (!cups_off_surface_reason(p.surface_polygon_m, {t.x, t.y, yaw}, g).empty())
          return std::numeric_limits<double>::infinity();
        const FixedPoseForce f = min_vacuum_force(p, {t.x, t.y, yaw}, LpBackend::automatic, false);
        return f.feasible ? f.vacuum_force_min_n : std::numeric_limits<double>::infinity();
      };
      for (const Vec2& t : trial) {
        const double f = force_at(t);
        if (f < best.force) best = {f, {t.x, t.y, yaw, false, {}, {}, {}, {}}};
      }
      if (!std::isfinite(best.force)) continue;
      // A short compass search in P (along the cup line only for the point
      // model, to stay on its manifold) sharpens the ranking.
      double step = 0.25 * g.cup_distance_m;
      const std::vector<Vec2> dirs = point ? std::vector<Vec2>{{ux, uy}, {-ux, -uy}}
                                           : std::vector<Vec2>{{1, 0}, {-1, 0}, {0, 1}, {0, -1}, {ux, uy}, {-ux, -uy}, {-uy, ux}, {uy, -ux}};
      for (int it = 0; it < 24 && step > 1e-5; ++it) {
        bool moved = false;
        for (const Vec2& dir : dirs) {
          const Vec2 t{best.start.x + step * dir.x, best.start.y + step * dir.y};
          const double f = force_at(t);
          if (f < best.force - 1e-12) {
            best = {f, {t.x, t.y, yaw, false, {}, {}, {}, {}}};
            moved = true;
            break;
          }
        }
        if (!moved) step *= 0.5;
      }
      scored.push_back(best);
    }
    std::stable_sort(scored.begin(), scored.end(), [](const Scored& a, const Scored& b) { return a.force < b.force; });
    // The best few, spread over distinct yaws.
    for (const Scored& sc : scored) {
      bool close = false;
      for (const Start& st : starts)
        if (std::abs(std::remainder(st.yaw - sc.start.yaw, M_PI)) < 0.05) close = true;
      if (!close) starts.push_back(sc.start);
      if (starts.size() >= 3) break;
    }
    return starts;
  }

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

}  // namespace
std::unique_ptr<GraspSolver> make_ipopt_solver() { return std::make_unique<IpoptSolver>(); }
}  // namespace detail

std::vector<std::string> solver_names() { return {"ipopt", "lp"}; }

std::unique_ptr<GraspSolver> make_solver(const std::string& name) {
  if (name == "lp") return detail::make_lp_solver();
  if (name == "ipopt") return detail::make_ipopt_solver();
  throw std::invalid_argument("solver: expected ipopt or lp, got '" + name + "'");
}

}  // namespace vacgrasp::grasp
