#pragma once
// Inter-agent ZCBF h_ij (eq:CBF_hij) and agent i's share of its Lie derivatives (eq:cons_i), in the
// state convention (x, y, θ, v), v̇ = a, θ̇ = ω (docs/math.md: equivalent to eq:ext_dynamics, smooth at v ≤ 0).
#include <cstdint>

#include "control/local_view.hpp"
#include "safety/filter_types.hpp"

namespace flockbox {

struct ZcbfParams {
  double r = DefaultSafetyParamsDef().r;      ///< communication range in gradient space (μ_ij < r), signal/m
  double d_r = DefaultSafetyParamsDef().d_r;  ///< minimum safe margin in gradient space (μ_ij > d_r), signal/m
  double epsilon = DefaultSafetyParamsDef().epsilon;  ///< speed offset ε in P_ij = ⟨o_i, b_ij⟩ + ε v_i, s/m (> 0 for Prop. pro:relative_degree)
};

/// Why the closed forms were replaced by defined fallbacks (bit flags, 0 = regular).
enum ZcbfDegeneracy : std::uint8_t {
  kZcbfRegular = 0,
  kZcbfCoincident = 1,   ///< d_ij ≈ 0: bearing undefined; b := 0, bearing derivatives := 0
  kZcbfMuZero = 2,       ///< μ_ij ≈ 0: ∂μ/∂p_i undefined; set to 0 (h < 0 there anyway since d_r > 0)
  kZcbfNonFinite = 4,    ///< NaN/Inf in the input or result: every output := 0 except h := −1
  kZcbfOutsideBand = 8,  ///< μ ∉ (d_r, r): h ≤ 0 (not an error, but Lg vanishes/changes sign)
};

struct ZcbfTerms {
  double mu = 0.0;      ///< μ_ij = ‖∇J_j − ∇J_i‖
  double D = 0.0;       ///< (r − μ)(μ − d_r) (eq:Dij)
  double P_ij = 0.0;    ///< ⟨o_i, b_ij⟩ + ε v_i
  double P_ji = 0.0;    ///< ⟨o_j, b_ji⟩ + ε v_j
  double h = 0.0;       ///< D (e^{−P_ij} + e^{−P_ji}) (eq:hij)
  double Lf = 0.0;      ///< Lf_i h = ∂h/∂p_i · v_i o_iᵀ (agent i's share only)
  double Lg_a = 0.0;    ///< ∂h/∂v_i = −D ε e^{−P_ij}
  double Lg_omega = 0.0;///< ∂h/∂θ_i = −D e^{−P_ij} ⟨[−sin θ_i, cos θ_i], b_ij⟩
  double d_ij = 0.0;    ///< ‖p_j − p_i‖ (m)
  std::uint8_t flag = kZcbfRegular;  ///< ZcbfDegeneracy bits
  Vec2 dh_dp = Vec2::Zero();  ///< ∂h/∂p_i (transposed row), for the share bookkeeping
};

inline constexpr double kZcbfTinyDistance = 1e-9;  ///< m; below this the bearing is undefined
inline constexpr double kZcbfTinyMu = 1e-12;       ///< gradient units; below this ∂μ/∂p is undefined

/// h_ij and agent i's share of ḣ_ij. Never returns NaN: see ZcbfDegeneracy for the fallbacks.
ZcbfTerms inter_agent_zcbf(const OwnMeasurement& self, const NeighborMessage& nb, const ZcbfParams& prm);

/// h_ij alone: mu, D, P_ij, P_ji, h, d_ij and the flags exactly as inter_agent_zcbf gives them, the
/// Lie-derivative terms left 0 (what a filter needs when they would only fill an unrecorded trace row).
/// One difference: a finite h whose derivatives overflow is kept here (inter_agent_zcbf reports kZcbfNonFinite).
/// o_self, o_nb: the headings o(θ_i), o(θ_j) when the caller has them (same values, no second sincos).
ZcbfTerms inter_agent_zcbf_barrier(const OwnMeasurement& self, const NeighborMessage& nb, const ZcbfParams& prm,
                                   const Vec2* o_self = nullptr, const Vec2* o_nb = nullptr);

/// The neighbour's drift share Lf_j h_ij = ∂h/∂p_j · v_j o_jᵀ, computable by i from j's message
/// (used by the discrete-time guard). Same fallbacks as inter_agent_zcbf.
double inter_agent_zcbf_neighbor_drift(const OwnMeasurement& self, const NeighborMessage& nb,
                                       const ZcbfParams& prm);

}  // namespace flockbox
