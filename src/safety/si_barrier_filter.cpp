#include "safety/si_barrier_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "safety/braking_envelope.hpp"
#include "safety/cbf_qp_solve.hpp"
#include "safety/obstacle_guard.hpp"
#include "safety/paper_filter.hpp"
#include "safety/zcbf_trace.hpp"

namespace flockbox {
namespace {

// A hard row c + g·u ≥ 0 in the contract's form (α = 0: γ has no effect; γ_ref = 0 keeps γ* = 0).
CbfRow hard_row(double c, double g_a, double g_w) {
  CbfRow r;
  r.c = c;
  r.g = Vec2(g_a, g_w);
  r.alpha = 0.0;
  r.gamma_ref = 0.0;
  return r;
}


}  // namespace

SiBarrierFilter::SiBarrierFilter(const SafetyParams& params, QpBackend backend, const SiBarrierParams& si)
    : p_(params), backend_(backend), l_(si.projection) {
  d_lo_ = p_.d_r + 2.0 * p_.lipschitz * l_;
  d_up_ = p_.r - 2.0 * p_.lipschitz * l_;
  std::ostringstream os;
  if (!(p_.dt > 0.0)) os << "dt=" << p_.dt << " <= 0; ";
  if (!(l_ > 0.0) || !std::isfinite(l_)) os << "projection l=" << l_ << " must be finite and > 0; ";
  if (!(p_.lipschitz > 0.0)) os << "lipschitz=" << p_.lipschitz << " <= 0; ";
  if (!(p_.a_min < 0.0 && p_.a_max > 0.0)) os << "need a_min < 0 < a_max, got " << p_.a_min << ", " << p_.a_max << "; ";
  if (!(p_.omega_min <= 0.0 && p_.omega_max >= 0.0))
    os << "need omega_min <= 0 <= omega_max, got " << p_.omega_min << ", " << p_.omega_max << "; ";
  if (!(p_.brake > 0.0 && p_.brake <= std::min(-p_.a_min, p_.a_max))) os << "brake=" << p_.brake << " not in (0, min(-a_min, a_max)]; ";
  if (!(d_lo_ < d_up_))
    os << "look-ahead band empty: d_r + 2*L*l = " << d_lo_ << " >= r - 2*L*l = " << d_up_ << " (L=" << p_.lipschitz
       << ", l=" << l_ << "); ";
  if (!os.str().empty()) throw std::invalid_argument("SiBarrierFilter: " + os.str());
}

bool SiBarrierFilter::lower_row(const Vec2& x) const { return x.norm() < 0.5 * (d_lo_ + d_up_); }

std::vector<CbfRow> SiBarrierFilter::rows(const AgentSafetyInput& in) const {
  const auto& self = in.view.self;
  const Vec2 o = heading(self.theta), on = perp_ccw(o);
  const double v = self.v, dt = p_.dt;
  const Vec2 g_i = self.grad + l_ * (self.hess * o);
  std::vector<CbfRow> out;
  out.reserve(in.view.neighbors.size() + in.obstacles.size());
  for (const NeighborMessage& nb : in.view.neighbors) {
    const Vec2 g_j = nb.grad + l_ * (nb.hess * heading(nb.theta));
    const Vec2 x = g_j - g_i;
    const Vec2 q = self.hess * x;  // ∇²J symmetric: xᵀ∇²J_i ż = qᵀż
    const double qo = q.dot(o), qn = q.dot(on);
    // The nearer band edge only (one row per neighbour, so up to kMaxQpRows neighbours fit).
    if (lower_row(x)) {
      // Half of ḣ_lo + α(h_lo) ≥ 0: −2 qᵀż_i + α(h_lo)/2 ≥ 0.
      const double h_lo = x.squaredNorm() - d_lo_ * d_lo_;
      out.push_back(hard_row(-2.0 * qo * v + 0.5 * alpha_of(p_, h_lo), -2.0 * qo * dt, -2.0 * qn * l_));
    } else {
      // Half of ḣ_up + α(h_up) ≥ 0: +2 qᵀż_i + α(h_up)/2 ≥ 0.
      const double h_up = d_up_ * d_up_ - x.squaredNorm();
      out.push_back(hard_row(2.0 * qo * v + 0.5 * alpha_of(p_, h_up), 2.0 * qo * dt, 2.0 * qn * l_));
    }
  }
  if (in.guard) {
    const double keep = in.guard->agent_radius() + in.guard->cap_params().margin + l_;
    const Vec2 z = in.position + l_ * o;
    // Nearest obstacles first, as many as the solvers still hold.
    const std::size_t room = out.size() < static_cast<std::size_t>(kMaxQpRows) ? kMaxQpRows - out.size() : 0;
    for (const SensedObstacle& ob : in.obstacles.first(std::min(room, in.obstacles.size()))) {
      const Vec2 d = z - ob.closest_point;
      const double h = d.squaredNorm() - keep * keep;
      const double dz_o = d.dot(o), dz_n = d.dot(on);
      out.push_back(hard_row(2.0 * dz_o * v + alpha_of(p_, h), 2.0 * dz_o * dt, 2.0 * dz_n * l_));
    }
  }
  return out;
}

void SiBarrierFilter::filter(const AgentSafetyInput& in, FilterResult& out) {
  const auto& self = in.view.self;
  const double v = self.v;
  const BrakingEnvelope env(p_.brake, p_.dt);
  const double omega_zero = std::clamp(0.0, p_.omega_min, p_.omega_max);
  auto brake = [&](QpStatus st) {
    out.a = env.brake_accel(v);
    out.omega = omega_zero;
    out.status = st;
  };
  if (!agent_input_finite(in)) {
    out.nan_input = true;
    brake(QpStatus::kInvalidInput);
    return;
  }
  if (std::abs(v) < p_.hold_speed) out.degenerate_speed = 1;
  // Trace terms: the paper's ZCBF of each edge (h ≤ 0 ⇔ μ outside (d_r, r)), same meaning for every filter.
  const ZcbfParams zp{p_.r, p_.d_r, p_.epsilon};
  record_zcbf_terms(in.view, zp, out, true, in.trace_terms);
  std::vector<CbfRow> rows = this->rows(in);
  if (rows.size() > static_cast<std::size_t>(kMaxQpRows)) {
    out.infeasible = true;
    brake(QpStatus::kInvalidInput);
    return;
  }
  // Scaled variables w = (a, κ ω), κ = l/dt: ½‖w − w_nom‖² = ½‖ż − ż_nom‖²/dt².
  const double kappa = l_ / p_.dt;
  for (CbfRow& r : rows) r.g.y() /= kappa;
  CbfQpProblem prob;
  prob.u_nom = Vec2(p_.k_a * (in.v_nom - v), kappa * in.omega_nom);
  prob.lo = Vec2(p_.a_min, kappa * p_.omega_min);
  prob.hi = Vec2(p_.a_max, kappa * p_.omega_max);
  prob.rows = rows;
  const CbfQpSolution sol = solve_cbf_qp(prob, backend_);
  out.iterations = sol.iterations;
  out.active_rows = sol.active_rows;
  if (sol.status == QpStatus::kInfeasible || sol.status == QpStatus::kInvalidInput || !sol.u.allFinite()) {
    out.infeasible = true;
    brake(sol.status == QpStatus::kOptimal ? QpStatus::kInvalidInput : sol.status);
    return;
  }
  out.status = sol.status;
  const Vec2 w(std::clamp(sol.u.x(), prob.lo.x(), prob.hi.x()), std::clamp(sol.u.y(), prob.lo.y(), prob.hi.y()));
  for (std::size_t k = 0; k < in.view.neighbors.size(); ++k) {
    const CbfRow& r = rows[k];
    out.neighbors[k].active = r.c + r.g.dot(w) <= 1e-9 * (1.0 + std::abs(r.c) + r.g.norm());
  }
  out.a = w.x();
  out.omega = std::clamp(w.y() / kappa, p_.omega_min, p_.omega_max);
}

std::unique_ptr<SafetyFilter> make_si_barrier_safety_filter(const SafetyFilterDef& def) {
  return std::make_unique<SiBarrierFilter>(def.params, def.qp);
}

}  // namespace flockbox
