#pragma once
// filter: "flockbox" — keeps d_r + δ ≤ μ_ij ≤ r − δ in discrete time with bounded inputs, distributed.
// Proof and assumptions: docs/safety.md §flockbox. Summary, for agent k with speed v_k and step dt:
//   commitment     c(v)  = v²/(2b) + |v| dt           (bounds the path of the backup: brake, ω = 0)
//   next cost      g(v') = v'²/(2b) + 2|v'| dt         (= c(v') + |v'| dt)
//   formation cap  g(v_i') ≤ κ (r − d_r − 2δ)/(2L)    (new neighbours enter with room to spare)
// Directional certificates (default), x = ∇J_j − ∇J_i, R = r − δ:
//   lower band  a half-plane normal e shared by the pair: ⟨e, x⟩ − d_r − δ ≥ Q_i(e) + Q_j(e), Q_k the
//               worst approach along e of k's backup; μ ≥ ⟨e, x⟩. Row: own step approach + own new Q
//               ≤ own old Q + surplus/2. Separating motion is never limited by it.
//   upper band  "virtual points": x = (y_i + ŷ_j)/2, each agent moves its own y_i by −2Δ∇J_i and keeps
//               y_i − 2·(backup displacement set) inside the disk ‖·‖ ≤ R. Row: own quantities only.
// Each row is an interval in v' (for the chosen ω); the filter picks the admissible a closest to a_nom.
// directional = false: the original direction-agnostic rows L(c_i + c_j) ≤ s, g(v_i') ≤ c_i + σ/(2L).
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "control/local_view.hpp"
#include "safety/braking_envelope.hpp"
#include "safety/filter_types.hpp"

namespace flockbox {

/// Per-neighbour memory of the directional certificates (identical decisions in both agents of a pair).
struct FlockboxEdgeMemory {
  int id = -1;
  Vec2 e_lo = Vec2::Zero();      ///< lower half-plane normal, own frame (approach = ⟨e, Δ∇J_i⟩); the partner holds −e
  std::uint8_t up = 0;           ///< upper certificate: 0 none (tentative), 1 virtual point, 2 direction-agnostic
  Vec2 y_anchor = Vec2::Zero();  ///< own virtual point y_i at the last anchoring (own frame x = ∇J_j − ∇J_i)
  Vec2 g_anchor = Vec2::Zero();  ///< own ∇J_i at the last anchoring: y_i = y_anchor − 2(∇J_i − g_anchor)
};

/// Kept supporting half-plane of one sensed (convex) obstacle: the surface slack is ≥ ⟨p, n⟩ − c.
struct FlockboxObstacleMemory {
  int id = -1;
  Vec2 n = Vec2::Zero();  ///< outward unit normal at the closest point when it was taken (world frame)
  double c = 0.0;         ///< m: ⟨p, n⟩ − c = distance − margin at that time
};

/// What the directional obstacle rows need (docs/safety.md §Obstacle half-planes): the sensed obstacles,
/// nearest first, the agent's position, the margin and the sensing range (all m).
struct FlockboxObstacleInput {
  std::span<const SensedObstacle> sensed;
  Vec2 position = Vec2::Zero();
  double margin = 0.05;
  double sensing_range = 2.0;
};

/// Per-agent memory of the flockbox filter (pass the same object every step).
struct FlockboxFilterState {
  bool initialized = false;  ///< false before the first call: every neighbour then is an initial edge
  std::vector<int> adopted;  ///< sorted ids of neighbours whose upper band (connectivity) is enforced
  std::vector<FlockboxEdgeMemory> edges;  ///< sorted by id: current neighbours (directional mode)
  std::vector<FlockboxObstacleMemory> obstacles;  ///< sorted by id: sensed obstacles (obstacle half-planes)
};

class FlockboxFilter {
 public:
  /// Throws std::invalid_argument unless dt > 0, L > 0, 0 < b ≤ min(−a_min, a_max), δ > 0,
  /// κ ∈ (0, 1], r − d_r − 2δ > 0, ω_min ≤ 0 ≤ ω_max and −L ≤ curvature_lower ≤ L.
  explicit FlockboxFilter(const SafetyParams& params);

  /// `obstacles` non-null: one directional row per sensed obstacle plus the sensing cap (docs/safety.md).
  /// trace_terms = false: the reported ZCBF Lf, Lg stay 0 (h and every decision unchanged).
  FilterResult filter(const LocalView& view, double v_nom, double omega_nom, FlockboxFilterState& state,
                      const FlockboxObstacleInput* obstacles = nullptr, bool trace_terms = true) const;

  double commitment(double v) const;       ///< c(v) (m)
  double next_cost(double v_next) const;   ///< g(v') (m)
  /// Largest |v'| with g(v') ≤ K (m/s); −1 if K < 0 (no speed satisfies it); +inf if K = +inf.
  double speed_cap(double K) const;
  double formation_cap() const;            ///< κ (r − d_r − 2δ)/(2L) (m)
  /// a = −sign(v) min(b, |v|/dt): always admissible and always satisfies every row while the invariants hold.
  double brake_accel(double v) const;
  const SafetyParams& params() const { return p_; }

  /// Virtual-point reach: sup{t ≥ 0 : ‖y − 2s n‖ + 2sρ ≤ R for all s ∈ [0, t]} (+inf if unbounded).
  /// ‖y‖ > R is treated as ‖y‖ = R (round-off / broken invariant: only inward motion then).
  static double disk_reach(const Vec2& y, const Vec2& n, double rho, double R);
  /// max over φ between θ and θ + Δ of ⟨c, o(φ)⟩ (the whole circle if |Δ| ≥ π).
  static double arc_support(const Vec2& c, double theta, double dtheta);

 private:
  SafetyParams p_;
  std::optional<BrakingEnvelope> envelope_;  // built once b and dt are validated
};

}  // namespace flockbox
