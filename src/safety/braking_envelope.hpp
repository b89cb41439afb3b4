#pragma once
// The braking envelope of one agent (docs/safety.md §flockbox): what it still travels if it brakes
// with ω = 0 from now on, in discrete time with step dt and braking deceleration b. Used by the
// flockbox edge certificates and by the obstacle cap (obstacle_rows.hpp); it is also the defined
// brake of every filter's fallback.
//   commitment  c(v)  = v²/(2b) + |v| dt      (bounds the backup's path: brake, ω = 0)
//   next cost   g(v') = v'²/(2b) + 2|v'| dt   (= c(v') + |v'| dt: the step plus the new commitment)
//   speed cap   v_cap(K) = max{|v'| : g(v') ≤ K}
//   brake       a_b(v) = −sign(v) min(b, |v|/dt)   (g(v + a_b dt) ≤ c(v))
#include <algorithm>
#include <cmath>
#include <limits>

namespace flockbox {

class BrakingEnvelope {
 public:
  /// b in m/s², dt in s. Throws std::invalid_argument unless both are finite and > 0.
  BrakingEnvelope(double brake, double dt);

  double brake() const { return b_; }
  double dt() const { return dt_; }

  /// c(v) (m).
  double commitment(double v) const {
    const double s = std::abs(v);
    return s * s / (2.0 * b_) + s * dt_;
  }
  /// g(v') (m).
  double next_cost(double v_next) const {
    const double s = std::abs(v_next);
    return s * s / (2.0 * b_) + 2.0 * s * dt_;
  }
  /// Largest |v'| with g(v') ≤ K (m/s); −1 if K < 0 or NaN (no speed satisfies it); +inf if K = +inf.
  double speed_cap(double K) const {
    if (!(K >= 0.0)) return -1.0;
    if (K == std::numeric_limits<double>::infinity()) return K;
    // Root of s²/(2b) + 2 s dt = K, in the cancellation-free form 2bK / (2b dt + √(4b²dt² + 2bK)).
    const double bdt = 2.0 * b_ * dt_;
    const double den = bdt + std::sqrt(bdt * bdt + 2.0 * b_ * K);
    return den > 0.0 ? 2.0 * b_ * K / den : 0.0;
  }
  /// a_b(v) = −sign(v) min(b, |v|/dt) (m/s²); 0 for v = 0 or non-finite v.
  double brake_accel(double v) const {
    if (!std::isfinite(v) || v == 0.0) return 0.0;
    return -std::copysign(std::min(b_, std::abs(v) / dt_), v);
  }

 private:
  double b_;
  double dt_;
};

}  // namespace flockbox
