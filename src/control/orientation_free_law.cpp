#include "control/orientation_free_law.hpp"

#include "control/law_checks.hpp"

namespace flockbox {

OrientationFreeGains DefaultOrientationFreeGains() { return OrientationFreeGains{5.0, 2.0, 0.1}; }

NominalCommand orientation_free_law(const LocalView& view, const OrientationFreeGains& gains) {
  if (!detail::view_finite(view, true) || !detail::finite(gains.K_f) ||
      !detail::finite(gains.d_star) || !(gains.d_o > 0.0) || !detail::finite(gains.d_o)) {
    return detail::invalid_command();
  }
  NominalCommand c;
  if (view.neighbors.empty()) {
    c.no_neighbors = true;
    return c;
  }
  const OwnMeasurement& s = view.self;
  const Mat2& H_io = s.hess_offset;
  const double det = H_io.determinant();
  if (!(std::abs(det) > 1e-14 * H_io.squaredNorm())) return detail::invalid_command();

  const double inv_n = 1.0 / static_cast<double>(view.neighbors.size());
  Vec2 m = Vec2::Zero();
  Vec2 w = Vec2::Zero();  // (1/N) Σ ∇²J_k o_kᵀ v_k: the neighbours' centroid-gradient velocity
  for (const NeighborMessage& nb : view.neighbors) {
    m += nb.grad;
    w += nb.hess * heading(nb.theta) * nb.v;
  }
  m *= inv_n;
  w *= inv_n;

  const Vec2 diff = m - s.grad_offset;
  const double mu_io = diff.norm();
  const Vec2 o_e = mu_io > 0.0 ? Vec2(diff / mu_io) : Vec2(1.0, 0.0);  // atan2(0, 0) = 0
  const double e_io = mu_io - gains.d_star;

  const Vec2 p_dot = H_io.inverse() * (gains.K_f * e_io * o_e + w);
  c.v = heading(s.theta).dot(p_dot);
  c.omega = -heading_perp_cw(s.theta).dot(p_dot) / gains.d_o;
  if (!std::isfinite(c.v) || !std::isfinite(c.omega)) return detail::invalid_command();

  c.flock_err = std::abs(e_io);
  c.e_io = e_io;
  c.mu_io = mu_io;
  c.mu_i = (m - s.grad).norm();
  return c;
}

}  // namespace flockbox
