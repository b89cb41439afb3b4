#pragma once
// Internal helpers shared by the control laws: input validation (docs/math.md: degenerate inputs never
// produce NaN silently).
#include <algorithm>
#include <cmath>
#include <span>
#include <stdexcept>
#include <string>

#include "control/local_view.hpp"

namespace flockbox::detail {

inline bool finite(double x) { return std::isfinite(x); }
inline bool finite(const Vec2& a) { return a.allFinite(); }
inline bool finite(const Mat2& a) { return a.allFinite(); }

/// Everything a follower law reads from the view is finite (the neighbours' v only if check_speeds).
inline bool view_finite(const LocalView& view, bool use_offset, bool check_speeds = true) {
  const OwnMeasurement& s = view.self;
  if (!finite(s.grad) || !finite(s.hess) || !finite(s.theta)) return false;
  if (use_offset && (!finite(s.grad_offset) || !finite(s.hess_offset))) return false;
  for (const NeighborMessage& nb : view.neighbors) {
    if (!finite(nb.grad) || !finite(nb.hess) || (check_speeds && !finite(nb.v)) || !finite(nb.theta)) return false;
  }
  return true;
}

/// A follower's implicit-speed row from its law's speed v(w), w = (1/N) Σ ∇²J_k o_kᵀ v_k (NaN-free: 0 when the
/// law would flag it): b = v(+0), the law at v = 0 (the sum is +0 exactly), coef_k = v(w_k) − b with
/// w_k = (+0 + ∇²J_k o_kᵀ)/N, the law at v = e_k (the other terms are ±0): probing the law, bit for bit.
/// coef (one per neighbour) zeroed; std::invalid_argument if it does not fit.
inline void start_speed_row(const LocalView& view, std::span<double> coef, const char* who) {
  if (coef.size() != view.neighbors.size())
    throw std::invalid_argument(std::string(who) + ": " + std::to_string(coef.size()) + " coefficients for " +
                                std::to_string(view.neighbors.size()) + " neighbours");
  std::fill(coef.begin(), coef.end(), 0.0);
}

template <class SpeedOf>
double affine_speed_row(std::span<const NeighborMessage> neighbors, double inv_n, std::span<double> coef,
                        const SpeedOf& speed_of) {
  const double b = speed_of(Vec2::Zero());
  for (std::size_t k = 0; k < coef.size(); ++k) {
    Vec2 w = Vec2::Zero();
    w += neighbors[k].hess * heading(neighbors[k].theta);
    w *= inv_n;
    coef[k] = speed_of(w) - b;
  }
  return b;
}

/// v = ω = 0 with the invalid flag set.
inline NominalCommand invalid_command() {
  NominalCommand c;
  c.invalid_input = true;
  return c;
}

}  // namespace flockbox::detail
