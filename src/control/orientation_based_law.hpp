#pragma once
// Follower orientation-based flocking cohesion (eq:ori_con_error, eq:ori_based_controller).
//
//   μ̃_i = m_i − ∇J_i,  ẽ_i = μ̃_i − d* o_i,  Q_i = S ∇²J_i S,  S = [[0, 1], [−1, 0]],  c_i = o_i ∇²J_i o_iᵀ
//   v_i = k_fv ẽ_i ∇²J_i o_iᵀ + (1/N_i) Σ_k v_k (o_i ∇²J_k o_kᵀ) / c_i
//   ω_i = −(k_fω/d*) ẽ_i (o_i^⊥)ᵀ + (1/N_i) Σ_k (v_k/d*) (o_i^⊥ Q_i ∇²J_k o_kᵀ) / c_i
//
// Sign check (independent derivation): d/dt ẽᵀ = w − ∇²J_i o_iᵀ v_i + d* (o_i^⊥)ᵀ ω_i with
// w = (1/N_i) Σ_k ∇²J_k o_kᵀ v_k. Writing w = α ∇²J_i o_iᵀ + β (o_i^⊥)ᵀ gives α = o_i w / c_i and,
// since o_i^⊥ = (S o_iᵀ)ᵀ and o_i^⊥ Q_i = o_i ∇²J_i S, β = −o_i^⊥ Q_i w / c_i. The printed law is
// v = α + k_fv ẽ∇²J_i o_iᵀ, ω = −(β + k_fω ẽ (o_i^⊥)ᵀ)/d*, which yields eq:e_dot exactly: the
// paper's signs are right as printed (only the k_ω-for-k_fω typo in eq:e_dot's middle line).
//
// Inputs: self.grad, self.hess, self.theta (centre only, no offset point); per neighbour grad, hess,
// v, theta. v_i depends on neighbours' v_k: solve with iterate_fixed_point in the kinematic setting.
// Outputs: v, ω, flock_err = ‖ẽ_i‖, mu_tilde = μ̃_i, e_tilde = ẽ_i (stored as columns).
// No neighbours → v = ω = 0, no_neighbors. Non-finite input, c_i ≈ 0 (not strongly concave) or
// d* ≤ 0 → v = ω = 0, invalid_input.
#include <span>

#include "control/local_view.hpp"

namespace flockbox {

struct OrientationBasedGains {
  double k_fv = 1.0;       ///< longitudinal gain; paper Fig. 4: 1
  double k_fomega = 1.0;   ///< angular gain; paper Fig. 4 uses 20 (assets/scenarios/paper/fig4 sets it)
  double d_star = 2.0;     ///< desired gradient distance d*_{∇J} (> 0); paper: 2
};

/// The one source of these defaults (the scenario loader reads them): k_fv = 1, k_fω = 1, d* = 2
/// (the paper's Fig. 4 uses k_fω = 20).
OrientationBasedGains DefaultOrientationBasedGains();

NominalCommand orientation_based_law(const LocalView& view, const OrientationBasedGains& gains);

/// The follower's row of the implicit speed map, v_i = b + Σ_k coef[k] v_k (coef: one per neighbour, in
/// view order; the neighbours' v are ignored). Returns b. Bit-identical to probing the law with v = 0 and
/// then v = e_k (what the rows were before), at one heading per neighbour instead of N_i + 1.
double orientation_based_speed_row(const LocalView& view, const OrientationBasedGains& gains, std::span<double> coef);

}  // namespace flockbox
