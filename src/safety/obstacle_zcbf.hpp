#pragma once
// Agent–obstacle ZCBF (beyond the paper, for clutter experiments), in metres:
//   h_io = s · exp(−P_io),  s = ‖q − p_i‖ − radius − margin,  P_io = ⟨o_i, b_io⟩ + ε v_i,
//   b_io = (q − p_i)/‖q − p_i‖,
// with q the obstacle point closest to agent i. q is treated as locally fixed: its motion along the
// obstacle boundary as p_i moves is ignored (exact for a point obstacle; for a flat wall the
// closest-point shift is tangent to b_io and leaves ‖q − p‖ unchanged to first order, but the
// bearing term is then only approximate).
#include <cstdint>

#include "core/math_types.hpp"

namespace flockbox {

struct ObstacleZcbfParams {
  double margin = 0.05;  ///< extra clearance beyond the agent radius, m
  double epsilon = 0.1;  ///< speed offset ε, s/m
};

struct ObstacleZcbfTerms {
  double dist = 0.0;     ///< ‖q − p_i‖ (m)
  double s = 0.0;        ///< dist − radius − margin (m)
  double P = 0.0;        ///< ⟨o_i, b_io⟩ + ε v_i
  double h = 0.0;        ///< s e^{−P}
  double Lf = 0.0;       ///< ∂h/∂p_i · v_i o_iᵀ
  double Lg_a = 0.0;     ///< ∂h/∂v_i = −s ε e^{−P}
  double Lg_omega = 0.0; ///< ∂h/∂θ_i = −s e^{−P} ⟨[−sin θ, cos θ], b_io⟩
  bool coincident = false;  ///< dist ≈ 0: bearing undefined, b := 0
  bool non_finite = false;  ///< NaN/Inf input: all outputs 0 except h := −1
};

/// p_i, q in world coordinates (m); theta (rad); v (m/s); radius (m).
ObstacleZcbfTerms obstacle_zcbf(const Vec2& p_i, double theta, double v, const Vec2& q, double radius,
                                const ObstacleZcbfParams& prm);

}  // namespace flockbox
