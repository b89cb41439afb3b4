#include "safety/zcbf.hpp"

#include <cmath>

namespace flockbox {
namespace {

bool finite(const Vec2& v) { return std::isfinite(v.x()) && std::isfinite(v.y()); }
bool finite(const Mat2& m) { return m.allFinite(); }

ZcbfTerms non_finite() {
  ZcbfTerms t;
  t.h = -1.0;
  t.flag = kZcbfNonFinite;
  return t;
}

// Shared by both shares: "a" is the agent whose share is taken, "b" its neighbour; rel = p_b − p_a.
// derivatives = false: h, μ, D, P, d_ij and the flags only (the same operations, so the same bits).
ZcbfTerms compute(const Vec2& grad_a, const Mat2& hess_a, double theta_a, double v_a,
                  const Vec2& grad_b, double theta_b, double v_b, const Vec2& rel,
                  const ZcbfParams& prm, bool derivatives = true, const Vec2* o_a_known = nullptr,
                  const Vec2* o_b_known = nullptr) {
  if (!finite(grad_a) || !finite(hess_a) || !finite(grad_b) || !finite(rel) || !std::isfinite(theta_a) ||
      !std::isfinite(theta_b) || !std::isfinite(v_a) || !std::isfinite(v_b) || !std::isfinite(prm.r) ||
      !std::isfinite(prm.d_r) || !std::isfinite(prm.epsilon)) {
    return non_finite();
  }
  ZcbfTerms t;
  const Vec2 dg = grad_b - grad_a;
  t.mu = dg.norm();
  t.D = (prm.r - t.mu) * (t.mu - prm.d_r);
  t.d_ij = rel.norm();
  const Vec2 o_a = o_a_known ? *o_a_known : heading(theta_a);
  const Vec2 o_b = o_b_known ? *o_b_known : heading(theta_b);
  Vec2 b = Vec2::Zero();
  if (t.d_ij > kZcbfTinyDistance) {
    b = rel / t.d_ij;
  } else {
    t.flag |= kZcbfCoincident;
  }
  t.P_ij = o_a.dot(b) + prm.epsilon * v_a;
  t.P_ji = o_b.dot(-b) + prm.epsilon * v_b;
  const double e_ij = std::exp(-t.P_ij);
  const double e_ji = std::exp(-t.P_ji);
  t.h = t.D * (e_ij + e_ji);
  if (!(t.mu > prm.d_r && t.mu < prm.r)) t.flag |= kZcbfOutsideBand;
  if (!(t.mu > kZcbfTinyMu)) t.flag |= kZcbfMuZero;
  // Without the derivatives a non-finite Lf or Lg cannot void a finite h (it can only overflow there).
  if (!derivatives) return std::isfinite(t.h) ? t : non_finite();

  Mat2 proj_over_d = Mat2::Zero();  // (I − b bᵀ)/d
  if (t.d_ij > kZcbfTinyDistance) proj_over_d = (Mat2::Identity() - b * b.transpose()) / t.d_ij;
  Vec2 dmu_dp = Vec2::Zero();  // ∂μ/∂p_a = −(∇J_b − ∇J_a)ᵀ ∇²J_a / μ
  if (t.mu > kZcbfTinyMu) dmu_dp = -(hess_a.transpose() * dg) / t.mu;
  const double dD = prm.r + prm.d_r - 2.0 * t.mu;     // D′(μ)
  const Vec2 dPij_dp = -(proj_over_d.transpose() * o_a);  // −o_a (I − bbᵀ)/d
  const Vec2 dPji_dp = proj_over_d.transpose() * o_b;     //  o_b (I − bbᵀ)/d
  t.dh_dp = dD * (e_ij + e_ji) * dmu_dp - t.D * (e_ij * dPij_dp + e_ji * dPji_dp);
  t.Lf = t.dh_dp.dot(v_a * o_a);
  t.Lg_a = -t.D * prm.epsilon * e_ij;
  t.Lg_omega = -t.D * e_ij * Vec2(-std::sin(theta_a), std::cos(theta_a)).dot(b);
  if (!std::isfinite(t.h) || !std::isfinite(t.Lf) || !std::isfinite(t.Lg_a) || !std::isfinite(t.Lg_omega)) {
    return non_finite();
  }
  return t;
}

}  // namespace

ZcbfTerms inter_agent_zcbf(const OwnMeasurement& self, const NeighborMessage& nb, const ZcbfParams& prm) {
  return compute(self.grad, self.hess, self.theta, self.v, nb.grad, nb.theta, nb.v, nb.rel_pos, prm);
}

ZcbfTerms inter_agent_zcbf_barrier(const OwnMeasurement& self, const NeighborMessage& nb, const ZcbfParams& prm,
                                   const Vec2* o_self, const Vec2* o_nb) {
  return compute(self.grad, self.hess, self.theta, self.v, nb.grad, nb.theta, nb.v, nb.rel_pos, prm, false, o_self, o_nb);
}

double inter_agent_zcbf_neighbor_drift(const OwnMeasurement& self, const NeighborMessage& nb,
                                       const ZcbfParams& prm) {
  // h is symmetric in (i, j); j's share is the same formula with the roles swapped.
  return compute(nb.grad, nb.hess, nb.theta, nb.v, self.grad, self.theta, self.v, -nb.rel_pos, prm).Lf;
}

}  // namespace flockbox
