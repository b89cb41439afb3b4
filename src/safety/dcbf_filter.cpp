#include "safety/dcbf_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>
#include <stdexcept>

#include "safety/braking_envelope.hpp"
#include "safety/cbf_qp_solve.hpp"
#include "safety/obstacle_guard.hpp"
#include "safety/zcbf_trace.hpp"

namespace flockbox {
namespace {

constexpr int kMaxObstacleRows = 16;

CbfRow row(double c, double g_a, double g_w) {
  CbfRow r;
  r.c = c;
  r.g = Vec2(g_a, g_w);
  return r;
}


}  // namespace

DcbfFilter::DcbfFilter(const SafetyParams& params, QpBackend backend, const DcbfParams& dp)
    : p_(params), backend_(backend), d_(dp) {
  std::ostringstream os;
  if (!(p_.dt > 0.0)) os << "dt=" << p_.dt << " <= 0; ";
  if (!(d_.neighbors >= 1 && 2 * d_.neighbors + kMaxObstacleRows <= kMaxQpRows))
    os << "neighbors k=" << d_.neighbors << " not in [1, " << (kMaxQpRows - kMaxObstacleRows) / 2 << "]; ";
  if (!(d_.alpha > 0.0 && d_.alpha <= 1.0)) os << "alpha=" << d_.alpha << " not in (0, 1]; ";
  if (!(d_.slack_weight > 0.0) || !std::isfinite(d_.slack_weight)) os << "slack_weight=" << d_.slack_weight << " must be > 0; ";
  if (!(p_.a_min < 0.0 && p_.a_max > 0.0)) os << "need a_min < 0 < a_max, got " << p_.a_min << ", " << p_.a_max << "; ";
  if (!(p_.omega_min <= 0.0 && p_.omega_max >= 0.0))
    os << "need omega_min <= 0 <= omega_max, got " << p_.omega_min << ", " << p_.omega_max << "; ";
  if (!(p_.r - p_.band_margin > p_.d_r + p_.band_margin))
    os << "band empty: r - margin = " << p_.r - p_.band_margin << " <= d_r + margin = " << p_.d_r + p_.band_margin << "; ";
  if (!(p_.brake > 0.0 && p_.brake <= std::min(-p_.a_min, p_.a_max))) os << "brake=" << p_.brake << " not in (0, min(-a_min, a_max)]; ";
  if (!os.str().empty()) throw std::invalid_argument("DcbfFilter: " + os.str());
}

std::vector<int> DcbfFilter::constrained(const AgentSafetyInput& in) const {
  const auto& nbs = in.view.neighbors;
  std::vector<int> idx(nbs.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::vector<double> mu(nbs.size());
  for (std::size_t k = 0; k < nbs.size(); ++k) mu[k] = (nbs[k].grad - in.view.self.grad).norm();
  std::sort(idx.begin(), idx.end(), [&](int a, int b) {
    return mu[a] != mu[b] ? mu[a] < mu[b] : nbs[a].id < nbs[b].id;
  });
  if (idx.size() > static_cast<std::size_t>(d_.neighbors)) idx.resize(static_cast<std::size_t>(d_.neighbors));
  return idx;
}

std::vector<CbfRow> DcbfFilter::rows(const AgentSafetyInput& in) const {
  const auto& self = in.view.self;
  const Vec2 o = heading(self.theta), on = perp_ccw(o);
  const double v = self.v, dt = p_.dt, al = d_.alpha;
  // Δp_i(u) = dt v o + (dt² o) a + (v dt²/2 o') ω.
  const Vec2 dp0 = dt * v * o, dpa = dt * dt * o, dpw = 0.5 * v * dt * dt * on;
  const double lo = p_.d_r + p_.band_margin, up = p_.r - p_.band_margin;
  std::vector<CbfRow> out;
  for (const int k : constrained(in)) {
    const Vec2 x = in.view.neighbors[static_cast<std::size_t>(k)].grad - self.grad;
    const Vec2 q = self.hess * x;  // xᵀ∇²J_i Δp = qᵀΔp
    const double h_lo = x.squaredNorm() - lo * lo, h_up = up * up - x.squaredNorm();
    out.push_back(row(0.5 * al * h_lo - 2.0 * q.dot(dp0), -2.0 * q.dot(dpa), -2.0 * q.dot(dpw)));
    out.push_back(row(0.5 * al * h_up + 2.0 * q.dot(dp0), 2.0 * q.dot(dpa), 2.0 * q.dot(dpw)));
  }
  if (in.guard) {
    const double margin = in.guard->cap_params().margin;
    const std::size_t m = std::min<std::size_t>(in.obstacles.size(), kMaxObstacleRows);
    for (std::size_t k = 0; k < m; ++k) {
      const SensedObstacle& ob = in.obstacles[k];
      const Vec2 d = in.position - ob.closest_point;
      const double dist = d.norm();
      const Vec2 b = dist > 0.0 ? Vec2(d / dist) : Vec2(-o);
      // h_o = distance − margin (static obstacle): α h_o + bᵀΔp_i(u) ≥ 0, whole budget (the obstacle does not move).
      out.push_back(row(al * (ob.distance - margin) + b.dot(dp0), b.dot(dpa), b.dot(dpw)));
    }
  }
  return out;
}

void DcbfFilter::filter(const AgentSafetyInput& in, FilterResult& out) {
  const auto& self = in.view.self;
  const double v = self.v;
  const BrakingEnvelope env(p_.brake, p_.dt);
  auto brake = [&](QpStatus st) {
    out.a = env.brake_accel(v);
    out.omega = std::clamp(0.0, p_.omega_min, p_.omega_max);
    out.status = st;
  };
  if (!agent_input_finite(in)) {
    out.nan_input = true;
    brake(QpStatus::kInvalidInput);
    return;
  }
  if (std::abs(v) < p_.hold_speed) out.degenerate_speed = 1;
  const ZcbfParams zp{p_.r, p_.d_r, p_.epsilon};
  record_zcbf_terms(in.view, zp, out, true, in.trace_terms);
  const std::vector<int> idx = constrained(in);
  std::vector<CbfRow> rows = this->rows(in);
  for (CbfRow& r : rows) {  // slack: w (c + g u) + γ ≥ 0, ½γ² in the objective
    r.c *= d_.slack_weight;
    r.g *= d_.slack_weight;
    r.alpha = 1.0;
    r.gamma_ref = 0.0;
  }
  CbfQpProblem prob;
  prob.u_nom = Vec2(p_.k_a * (in.v_nom - v), in.omega_nom);
  prob.lo = Vec2(p_.a_min, p_.omega_min);
  prob.hi = Vec2(p_.a_max, p_.omega_max);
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
  for (std::size_t r = 0; r < rows.size(); ++r) out.slack = std::max(out.slack, sol.gamma[r] / d_.slack_weight);  // obstacle rows too
  const Vec2 u(std::clamp(sol.u.x(), p_.a_min, p_.a_max), std::clamp(sol.u.y(), p_.omega_min, p_.omega_max));
  // γ_ij: the larger slack of the pair's two rows (in row units / w: the violation s it allowed).
  for (std::size_t r = 0; r < idx.size(); ++r) {
    NeighborSafetyTerms& t = out.neighbors[static_cast<std::size_t>(idx[r])];
    t.gamma = std::max(sol.gamma[2 * r], sol.gamma[2 * r + 1]) / d_.slack_weight;
    t.active = sol.gamma[2 * r] > 0.0 || sol.gamma[2 * r + 1] > 0.0;
  }
  out.a = u.x();
  out.omega = u.y();
}

std::unique_ptr<SafetyFilter> make_dcbf_safety_filter(const SafetyFilterDef& def) {
  return std::make_unique<DcbfFilter>(def.params, def.qp);
}

}  // namespace flockbox
