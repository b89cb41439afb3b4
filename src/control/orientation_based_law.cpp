#include "control/orientation_based_law.hpp"

#include "control/law_checks.hpp"

namespace flockbox {

OrientationBasedGains DefaultOrientationBasedGains() { return OrientationBasedGains{}; }

namespace {

// The law up to its neighbours' speed term w = (1/N) Σ ∇²J_k o_kᵀ v_k, in which v and ω are affine.
// The law and its speed row share it, so both do the very same floating-point operations.
struct Prepared {
  bool done = false;  // the law returns `early` before w (no neighbours, invalid input)
  NominalCommand early;
  Vec2 o, o_perp, mu_tilde, e_tilde;
  Mat2 Q;
  double c_i = 0.0, inv_n = 0.0, v_base = 0.0, omega_base = 0.0;
};

Prepared prepare(const LocalView& view, const OrientationBasedGains& gains, bool check_speeds) {
  Prepared p;
  p.done = true;
  if (!detail::view_finite(view, false, check_speeds) || !detail::finite(gains.k_fv) ||
      !detail::finite(gains.k_fomega) || !(gains.d_star > 0.0) || !detail::finite(gains.d_star)) {
    p.early = detail::invalid_command();
    return p;
  }
  if (view.neighbors.empty()) {
    p.early.no_neighbors = true;
    return p;
  }
  const OwnMeasurement& s = view.self;
  const Mat2& H = s.hess;
  p.o = heading(s.theta);
  p.o_perp = heading_perp_cw(s.theta);
  p.c_i = p.o.dot(H * p.o);  // ≤ −B < 0 in a strongly concave field
  if (!(std::abs(p.c_i) > 1e-12 * H.norm())) {
    p.early = detail::invalid_command();
    return p;
  }
  p.done = false;
  Mat2 S;
  S << 0.0, 1.0, -1.0, 0.0;
  p.Q = S * H * S;
  p.inv_n = 1.0 / static_cast<double>(view.neighbors.size());
  Vec2 m = Vec2::Zero();
  for (const NeighborMessage& nb : view.neighbors) m += nb.grad;
  m *= p.inv_n;
  p.mu_tilde = m - s.grad;
  p.e_tilde = p.mu_tilde - gains.d_star * p.o;
  p.v_base = gains.k_fv * p.e_tilde.dot(H * p.o);
  p.omega_base = -gains.k_fomega * p.e_tilde.dot(p.o_perp);
  return p;
}

// eq:ori_con_error_v and eq:ori_con_error_w for a given w; false if either is not finite.
bool finish(const Prepared& p, const Vec2& w, const OrientationBasedGains& gains, double& v, double& omega) {
  v = p.v_base + p.o.dot(w) / p.c_i;
  omega = (p.omega_base + p.o_perp.dot(p.Q * w) / p.c_i) / gains.d_star;
  return std::isfinite(v) && std::isfinite(omega);
}

}  // namespace

NominalCommand orientation_based_law(const LocalView& view, const OrientationBasedGains& gains) {
  const Prepared p = prepare(view, gains, true);
  if (p.done) return p.early;
  Vec2 w = Vec2::Zero();  // (1/N) Σ ∇²J_k o_kᵀ v_k
  for (const NeighborMessage& nb : view.neighbors) w += nb.hess * heading(nb.theta) * nb.v;
  w *= p.inv_n;
  NominalCommand c;
  if (!finish(p, w, gains, c.v, c.omega)) return detail::invalid_command();
  c.flock_err = p.e_tilde.norm();
  c.mu_tilde = p.mu_tilde;
  c.e_tilde = p.e_tilde;
  return c;
}

double orientation_based_speed_row(const LocalView& view, const OrientationBasedGains& gains, std::span<double> coef) {
  detail::start_speed_row(view, coef, "orientation_based_speed_row");
  const Prepared p = prepare(view, gains, false);
  if (p.done) return p.early.v;
  return detail::affine_speed_row(view.neighbors, p.inv_n, coef, [&](const Vec2& w) {
    double v = 0.0, omega = 0.0;
    return finish(p, w, gains, v, omega) ? v : 0.0;
  });
}

}  // namespace flockbox
