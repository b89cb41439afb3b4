#pragma once
// filter: "flockbox" — keeps d_r + δ ≤ μ_ij ≤ r − δ in discrete time with bounded inputs, distributed.
// Proof and assumptions: docs/safety.md §flockbox. Summary, for agent k with speed v_k and step dt
// (semi-implicit Euler, |Δp_k| = |v_k'| dt, L = Lipschitz constant of ∇J, so |Δμ_ij| ≤ L(|Δp_i| + |Δp_j|)):
//   commitment     c(v)  = v²/(2b) + |v| dt
//   next cost      g(v') = v'²/(2b) + 2|v'| dt         (= c(v') + |v'| dt)
//   edge invariant L (c_i + c_j) ≤ s,  s_lo = μ − d_r − δ,  s_up = r − δ − μ,  σ = s − L(c_i + c_j)
//   agent i's row  g(v_i') ≤ c_i + σ/(2L)             (both agents compute σ from the same shared data)
//   formation cap  g(v_i') ≤ κ (r − d_r − 2δ)/(2L)    (new neighbours enter with σ_lo ≥ 0)
// Every row is |v'| ≤ v_cap, an interval on a; the QP min ½‖u − u_nom‖² is a clamp, exact and O(N).
#include <vector>

#include "control/local_view.hpp"
#include "safety/filter_types.hpp"

namespace flockbox {

/// Per-agent memory of the flockbox filter (pass the same object every step).
struct FlockboxFilterState {
  bool initialized = false;  ///< false before the first call: every neighbour then is an initial edge
  std::vector<int> adopted;  ///< sorted ids of neighbours whose upper band (connectivity) is enforced
};

class FlockboxFilter {
 public:
  /// Throws std::invalid_argument unless dt > 0, L > 0, 0 < b ≤ min(−a_min, a_max), δ > 0,
  /// κ ∈ (0, 1], r − d_r − 2δ > 0 and ω_min ≤ ω_max.
  explicit FlockboxFilter(const SafetyParams& params);

  FilterResult filter(const LocalView& view, double v_nom, double omega_nom, FlockboxFilterState& state) const;

  double commitment(double v) const;       ///< c(v) (m)
  double next_cost(double v_next) const;   ///< g(v') (m)
  /// Largest |v'| with g(v') ≤ K (m/s); −1 if K < 0 (no speed satisfies it).
  double speed_cap(double K) const;
  double formation_cap() const;            ///< κ (r − d_r − 2δ)/(2L) (m)
  /// a = −sign(v) min(b, |v|/dt): always admissible and always satisfies every row while the invariants hold.
  double brake_accel(double v) const;
  const SafetyParams& params() const { return p_; }

 private:
  SafetyParams p_;
};

}  // namespace flockbox
