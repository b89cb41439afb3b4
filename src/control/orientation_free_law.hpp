#pragma once
// Follower orientation-free flocking cohesion (eq:ori_uncon_error, eq:ori_free_controller).
//
//   m_i   = (1/N_i) Σ_j ∇J_j                     (neighbours' gradients at their centres)
//   μ_io  = ‖m_i − ∇J_io‖,  e_io = μ_io − d*,  o_e = (m_i − ∇J_io)/μ_io   (o_e = [1, 0] if μ_io = 0)
//   ṗ_io  = (∇²J_io)⁻¹ ( K_f e_io o_eᵀ + (1/N_i) Σ_k ∇²J_k o_kᵀ v_k )
//   v_i   = o_i ṗ_io,   ω_i = −o_i^⊥ ṗ_io / d_o
//
// This is eq:ori_free_error_v/w with the paper's undefined `d` read as d_o (docs/math.md). Sign check:
// Ṗ_io = v o − d_o ω o^⊥ = ṗ_io, and ė_io = o_e (ṁ_i − ∇²J_io Ṗ_io) with ṁ_i = (1/N_i) Σ ∇²J_k o_kᵀ v_k,
// so ė_io = −K_f e_io exactly; the paper's printed signs agree.
//
// Inputs: self.grad, self.grad_offset (∇J at P_io = p_i + d_o o_i), self.hess_offset, self.theta;
// per neighbour grad, hess, v, theta. v_i depends on the neighbours' v_k: in the kinematic setting
// solve it with iterate_fixed_point (implicit_speed.hpp).
// Outputs: v, ω, flock_err = |e_io|, and diagnostics e_io (signed), mu_io, mu_i = ‖m_i − ∇J_i‖.
// No neighbours → v = ω = 0, no_neighbors. Non-finite input, singular ∇²J_io or d_o ≤ 0 → v = ω = 0,
// invalid_input.
#include <span>

#include "control/local_view.hpp"

namespace flockbox {

struct OrientationFreeGains {
  double K_f = 5.0;     ///< 1/s, error decay rate; paper Fig. 3: 5
  double d_star = 2.0;  ///< desired gradient distance d*_{∇J} (gradient units); paper: 2
  double d_o = 0.1;     ///< offset distance (m) of P_io; must match the sensor's offset; paper: 0.1
};

/// Paper Sec. VI-A values: K_f = 5, d* = 2, d_o = 0.1.
OrientationFreeGains DefaultOrientationFreeGains();

NominalCommand orientation_free_law(const LocalView& view, const OrientationFreeGains& gains);

/// The follower's row of the implicit speed map, v_i = b + Σ_k coef[k] v_k (coef: one per neighbour, in
/// view order; the neighbours' v are ignored). Returns b. Bit-identical to probing the law with v = 0 and
/// then v = e_k (what the rows were before), at one heading per neighbour instead of N_i + 1.
double orientation_free_speed_row(const LocalView& view, const OrientationFreeGains& gains, std::span<double> coef);

}  // namespace flockbox
