#pragma once
// filter: "si_barrier" — a baseline: the Robotarium-style barrier certificate (Wang, Ames & Egerstedt,
// "Safety barrier certificates for collisions-free multirobot systems", IEEE T-RO 2017; the idea of
// the Robotarium's create_uni_barrier_certificate), applied to the gradient-space band.
// docs/safety.md §si_barrier says what it guarantees and what it does not. In short, for agent i:
//   single integrator  z_i = p_i + l o(θ_i),  ż_i = o_i v' + o'_i l ω   (v' = v + a dt, o' = do/dθ = [−sin θ, cos θ])
//   band in gradient space, at the look-ahead points, with the messages' Hessians:
//       ĝ_i = ∇J_i + l ∇²J_i o_i,  x_ij = ĝ_j − ĝ_i,  dĝ_i/dt = ∇²J_i ż_i
//   since ‖ĝ_i − ∇J_i‖ ≤ A l, the centres' band d_r < μ_ij < r holds while
//       D_lo = d_r + 2 A l < ‖x_ij‖ < D_up = r − 2 A l      (as the Robotarium adds 2l to the safety radius)
//   barriers h_lo = ‖x‖² − D_lo², h_up = D_up² − ‖x‖² (one row per pair: the nearer edge);
//   continuous-time condition ḣ + α(h) ≥ 0, each agent taking half of every pair's constraint (its own
//   ż_i, α(h)/2), as hard rows;
//   one QP per agent: min ‖ż_i − ż_i,nom‖² over (a, ω) in the box = min (a − a_nom)² + (l/dt)²(ω − ω_nom)²,
//   solved through the CbfQpProblem contract in the scaled variables w = (a, (l/dt) ω), then mapped back.
// Obstacles (safety.obstacles): h_o = ‖z_i − q‖² − (radius + margin + l)², ḣ_o + α(h_o) ≥ 0 (q fixed).
// An infeasible QP (hard rows and the box) brakes with ω = 0, like the paper filter.
#include <vector>

#include "safety/safety_filter.hpp"

namespace flockbox {

struct SiBarrierParams {
  double projection = 0.05;  ///< l (m): look-ahead distance of the single-integrator point (Robotarium default 0.05)
};
inline SiBarrierParams DefaultSiBarrierParams() { return SiBarrierParams{}; }

class SiBarrierFilter final : public SafetyFilter {
 public:
  /// Throws std::invalid_argument unless dt > 0, l > 0, L > 0, a_min < 0 < a_max, ω_min ≤ 0 ≤ ω_max,
  /// the brake b is in (0, min(−a_min, a_max)] and D_lo < D_up.
  SiBarrierFilter(const SafetyParams& params, QpBackend backend, const SiBarrierParams& si = DefaultSiBarrierParams());
  void filter(const AgentSafetyInput& in, FilterResult& out) override;
  bool handles_obstacles() const override { return true; }

  double lower_radius() const { return d_lo_; }  ///< D_lo (gradient units)
  double upper_radius() const { return d_up_; }  ///< D_up (gradient units)
  /// True when the pair's row is the lower barrier: ‖x‖ below the middle of [D_lo, D_up] (the nearer edge).
  bool lower_row(const Vec2& x) const;
  /// The rows for agent i in (a, ω) (not yet scaled): one per neighbour (its nearer band edge), in the
  /// neighbours' order, then one per obstacle. For tests.
  std::vector<CbfRow> rows(const AgentSafetyInput& in) const;

 private:
  SafetyParams p_;
  QpBackend backend_;
  double l_;
  double d_lo_, d_up_;
};

}  // namespace flockbox
