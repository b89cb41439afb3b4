#pragma once
// Leader source seeking: projected gradient ascent (eq:SS).
//
//   v_L = k_v ⟨o_L, ∇J_L⟩,   ω_L = −k_ω ⟨o_L, ∇J_L^⊥⟩,   ∇J^⊥ = [−J_y, J_x] (counter-clockwise).
//
// Inputs: OwnMeasurement::grad (∇J at the centre) and ::theta. Output: NominalCommand with v, ω;
// flock_err = 0. With ω = k_ω ‖∇J‖ sin(∠∇J − θ) the leader turns toward the gradient and
// V_s (eq:Vs) is non-increasing, so the closed loop converges to the source.
// Non-finite grad/theta → v = ω = 0, invalid_input = true.
#include "control/local_view.hpp"

namespace flockbox {

struct LeaderGains {
  double k_v = 0.3;      ///< (m/s) per unit gradient; paper Fig. 8: 0.3
  double k_omega = 1.0;  ///< (rad/s) per unit gradient; paper Fig. 8: 1
};

/// Paper Fig. 8 values: k_v = 0.3, k_ω = 1.
LeaderGains DefaultLeaderGains();

NominalCommand leader_law(const OwnMeasurement& self, const LeaderGains& gains);

}  // namespace flockbox
