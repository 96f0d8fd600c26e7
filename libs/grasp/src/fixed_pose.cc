#include <vacgrasp/grasp/fixed_pose.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <limits>
#include <sstream>

#include "format.hpp"
#include "lp_model.hpp"

namespace vacgrasp::grasp {

std::string case_label(const GraspProblem& problem, int k) {
  const auto cases = effective_load_cases(problem);
  std::string label = "load case " + std::to_string(k + 1);
  if (k >= 0 && k < static_cast<int>(cases.size()) && !cases[static_cast<std::size_t>(k)].label.empty()) {
    label += " (" + cases[static_cast<std::size_t>(k)].label + ")";
  }
  return label;
}

namespace {

// The case's label, built only when a message needs it (the search calls
// min_vacuum_force thousands of times, almost always without a message).
struct CaseName {
  const GraspProblem* problem;
  int k;
  std::string str() const { return case_label(*problem, k); }
};

// alpha * F_v + beta: every quantity of the point model's closed form is affine in F_v.
struct Affine {
  double alpha = 0.0;
  double beta = 0.0;
};
Affine operator-(Affine a, Affine b) { return {a.alpha - b.alpha, a.beta - b.beta}; }
Affine operator*(double s, Affine a) { return {s * a.alpha, s * a.beta}; }
Affine operator+(Affine a, Affine b) { return {a.alpha + b.alpha, a.beta + b.beta}; }

double norm3(Vec3 v) { return std::sqrt(v.x * v.x + v.y * v.y + v.z * v.z); }

// The point model's LP for one case at a fixed pose, solved exactly.
//
// Moments about P: M_o = (c - P) x F_e. The cups sit at -/+ h u from P, so
// their normal forces only make a moment along w = (uy, -ux): the component of
// M_o along the cup line u must vanish, and the rest fixes the cup pulls
//   fz_1,2 = -(F_ez +/- D)/2,  D = N_1 - N_2 = -(2/d) M_o . w,
// with N_i = F_v - fz_i >= N_min. The tangential forces T_1 + T_2 = -F_e,xy =: S
// and u x (T_2 - T_1) = -2 M_o,z / d =: tau leave the difference V = T_2 - T_1
// on a line; the pyramid |T_i|_inf <= a_i = (mu/sqrt 2) N_i keeps V in the box
// (S + [-2a_1, 2a_1]^2) n (-S + [-2a_2, 2a_2]^2). "The box is not empty and the
// line crosses it" is a finite list of affine inequalities in F_v, each with a
// non-negative slope, so F_v,min is the largest of their roots.
CaseForce point_case_closed_form(const GraspProblem& p, const LoadCase& lc, const SurfacePose& pose,
                                 const CaseName& label, bool explain) {
  CaseForce out;
  const Gripper& g = p.gripper;
  const Vec3 fe = external_force_n(p, lc);
  const double ux = std::cos(pose.yaw_rad), uy = std::sin(pose.yaw_rad);
  const double d = g.cup_distance_m;
  const Vec3 r{p.com_scs_m.x - pose.x_m, p.com_scs_m.y - pose.y_m, p.com_scs_m.z};
  const Vec3 mo{r.y * fe.z - r.z * fe.y, r.z * fe.x - r.x * fe.z, r.x * fe.y - r.y * fe.x};
  const double force_scale = std::max(1e-12, norm3(fe));
  const double tol_force = 1e-9 * std::max(1.0, force_scale);
  const double tol_moment = 1e-9 * std::max(1.0, force_scale * (norm3(r) + d));

  const double along = mo.x * ux + mo.y * uy;
  if (std::abs(along) > tol_moment) {
    std::ostringstream why;
    why << label.str() << ": moment " << fmt(std::abs(along))
        << " N m about the cup line, which two point contacts cannot resist";
    if (std::abs(fe.z) > 1e-9 * force_scale) {
      // Where the force's line of action through the COM pierces the surface.
      const double qx = p.com_scs_m.x - p.com_scs_m.z * fe.x / fe.z;
      const double qy = p.com_scs_m.y - p.com_scs_m.z * fe.y / fe.z;
      const double beside = (qx - pose.x_m) * uy - (qy - pose.y_m) * ux;
      why << ": the line of action of its force through the COM meets the surface at (" << fmt(qx) << ", "
          << fmt(qy) << ") m, " << fmt(std::abs(beside)) << " m beside the cup line";
    } else {
      why << ": its force is parallel to the surface and not along the cup line";
    }
    why << " (the ring contact model can carry such a moment)";
    out.reason = why.str();
    out.reject_flags = kRejectMoment;
    return out;
  }

  const double k = g.friction / std::sqrt(2.0);
  const double wx = uy, wy = -ux;
  const double diff = -(2.0 / d) * (mo.x * wx + mo.y * wy);
  const double fz[2] = {-(fe.z + diff) / 2.0, -(fe.z - diff) / 2.0};
  const double sx = -fe.x, sy = -fe.y;
  const double tau = -2.0 * mo.z / d;
  const Affine a[2] = {{k, -k * fz[0]}, {k, -k * fz[1]}};

  // What sets the bound, as a code: the text is built only when asked for
  // (the searches evaluate thousands of poses without reading it).
  enum class Limit { nothing, lip_1, lip_2, friction };
  double best = 0.0;
  Limit limit = Limit::nothing;
  auto lower_bound = [&](double bound, Limit what) {
    if (bound > best) { best = bound; limit = what; }
  };
  for (int i = 0; i < 2; ++i) lower_bound(g.min_contact_force_n + fz[i], i == 0 ? Limit::lip_1 : Limit::lip_2);
  bool friction_ok = true;
  auto require_non_negative = [&](Affine e) {
    if (e.alpha > 0.0) {
      lower_bound(-e.beta / e.alpha, Limit::friction);
    } else if (e.beta < -tol_force) {
      friction_ok = false;
    }
  };
  // Candidates for the lower and upper ends of the box per axis.
  const double s[2] = {sx, sy};
  Affine lo[2][2], hi[2][2];
  for (int j = 0; j < 2; ++j) {
    lo[j][0] = Affine{0.0, s[j]} - 2.0 * a[0];
    lo[j][1] = Affine{0.0, -s[j]} - 2.0 * a[1];
    hi[j][0] = Affine{0.0, s[j]} + 2.0 * a[0];
    hi[j][1] = Affine{0.0, -s[j]} + 2.0 * a[1];
    for (int m = 0; m < 2; ++m)
      for (int q = 0; q < 2; ++q) require_non_negative(hi[j][q] - lo[j][m]);
  }
  // g(V) = ux V_y - uy V_x must reach tau from above and below.
  const double cy = ux, cx = -uy;
  const Affine (*max_y)[2] = cy >= 0.0 ? &hi[1] : &lo[1];
  const Affine (*max_x)[2] = cx >= 0.0 ? &hi[0] : &lo[0];
  const Affine (*min_y)[2] = cy >= 0.0 ? &lo[1] : &hi[1];
  const Affine (*min_x)[2] = cx >= 0.0 ? &lo[0] : &hi[0];
  for (int m = 0; m < 2; ++m) {
    for (int q = 0; q < 2; ++q) {
      require_non_negative(cy * (*max_y)[m] + cx * (*max_x)[q] - Affine{0.0, tau});
      require_non_negative(Affine{0.0, tau} - (cy * (*min_y)[m] + cx * (*min_x)[q]));
    }
  }
  if (!friction_ok) {
    std::ostringstream why;
    why << label.str() << ": with friction " << fmt(g.friction) << " the cups cannot carry its tangential force ("
        << fmt(std::hypot(fe.x, fe.y)) << " N) and torsion (" << fmt(std::abs(mo.z))
        << " N m about the surface normal) at any vacuum";
    out.reason = why.str();
    out.reject_flags = kRejectForce;
    return out;
  }
  out.feasible = true;
  out.force_min_n = best;
  if (explain) {
    switch (limit) {
      case Limit::nothing: out.limited_by = "nothing: the load pushes the object onto the cups"; break;
      case Limit::lip_1:
      case Limit::lip_2: {
        const std::string cup = std::to_string(limit == Limit::lip_1 ? 1 : 2);
        out.limited_by = g.min_contact_force_n > 0.0
                             ? "lip contact of cup " + cup + " (N >= N_min = " + fmt(g.min_contact_force_n) + " N)"
                             : "lip contact of cup " + cup + " (it would lift off: N >= 0)";
        break;
      }
      case Limit::friction: out.limited_by = "friction (the cups would slip; pyramid mu N / sqrt 2 per SCS axis)"; break;
    }
  }
  return out;
}

// The ring model at a fixed pose, one case. With D = N_1 - N_2 as a second
// unknown, N_1,2 = F_v + (F_ez +/- D)/2 and the lip moments only enter through
// their sums (the Minkowski sum of two centred boxes of half-widths k N_1 and
// k N_2 is the box of half-width k (N_1 + N_2)):
//   M_tot,xy = -M_o,xy - h D w        with |M_tot,x|, |M_tot,y| <= r (N_1 + N_2) / (2 sqrt 2)
//   u x (T_2 - T_1) in tau -/+ mu r (N_1 + N_2) / h   (torsion shared by friction and lip)
// plus the friction box of the point model. Every condition is affine in
// (F_v, D) with a non-negative F_v coefficient, so F_v,min(D) is the upper
// envelope of lines and the answer its minimum over the D interval allowed by
// the conditions that do not involve F_v: a convex piecewise-linear 1-D
// minimisation, done by bisection on the slope and finished exactly at the
// crossing of the two active lines.
struct Affine2 {
  double f = 0.0;  // coefficient of F_v
  double d = 0.0;  // coefficient of D
  double c = 0.0;
};
Affine2 operator+(Affine2 a, Affine2 b) { return {a.f + b.f, a.d + b.d, a.c + b.c}; }
Affine2 operator-(Affine2 a, Affine2 b) { return {a.f - b.f, a.d - b.d, a.c - b.c}; }
Affine2 operator*(double s, Affine2 a) { return {s * a.f, s * a.d, s * a.c}; }

struct Envelope {
  struct Line { double slope, intercept; int kind; };  // F_v >= slope D + intercept
  static constexpr int kNothingKind = 0;
  // At most 23 conditions per case (below); a fixed array keeps this
  // thousands-of-times-per-search evaluation free of allocations.
  struct Lines {
    std::array<Line, 32> items;
    std::size_t count = 0;
    void push_back(const Line& l) {
      if (count == items.size()) throw std::logic_error("ring envelope: more conditions than expected");
      items[count++] = l;
    }
    std::size_t size() const { return count; }
    const Line* begin() const { return items.data(); }
    const Line* end() const { return items.data() + count; }
  } lines;
  double d_lo = -std::numeric_limits<double>::infinity(), d_hi = std::numeric_limits<double>::infinity();
  bool consistent = true;
  int failed_kind = -1;

  void require(Affine2 e, int kind, double tol) {
    if (e.f > 0.0) {
      lines.push_back({-e.d / e.f, -e.c / e.f, kind});
    } else if (e.d > 0.0) {
      d_lo = std::max(d_lo, -e.c / e.d);
    } else if (e.d < 0.0) {
      d_hi = std::min(d_hi, -e.c / e.d);
    } else if (e.c < -tol) {
      consistent = false;
      failed_kind = kind;
    }
  }
  // The minimum of the envelope over [a, b] and the kind of its active line,
  // exactly: walk right from a along the active line, from breakpoint to
  // breakpoint (each step raises the active slope, so at most one step per
  // line), until the slope turns non-negative or b is reached.
  void minimise(double a, double b, double& value, int& kind) const {
    const Line flat{0.0, 0.0, kNothingKind};  // the implicit F_v >= 0 of at()
    auto better_right = [](const Line& x, const Line& y, double d) {  // x dominates just right of d
      const double vx = x.slope * d + x.intercept, vy = y.slope * d + y.intercept;
      const double tol = 1e-12 * std::max({1.0, std::abs(vx), std::abs(vy)});
      if (vx > vy + tol) return true;
      if (vy > vx + tol) return false;
      return x.slope > y.slope;
    };
    double d = a;
    Line cur = flat;
    for (const Line& l : lines)
      if (better_right(l, cur, d)) cur = l;
    for (std::size_t step = 0; step <= lines.size() && cur.slope < 0.0; ++step) {
      // The nearest point right of d where a steeper line overtakes cur.
      double next = std::numeric_limits<double>::infinity();
      for (const Line& l : lines) {
        if (l.slope <= cur.slope) continue;
        const double t = (cur.intercept - l.intercept) / (l.slope - cur.slope);
        if (t > d && t < next) next = t;
      }
      if (cur.slope < 0.0 && flat.slope > cur.slope) {
        const double t = (cur.intercept - flat.intercept) / (flat.slope - cur.slope);
        if (t > d && t < next) next = t;
      }
      if (!(next < b)) {
        d = b;
        break;
      }
      d = next;
      Line best = flat;
      for (const Line& l : lines)
        if (better_right(l, best, d)) best = l;
      if (best.slope <= cur.slope) break;  // round-off: no steeper line takes over
      cur = best;
    }
    double slope;
    at(std::min(std::max(d, a), b), value, slope, kind);
  }
  // (value, slope, kind) of the envelope at D.
  void at(double dd, double& value, double& slope, int& kind) const {
    value = 0.0; slope = 0.0; kind = 0;
    for (const Line& l : lines) {
      const double v = l.slope * dd + l.intercept;
      if (v > value) { value = v; slope = l.slope; kind = l.kind; }
    }
  }
};

enum : int { kNothing = 0, kLip1, kLip2, kTilt, kFriction };

CaseForce ring_case_exact(const GraspProblem& p, const LoadCase& lc, const SurfacePose& pose, const CaseName& label,
                          bool explain) {
  CaseForce out;
  const Gripper& g = p.gripper;
  const Vec3 fe = external_force_n(p, lc);
  const double ux = std::cos(pose.yaw_rad), uy = std::sin(pose.yaw_rad);
  const double h = 0.5 * g.cup_distance_m;
  const Vec3 r{p.com_scs_m.x - pose.x_m, p.com_scs_m.y - pose.y_m, p.com_scs_m.z};
  const Vec3 mo{r.y * fe.z - r.z * fe.y, r.z * fe.x - r.x * fe.z, r.x * fe.y - r.y * fe.x};
  const double tol = 1e-9 * std::max(1.0, norm3(fe));
  const double kf = g.friction / std::sqrt(2.0), kt = g.cup_radius_m / (2.0 * std::sqrt(2.0)),
               kz = g.friction * g.cup_radius_m;
  const Affine2 n1{1.0, 0.5, 0.5 * fe.z}, n2{1.0, -0.5, 0.5 * fe.z}, sum_n = n1 + n2;
  Envelope env;
  env.require(Affine2{1.0, 0.0, 0.0}, kNothing, tol);  // F_v >= 0
  env.require(n1 - Affine2{0.0, 0.0, g.min_contact_force_n}, kLip1, tol);
  env.require(n2 - Affine2{0.0, 0.0, g.min_contact_force_n}, kLip2, tol);
  // Lip moments: M_tot = -M_o,xy - h D w, w = (uy, -ux).
  const Affine2 mx{0.0, -h * uy, -mo.x}, my{0.0, h * ux, -mo.y};
  env.require(kt * sum_n - mx, kTilt, tol);
  env.require(kt * sum_n + mx, kTilt, tol);
  env.require(kt * sum_n - my, kTilt, tol);
  env.require(kt * sum_n + my, kTilt, tol);
  // Friction box for V = T_2 - T_1 and the torsion interval.
  const Affine2 a1 = kf * n1, a2 = kf * n2;
  const double s[2] = {-fe.x, -fe.y};
  Affine2 lo[2][2], hi[2][2];
  for (int j = 0; j < 2; ++j) {
    lo[j][0] = Affine2{0, 0, s[j]} - 2.0 * a1;
    lo[j][1] = Affine2{0, 0, -s[j]} - 2.0 * a2;
    hi[j][0] = Affine2{0, 0, s[j]} + 2.0 * a1;
    hi[j][1] = Affine2{0, 0, -s[j]} + 2.0 * a2;
    for (int m = 0; m < 2; ++m)
      for (int q = 0; q < 2; ++q) env.require(hi[j][q] - lo[j][m], kFriction, tol);
  }
  const Affine2 tau{0.0, 0.0, -mo.z / h};
  const Affine2 spread = (kz / h) * sum_n;
  const double cy = ux, cx = -uy;
  const Affine2(&max_y)[2] = cy >= 0.0 ? hi[1] : lo[1];
  const Affine2(&max_x)[2] = cx >= 0.0 ? hi[0] : lo[0];
  const Affine2(&min_y)[2] = cy >= 0.0 ? lo[1] : hi[1];
  const Affine2(&min_x)[2] = cx >= 0.0 ? lo[0] : hi[0];
  for (int m = 0; m < 2; ++m) {
    for (int q = 0; q < 2; ++q) {
      env.require(cy * max_y[m] + cx * max_x[q] - (tau - spread), kFriction, tol);
      env.require((tau + spread) - (cy * min_y[m] + cx * min_x[q]), kFriction, tol);
    }
  }
  const double d_tol = 1e-12 * std::max(1.0, std::abs(env.d_lo) + std::abs(env.d_hi));
  if (!env.consistent || env.d_lo > env.d_hi + d_tol) {
    std::ostringstream why;
    why << label.str() << ": with friction " << fmt(g.friction) << " the cups cannot carry its tangential force ("
        << fmt(std::hypot(fe.x, fe.y)) << " N) and torsion (" << fmt(std::abs(mo.z))
        << " N m about the surface normal) at any vacuum";
    out.reason = why.str();
    out.reject_flags = kRejectForce;
    return out;
  }
  // Bracket for D: the conditions bound it; an unbounded end is pushed out
  // until the envelope turns upwards beyond it (F_v,min(D) is convex, so the
  // minimum then lies inside).
  double span = 4.0 * (norm3(fe) + std::sqrt(mo.x * mo.x + mo.y * mo.y + mo.z * mo.z) / h +
                       g.min_contact_force_n) + 1.0;
  double left = std::isfinite(env.d_lo) ? env.d_lo : -span;
  double right = std::isfinite(env.d_hi) ? env.d_hi : span;
  if (left > right) std::swap(left, right);
  for (int grow = 0; grow < 200; ++grow) {
    double v, sl;
    int k;
    bool moved = false;
    env.at(left, v, sl, k);
    if (sl > 0.0 && !std::isfinite(env.d_lo)) { left -= span; moved = true; }
    env.at(right, v, sl, k);
    if (sl < 0.0 && !std::isfinite(env.d_hi)) { right += span; moved = true; }
    if (!moved) break;
    span *= 2.0;
  }
  double best_value = 0.0;
  int best_kind = kNothing;
  env.minimise(left, right, best_value, best_kind);
  out.feasible = true;
  out.force_min_n = best_value;
  if (!explain) return out;
  switch (best_kind) {
    case kLip1: case kLip2:
      out.limited_by = "lip contact of cup " + std::to_string(best_kind == kLip1 ? 1 : 2) + " (N >= N_min = " +
                       fmt(g.min_contact_force_n) + " N)";
      break;
    case kTilt: out.limited_by = "the lip's tilting moment (|M_x|, |M_y| <= r N / (2 sqrt 2))"; break;
    case kFriction: out.limited_by = "friction (the cups would slip; pyramid mu N / sqrt 2 per SCS axis, torsion mu r N)"; break;
    default: out.limited_by = "nothing: the load pushes the object onto the cups"; break;
  }
  return out;
}

CaseForce ring_or_clp_case(const GraspProblem& p, const LoadCase& lc, const SurfacePose& pose,
                           const CaseName& label, bool explain, LpBackend backend) {
  CaseForce out;
  detail::LpRequest rq;
  rq.problem = &p;
  rq.cases = {lc};
  rq.yaw_rad = pose.yaw_rad;
  rq.position = {pose.x_m, pose.y_m};
  auto solve = [&](const detail::LpRequest& request) {
    return backend == LpBackend::glpk ? detail::solve_glpk(request) : detail::solve_clp(request);
  };
  const detail::LpResult res = solve(rq);
  if (res.status == detail::LpStatus::optimal) {
    out.feasible = true;
    out.force_min_n = res.force_n;
    if (!explain) return out;
    // Which constraint sets it: relax friction and see whether F_v drops.
    rq.relax_friction = true;
    const detail::LpResult relaxed = solve(rq);
    const double tol = 1e-7 * std::max(1.0, res.force_n);
    if (res.force_n <= tol) {
      out.limited_by = "nothing: the load pushes the object onto the cups";
    } else if (relaxed.status == detail::LpStatus::optimal && relaxed.force_n < res.force_n - tol) {
      out.limited_by = "friction (the cups would slip; pyramid mu N / sqrt 2 per SCS axis)";
    } else {
      out.limited_by = p.gripper.contact_model == ContactModel::ring
                           ? "lip contact (N >= N_min with the ring's tilting moment)"
                           : "lip contact (N >= N_min)";
    }
    return out;
  }
  const Vec3 fe = external_force_n(p, lc);
  std::ostringstream why;
  if (p.gripper.contact_model == ContactModel::point) {
    why << label.str() << ": no cup forces balance it at this pose (moment about the cup line)";
    out.reject_flags = kRejectMoment;
  } else {
    why << label.str() << ": with friction " << fmt(p.gripper.friction)
        << " the cups cannot carry its tangential force (" << fmt(std::hypot(fe.x, fe.y))
        << " N) or torsion at any vacuum";
    out.reject_flags = kRejectForce;
  }
  out.reason = why.str();
  return out;
}

}  // namespace

FixedPoseForce min_vacuum_force(const GraspProblem& problem, const SurfacePose& pose, LpBackend backend,
                                bool explain) {
  FixedPoseForce out;
  const auto cases = effective_load_cases(problem);
  const bool closed = backend == LpBackend::closed_form || backend == LpBackend::automatic;
  const bool point = problem.gripper.contact_model == ContactModel::point;
  out.feasible = true;
  for (std::size_t k = 0; k < cases.size(); ++k) {
    const CaseName label{&problem, static_cast<int>(k)};
    CaseForce cf = !closed ? ring_or_clp_case(problem, cases[k], pose, label, explain, backend)
                   : point  ? point_case_closed_form(problem, cases[k], pose, label, explain)
                            : ring_case_exact(problem, cases[k], pose, label, explain);
    if (!cf.feasible) {
      if (out.feasible) {
        out.reason = cf.reason;
        out.reject_flags |= cf.reject_flags;
      }
      out.feasible = false;
    } else if (out.binding_case < 0 || cf.force_min_n > out.vacuum_force_min_n) {
      out.vacuum_force_min_n = cf.force_min_n;
      out.binding_case = static_cast<int>(k);
    }
    out.cases.push_back(std::move(cf));
  }
  if (!out.feasible) {
    out.binding_case = -1;
    out.vacuum_force_min_n = 0.0;
  }
  return out;
}

}  // namespace vacgrasp::grasp
