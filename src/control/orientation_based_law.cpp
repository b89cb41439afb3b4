#include "control/orientation_based_law.hpp"

#include "control/law_checks.hpp"

namespace flockbox {

OrientationBasedGains DefaultOrientationBasedGains() { return OrientationBasedGains{}; }

NominalCommand orientation_based_law(const LocalView& view, const OrientationBasedGains& gains) {
  if (!detail::view_finite(view, false) || !detail::finite(gains.k_fv) ||
      !detail::finite(gains.k_fomega) || !(gains.d_star > 0.0) || !detail::finite(gains.d_star)) {
    return detail::invalid_command();
  }
  NominalCommand c;
  if (view.neighbors.empty()) {
    c.no_neighbors = true;
    return c;
  }
  const OwnMeasurement& s = view.self;
  const Mat2& H = s.hess;
  const Vec2 o = heading(s.theta);
  const Vec2 o_perp = heading_perp_cw(s.theta);
  const double c_i = o.dot(H * o);  // ≤ −B < 0 in a strongly concave field
  if (!(std::abs(c_i) > 1e-12 * H.norm())) return detail::invalid_command();

  Mat2 S;
  S << 0.0, 1.0, -1.0, 0.0;
  const Mat2 Q = S * H * S;

  const double inv_n = 1.0 / static_cast<double>(view.neighbors.size());
  Vec2 m = Vec2::Zero();
  Vec2 w = Vec2::Zero();  // (1/N) Σ ∇²J_k o_kᵀ v_k
  for (const NeighborMessage& nb : view.neighbors) {
    m += nb.grad;
    w += nb.hess * heading(nb.theta) * nb.v;
  }
  m *= inv_n;
  w *= inv_n;

  const Vec2 mu_tilde = m - s.grad;
  const Vec2 e_tilde = mu_tilde - gains.d_star * o;
  // eq:ori_con_error_v and eq:ori_con_error_w; the neighbour sums are linear in w.
  c.v = gains.k_fv * e_tilde.dot(H * o) + o.dot(w) / c_i;
  c.omega = (-gains.k_fomega * e_tilde.dot(o_perp) + o_perp.dot(Q * w) / c_i) / gains.d_star;
  if (!std::isfinite(c.v) || !std::isfinite(c.omega)) return detail::invalid_command();

  c.flock_err = e_tilde.norm();
  c.mu_tilde = mu_tilde;
  c.e_tilde = e_tilde;
  return c;
}

}  // namespace flockbox
