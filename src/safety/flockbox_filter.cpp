#include "safety/flockbox_filter.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "safety/zcbf.hpp"

namespace flockbox {
namespace {
constexpr double kSigmaTol = 1e-12;  // gradient units; round-off allowance on σ
}  // namespace

FlockboxFilter::FlockboxFilter(const SafetyParams& params) : p_(params) {
  std::ostringstream os;
  if (!(p_.dt > 0.0)) os << "dt=" << p_.dt << " <= 0; ";
  if (!(p_.lipschitz > 0.0)) os << "lipschitz=" << p_.lipschitz << " <= 0; ";
  if (!(p_.brake > 0.0) || !(p_.brake <= -p_.a_min) || !(p_.brake <= p_.a_max)) {
    os << "need 0 < brake <= min(-a_min, a_max), got brake=" << p_.brake << " a_min=" << p_.a_min
       << " a_max=" << p_.a_max << "; ";
  }
  if (!(p_.band_margin > 0.0)) os << "band_margin=" << p_.band_margin << " <= 0; ";
  if (!(p_.kappa > 0.0 && p_.kappa <= 1.0)) os << "kappa=" << p_.kappa << " not in (0, 1]; ";
  if (!(p_.r - p_.d_r - 2.0 * p_.band_margin > 0.0)) {
    os << "r - d_r - 2*band_margin = " << p_.r - p_.d_r - 2.0 * p_.band_margin << " <= 0; ";
  }
  if (!(p_.omega_min <= p_.omega_max)) os << "omega_min=" << p_.omega_min << " > omega_max=" << p_.omega_max << "; ";
  if (!os.str().empty()) throw std::invalid_argument("FlockboxFilter: " + os.str());
}

double FlockboxFilter::commitment(double v) const {
  const double s = std::abs(v);
  return s * s / (2.0 * p_.brake) + s * p_.dt;
}

double FlockboxFilter::next_cost(double v_next) const {
  const double s = std::abs(v_next);
  return s * s / (2.0 * p_.brake) + 2.0 * s * p_.dt;
}

double FlockboxFilter::speed_cap(double K) const {
  if (!(K >= 0.0)) return -1.0;
  // Root of s²/(2b) + 2 s dt = K, in the cancellation-free form 2bK / (2b dt + √(4b²dt² + 2bK)).
  const double bdt = 2.0 * p_.brake * p_.dt;
  const double den = bdt + std::sqrt(bdt * bdt + 2.0 * p_.brake * K);
  return den > 0.0 ? 2.0 * p_.brake * K / den : 0.0;
}

double FlockboxFilter::formation_cap() const {
  return p_.kappa * (p_.r - p_.d_r - 2.0 * p_.band_margin) / (2.0 * p_.lipschitz);
}

double FlockboxFilter::brake_accel(double v) const {
  if (!std::isfinite(v) || v == 0.0) return 0.0;
  return -std::copysign(std::min(p_.brake, std::abs(v) / p_.dt), v);
}

FilterResult FlockboxFilter::filter(const LocalView& view, double v_nom, double omega_nom,
                                    FlockboxFilterState& state) const {
  FilterResult res;
  const auto& self = view.self;
  const double v = self.v;
  const double omega_zero = std::clamp(0.0, p_.omega_min, p_.omega_max);
  bool finite = self.grad.allFinite() && std::isfinite(v) && std::isfinite(v_nom) && std::isfinite(omega_nom) &&
                std::isfinite(self.theta);
  for (const auto& nb : view.neighbors) {
    finite = finite && nb.grad.allFinite() && std::isfinite(nb.v) && nb.rel_pos.allFinite() && std::isfinite(nb.theta);
  }
  if (!finite) {
    res.nan_input = true;
    res.status = QpStatus::kInvalidInput;
    res.a = brake_accel(v);
    res.omega = omega_zero;
    return res;
  }
  if (std::abs(v) < p_.hold_speed) res.degenerate_speed = 1;

  const double L = p_.lipschitz;
  const double delta = p_.band_margin;
  const double c_i = commitment(v);
  const ZcbfParams zp{p_.r, p_.d_r, p_.epsilon};

  // Adopted edges that left the view cannot be protected any more: forget them, and count.
  std::vector<int> adopted_next;
  adopted_next.reserve(view.neighbors.size());
  for (int id : state.adopted) {
    const bool present = std::any_of(view.neighbors.begin(), view.neighbors.end(),
                                     [id](const NeighborMessage& nb) { return nb.id == id; });
    if (present) adopted_next.push_back(id);
    else ++res.adopted_lost;
  }

  double v_cap = speed_cap(formation_cap());
  int binding = -1;  // index of the edge giving the tightest cap (−1: formation cap)
  res.neighbors.resize(view.neighbors.size());
  res.min_h = view.neighbors.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < view.neighbors.size(); ++j) {
    const NeighborMessage& nb = view.neighbors[j];
    NeighborSafetyTerms& n = res.neighbors[j];
    const ZcbfTerms t = inter_agent_zcbf(self, nb, zp);  // reporting only
    n.id = nb.id;
    n.h = t.h;
    n.lf = t.Lf;
    n.lg_a = t.Lg_a;
    n.lg_w = t.Lg_omega;
    n.zcbf_flag = t.flag;
    if (t.flag & (kZcbfCoincident | kZcbfMuZero)) ++res.coincident;
    res.min_h = std::min(res.min_h, t.h);

    // Shared data only: μ (symmetric bitwise: ‖a − b‖ = ‖b − a‖) and the two speeds.
    const double mu = (nb.grad - self.grad).norm();
    const double csum = c_i + commitment(nb.v);
    n.mu = mu;
    n.sigma_lo = (mu - p_.d_r - delta) - L * csum;
    n.sigma_up = (p_.r - delta - mu) - L * csum;
    const bool was = std::binary_search(adopted_next.begin(), adopted_next.end(), nb.id);
    n.adopted = was || !state.initialized || n.sigma_up >= 0.0;
    if (n.adopted && !was) adopted_next.insert(std::lower_bound(adopted_next.begin(), adopted_next.end(), nb.id), nb.id);
    if (!n.adopted) ++res.tentative;

    const double sigma = n.adopted ? std::min(n.sigma_lo, n.sigma_up) : n.sigma_lo;
    // The filter drives σ to exactly 0 (v' = v_cap), so round-off leaves σ ≈ −1e-17: treat
    // |σ| ≤ kSigmaTol as 0 (v_cap ≥ 0, braking stays feasible); δ absorbs the accumulated round-off.
    double K = c_i + sigma / (2.0 * L);
    if (sigma < -kSigmaTol) ++res.band_edge;
    else if (K < 0.0) K = 0.0;
    n.v_cap = speed_cap(K);
    if (n.v_cap < v_cap) {
      v_cap = n.v_cap;
      binding = static_cast<int>(j);
    }
  }
  state.adopted = std::move(adopted_next);
  state.initialized = true;

  const double a_nom = p_.k_a * (v_nom - v);
  res.omega = std::clamp(omega_nom, p_.omega_min, p_.omega_max);
  // |v + a dt| ≤ v_cap ∩ box.
  const double lo = std::max(p_.a_min, (-v_cap - v) / p_.dt);
  const double hi = std::min(p_.a_max, (v_cap - v) / p_.dt);
  if (v_cap < 0.0 || lo > hi) {
    // Only when an invariant was already violated (assumptions broken) or by round-off at σ ≈ 0:
    // brake, which is the best available choice for every row at once.
    res.infeasible = true;
    res.status = QpStatus::kInfeasible;
    res.a = brake_accel(v);
    res.omega = omega_zero;
    return res;
  }
  res.a = std::clamp(a_nom, lo, hi);
  const bool clipped_by_band = (a_nom > hi && hi < p_.a_max) || (a_nom < lo && lo > p_.a_min);
  if (clipped_by_band) {
    res.active_rows = 1;
    if (binding >= 0) {
      const double tight = res.neighbors[binding].v_cap;
      for (auto& n : res.neighbors) {
        if (n.v_cap <= tight * (1.0 + 1e-12) + 1e-15) n.active = true;
      }
      res.active_rows = 0;
      for (const auto& n : res.neighbors) res.active_rows += n.active ? 1 : 0;
      // Lemma lemma:equil: the band, not the input box, holds the agent at v ≈ 0 against its nominal.
      res.band_conflict = tight <= p_.hold_speed && std::abs(v_nom) > p_.hold_speed;
    }
  }
  return res;
}

}  // namespace flockbox
