#include "safety/paper_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "safety/braking_envelope.hpp"
#include "safety/cbf_qp_solve.hpp"

namespace flockbox {
namespace {

bool view_finite(const LocalView& view, double v_nom, double omega_nom) {
  const auto& s = view.self;
  if (!s.grad.allFinite() || !s.hess.allFinite() || !std::isfinite(s.theta) || !std::isfinite(s.v) ||
      !std::isfinite(v_nom) || !std::isfinite(omega_nom)) {
    return false;
  }
  for (const auto& nb : view.neighbors) {
    if (!nb.grad.allFinite() || !nb.hess.allFinite() || !nb.rel_pos.allFinite() || !std::isfinite(nb.v) ||
        !std::isfinite(nb.theta)) {
      return false;
    }
  }
  return true;
}

bool rows_finite(std::span<const CbfRow> rows) {
  for (const CbfRow& r : rows) {
    if (!std::isfinite(r.c) || !r.g.allFinite() || !std::isfinite(r.alpha) || !std::isfinite(r.gamma_ref) ||
        !std::isfinite(r.gamma_max))
      return false;
  }
  return true;
}

}  // namespace

double alpha_of(const SafetyParams& p, double h) {
  return p.alpha_kind == AlphaKind::kCubic ? p.alpha_gain * h * h * h : p.alpha_gain * h;
}

PaperFilter::PaperFilter(const SafetyParams& params, QpSolveFn solve) : p_(params), solve_(std::move(solve)) {
  std::ostringstream os;
  if (!solve_) os << "empty QP solver; ";
  if (!(p_.a_min <= p_.a_max)) os << "a_min=" << p_.a_min << " > a_max=" << p_.a_max << "; ";
  if (!(p_.omega_min <= p_.omega_max)) os << "omega_min=" << p_.omega_min << " > omega_max=" << p_.omega_max << "; ";
  if (!(p_.dt > 0.0)) os << "dt=" << p_.dt << " <= 0; ";
  if (!(p_.r > p_.d_r)) os << "r=" << p_.r << " <= d_r=" << p_.d_r << "; ";
  if (!(p_.brake > 0.0) || !(p_.brake <= -p_.a_min) || !(p_.brake <= p_.a_max))
    os << "need 0 < brake <= min(-a_min, a_max), got brake=" << p_.brake << " a_min=" << p_.a_min << " a_max=" << p_.a_max << "; ";
  if (!(p_.alpha_gain >= 0.0) || !(p_.gamma_ref >= 0.0) || !(p_.gamma_max >= 0.0) || !(p_.k_a >= 0.0)) {
    os << "negative alpha_gain/gamma_ref/gamma_max/k_a (" << p_.alpha_gain << ", " << p_.gamma_ref << ", "
       << p_.gamma_max << ", " << p_.k_a << "); ";
  }
  if (!os.str().empty()) throw std::invalid_argument("PaperFilter: " + os.str());
}

PaperFilter::PaperFilter(const SafetyParams& params, QpBackend backend)
    : PaperFilter(params, [backend](const CbfQpProblem& p) { return solve_cbf_qp(p, backend); }) {}

// The defined fallback: the braking envelope's brake, a_b = −sign(v) min(b, |v|/dt) (0 for non-finite v).
double PaperFilter::brake_accel(double v) const { return BrakingEnvelope(p_.brake, p_.dt).brake_accel(v); }

std::vector<CbfRow> PaperFilter::build_rows(const LocalView& view, std::vector<ZcbfTerms>* terms) const {
  const ZcbfParams zp{p_.r, p_.d_r, p_.epsilon};
  std::vector<CbfRow> rows;
  rows.reserve(view.neighbors.size());
  if (terms) terms->clear();
  for (const auto& nb : view.neighbors) {
    const ZcbfTerms t = inter_agent_zcbf(view.self, nb, zp);
    CbfRow row;
    row.c = t.Lf;
    row.g = Vec2(t.Lg_a, t.Lg_omega);
    row.alpha = alpha_of(p_, t.h);
    row.gamma_ref = p_.gamma_ref;
    row.gamma_max = p_.gamma_max;
    rows.push_back(row);
    if (terms) terms->push_back(t);
  }
  return rows;
}

FilterResult PaperFilter::filter(const LocalView& view, double v_nom, double omega_nom) const {
  return filter(view, v_nom, omega_nom, std::span<const CbfRow>{}, nullptr);
}

FilterResult PaperFilter::filter(const LocalView& view, double v_nom, double omega_nom,
                                 std::span<const CbfRow> extra_rows, std::vector<double>* extra_gamma) const {
  if (extra_gamma) extra_gamma->assign(extra_rows.size(), 0.0);
  FilterResult res;
  const double v = view.self.v;
  auto brake = [&](QpStatus st) {
    res.a = brake_accel(v);
    res.omega = std::clamp(0.0, p_.omega_min, p_.omega_max);
    res.status = st;
  };
  if (!view_finite(view, v_nom, omega_nom) || !rows_finite(extra_rows)) {
    res.nan_input = true;
    brake(QpStatus::kInvalidInput);
    return res;
  }
  if (std::abs(v) < p_.hold_speed) res.degenerate_speed = 1;

  std::vector<ZcbfTerms> terms;
  std::vector<CbfRow> rows = build_rows(view, &terms);
  const std::size_t n_nb = rows.size();  // neighbour rows first, then the extra rows
  res.neighbors.resize(n_nb);
  res.min_h = rows.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < n_nb; ++j) {
    const ZcbfTerms& t = terms[j];
    NeighborSafetyTerms& n = res.neighbors[j];
    n.id = view.neighbors[j].id;
    n.h = t.h;
    n.lf = t.Lf;
    n.lg_a = t.Lg_a;
    n.lg_w = t.Lg_omega;
    n.mu = t.mu;
    n.zcbf_flag = t.flag;
    if (t.flag & (kZcbfCoincident | kZcbfMuZero)) ++res.coincident;
    if (t.h <= 0.0) ++res.band_edge;
    res.min_h = std::min(res.min_h, t.h);
  }
  rows.insert(rows.end(), extra_rows.begin(), extra_rows.end());
  if (rows.size() > static_cast<std::size_t>(kMaxQpRows)) {
    res.infeasible = true;
    brake(QpStatus::kInvalidInput);
    return res;
  }

  CbfQpProblem prob;
  prob.u_nom = Vec2(p_.k_a * (v_nom - v), omega_nom);
  prob.lo = Vec2(p_.a_min, p_.omega_min);
  prob.hi = Vec2(p_.a_max, p_.omega_max);
  prob.rows = std::span<const CbfRow>(rows.data(), rows.size());
  const CbfQpSolution sol = solve_(prob);
  res.iterations = sol.iterations;
  res.active_rows = sol.active_rows;
  if (sol.status == QpStatus::kInfeasible || sol.status == QpStatus::kInvalidInput || !sol.u.allFinite()) {
    res.infeasible = true;
    brake(sol.status == QpStatus::kOptimal ? QpStatus::kInvalidInput : sol.status);
    return res;
  }
  res.status = sol.status;
  Vec2 u(std::clamp(sol.u.x(), p_.a_min, p_.a_max), std::clamp(sol.u.y(), p_.omega_min, p_.omega_max));
  if (extra_gamma)
    for (std::size_t k = 0; k < extra_rows.size(); ++k) (*extra_gamma)[k] = sol.gamma[n_nb + k];
  for (std::size_t j = 0; j < n_nb; ++j) {
    const CbfRow& row = rows[j];
    NeighborSafetyTerms& n = res.neighbors[j];
    n.gamma = sol.gamma[j];
    const double slack = row.c + row.g.dot(u) + row.alpha * n.gamma;
    n.active = std::abs(slack) <= 1e-9 * (1.0 + std::abs(row.c) + row.g.norm() + std::abs(row.alpha * n.gamma));
  }

  if (p_.dt_guard && n_nb > 0) {
    // Predicted pair value after one step, first order, with the neighbour's drift share and its
    // input share taken as 0: φ_j(u) = h_j + dt (Lf_i + Lf_j + Lg_i u). Require φ_j ≥ h_j/2 by
    // moving u toward u_safe: u(λ) = u_safe + λ (u* − u_safe), largest λ ∈ [0, 1].
    // u_safe = [a_min, ω_s] (Lg_a = −Dεe^{−P} < 0 in the band: maximal braking raises every row),
    // ω_s ∈ {ω_min, 0, ω_max} maximising min_j (φ_j − h_j/2) (ties: the earlier, 0 first).
    const ZcbfParams zp{p_.r, p_.d_r, p_.epsilon};
    std::vector<double> drift(n_nb), target(n_nb);
    for (std::size_t j = 0; j < n_nb; ++j) {
      drift[j] = rows[j].c + inter_agent_zcbf_neighbor_drift(view.self, view.neighbors[j], zp);
      target[j] = 0.5 * terms[j].h;
    }
    auto phi = [&](std::size_t j, const Vec2& w) { return terms[j].h + p_.dt * (drift[j] + rows[j].g.dot(w)); };
    Vec2 u_safe(p_.a_min, std::clamp(0.0, p_.omega_min, p_.omega_max));
    double best = -std::numeric_limits<double>::infinity();
    for (const double w : {std::clamp(0.0, p_.omega_min, p_.omega_max), p_.omega_min, p_.omega_max}) {
      double worst = std::numeric_limits<double>::infinity();
      for (std::size_t j = 0; j < n_nb; ++j) {
        if (terms[j].h > 0.0) worst = std::min(worst, phi(j, Vec2(p_.a_min, w)) - target[j]);
      }
      if (worst > best) {
        best = worst;
        u_safe.y() = w;
      }
    }
    double lambda = 1.0;
    for (std::size_t j = 0; j < n_nb; ++j) {
      if (!(terms[j].h > 0.0)) continue;
      const double phi1 = phi(j, u);
      const double phi0 = phi(j, u_safe);
      if (phi1 >= target[j]) continue;
      if (phi0 < target[j]) {
        lambda = 0.0;
        continue;
      }
      lambda = std::min(lambda, (phi0 - target[j]) / (phi0 - phi1));
    }
    if (lambda < 1.0) {
      u = u_safe + lambda * (u - u_safe);
      res.dt_guard_scaled = true;
    }
  }
  res.a = u.x();
  res.omega = u.y();
  return res;
}

}  // namespace flockbox
