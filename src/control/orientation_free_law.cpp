#include "control/orientation_free_law.hpp"

#include "control/law_checks.hpp"

namespace flockbox {

OrientationFreeGains DefaultOrientationFreeGains() { return OrientationFreeGains{5.0, 2.0, 0.1}; }

namespace {

// The law up to its neighbours' speed term w = (1/N) Σ ∇²J_k o_kᵀ v_k, in which v and ω are affine.
// The law and its speed row share it, so both do the very same floating-point operations.
struct Prepared {
  bool done = false;  // the law returns `early` before w (no neighbours, invalid input)
  NominalCommand early;
  Mat2 H_inv;
  Vec2 g, o, o_perp;  // g = K_f e_io o_e
  double inv_n = 0.0, e_io = 0.0, mu_io = 0.0, mu_i = 0.0;
};

Prepared prepare(const LocalView& view, const OrientationFreeGains& gains, bool check_speeds) {
  Prepared p;
  p.done = true;
  if (!detail::view_finite(view, true, check_speeds) || !detail::finite(gains.K_f) ||
      !detail::finite(gains.d_star) || !(gains.d_o > 0.0) || !detail::finite(gains.d_o)) {
    p.early = detail::invalid_command();
    return p;
  }
  if (view.neighbors.empty()) {
    p.early.no_neighbors = true;
    return p;
  }
  const OwnMeasurement& s = view.self;
  const Mat2& H_io = s.hess_offset;
  const double det = H_io.determinant();
  if (!(std::abs(det) > 1e-14 * H_io.squaredNorm())) {
    p.early = detail::invalid_command();
    return p;
  }
  p.done = false;
  p.inv_n = 1.0 / static_cast<double>(view.neighbors.size());
  Vec2 m = Vec2::Zero();
  for (const NeighborMessage& nb : view.neighbors) m += nb.grad;
  m *= p.inv_n;
  const Vec2 diff = m - s.grad_offset;
  p.mu_io = diff.norm();
  const Vec2 o_e = p.mu_io > 0.0 ? Vec2(diff / p.mu_io) : Vec2(1.0, 0.0);  // atan2(0, 0) = 0
  p.e_io = p.mu_io - gains.d_star;
  p.mu_i = (m - s.grad).norm();
  p.H_inv = H_io.inverse();
  p.g = gains.K_f * p.e_io * o_e;
  p.o = heading(s.theta);
  p.o_perp = heading_perp_cw(s.theta);
  return p;
}

// v = o ṗ_io, ω = −o^⊥ ṗ_io / d_o for a given w; false if either is not finite.
bool finish(const Prepared& p, const Vec2& w, const OrientationFreeGains& gains, double& v, double& omega) {
  const Vec2 p_dot = p.H_inv * (p.g + w);
  v = p.o.dot(p_dot);
  omega = -p.o_perp.dot(p_dot) / gains.d_o;
  return std::isfinite(v) && std::isfinite(omega);
}

}  // namespace

NominalCommand orientation_free_law(const LocalView& view, const OrientationFreeGains& gains) {
  const Prepared p = prepare(view, gains, true);
  if (p.done) return p.early;
  Vec2 w = Vec2::Zero();  // (1/N) Σ ∇²J_k o_kᵀ v_k: the neighbours' centroid-gradient velocity
  for (const NeighborMessage& nb : view.neighbors) w += nb.hess * heading(nb.theta) * nb.v;
  w *= p.inv_n;
  NominalCommand c;
  if (!finish(p, w, gains, c.v, c.omega)) return detail::invalid_command();
  c.flock_err = std::abs(p.e_io);
  c.e_io = p.e_io;
  c.mu_io = p.mu_io;
  c.mu_i = p.mu_i;
  return c;
}

double orientation_free_speed_row(const LocalView& view, const OrientationFreeGains& gains, std::span<double> coef) {
  detail::start_speed_row(view, coef, "orientation_free_speed_row");
  const Prepared p = prepare(view, gains, false);
  if (p.done) return p.early.v;
  return detail::affine_speed_row(view.neighbors, p.inv_n, coef, [&](const Vec2& w) {
    double v = 0.0, omega = 0.0;
    return finish(p, w, gains, v, omega) ? v : 0.0;
  });
}

}  // namespace flockbox
