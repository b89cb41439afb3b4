#pragma once
// Parameters and results shared by the "paper" and "flockbox" safety filters (docs/safety.md).
#include <cstdint>
#include <vector>

#include "safety/cbf_qp_problem.hpp"

namespace flockbox {

enum class AlphaKind : std::uint8_t { kLinear = 0, kCubic = 1 };  ///< α(h) = k h  |  α(h) = k h³

/// The band margin δ when none is given: 1e-3 (r − d_r) (docs/scenario-schema.md, safety.margin).
constexpr double default_band_margin(double r, double d_r) { return 1e-3 * (r - d_r); }

struct SafetyParams {
  // Band (gradient space) and ZCBF shape.
  double r = 10.0;           ///< communication range: edge while μ_ij < r (gradient units)
  double d_r = 0.5;          ///< safe margin: μ_ij > d_r (gradient units)
  double epsilon = 0.1;      ///< ε in P_ij (s/m), > 0
  // Paper QP.
  double gamma_ref = 1.0;    ///< γ_ref,ij ≥ 0 (dimensionless)
  AlphaKind alpha_kind = AlphaKind::kLinear;
  double alpha_gain = 1.0;   ///< k in α(h) (1/s for linear)
  // Input box U_adm.
  double a_min = -2.0;       ///< m/s²
  double a_max = 2.0;        ///< m/s²
  double omega_min = -3.0;   ///< rad/s
  double omega_max = 3.0;    ///< rad/s
  // Paper-filter options beyond the paper (off by default).
  double gamma_max = 0.0;    ///< cap on γ_ij (0 = none, the paper)
  bool dt_guard = false;     ///< discrete-time guard (docs/safety.md §paper)
  double dt = 0.01;          ///< control/physics step (s)
  double k_a = 5.0;          ///< a_nom = k_a (v_nom − v) (1/s)
  // Flockbox filter.
  double lipschitz = 2.0;    ///< L: ‖∇J(p) − ∇J(q)‖ ≤ L‖p − q‖ (SignalField::curvature_upper, A)
  double brake = 2.0;        ///< b: braking deceleration (m/s²), ≤ min(−a_min, a_max) (default: equal to it)
  double band_margin = default_band_margin(10.0, 0.5);  ///< δ > 0 (gradient units): μ kept in [d_r + δ, r − δ]
  double kappa = 0.9;        ///< κ ∈ (0, 1]: formation cap c_i ≤ κ (r − d_r − 2δ)/(2L)
  double hold_speed = 1e-3;  ///< m/s: "held near v ≈ 0" threshold for band_conflict
  // Flockbox directional certificates (docs/safety.md §flockbox, "Directional certificates").
  bool directional = true;   ///< false: the direction-agnostic rows only (the original flockbox filter)
  bool affine_gradient = true;  ///< ∇J affine (quadratic J): the messages' Hessians are exact and constant.
                                ///< false: curvature-bound model −A·I ≤ ∇²J ≤ −B·I (A = lipschitz, B = curvature_lower)
  double curvature_lower = 0.0; ///< B (SignalField::curvature_lower) for affine_gradient = false; need −A ≤ B ≤ A
  double roundoff_tol = 0.0;    ///< gradient units: surpluses in [−tol, 0) count as 0 (float32 positions); max(1e-12, ·)
  bool directional_obstacles = true;  ///< flockbox: obstacle half-planes (directional) instead of the speed cap
  bool adopt_new_edges = false; ///< upper band also for edges formed after the first call (false: initial edges only)
  bool steer_search = true;     ///< directional: when an edge row binds, search ω over a grid of [ω_min, ω_max]
  int steer_candidates = 13;    ///< grid points of the steering search (≥ 2)
  // Robust margins (docs/safety.md §Robust margins). Both 0/false: the exact filter, bit for bit.
  double meas_error = 0.0;      ///< E (gradient units): every reading obeys ‖measured ∇J − ∇J‖ ≤ E (ε + β + kσ)
  bool one_sided = false;       ///< messages may be old or lost (NeighborMessage::age): one-sided agnostic rows
  /// one_sided: every edge's lower band on the bearing row (docs/safety.md §"Bearing rows"): each agent's own
  /// estimate of the pair's bearing with a cone for its error, direction-free commitments; no agreement needed.
  bool bearing_lower = false;
  /// bearing_lower: an approaching move keeps the pair's surplus above the reserve 2L·c(v_r) of this speed
  /// (m/s; 0: none), so that either agent can still pull away at about v_r (docs/safety.md §"Bearing rows").
  double bearing_reserve_speed = 0.15;
};

/// The one source of the safety defaults: the scenario loader (SafetySpec, Scenario::r, k_a, dt) reads them here.
inline SafetyParams DefaultSafetyParamsDef() { return SafetyParams{}; }

struct NeighborSafetyTerms {
  int id = -1;
  double h = 0.0;        ///< h_ij (eq:hij)
  double gamma = 0.0;    ///< γ*_ij (paper); 0 for flockbox
  double lf = 0.0;       ///< Lf_i h_ij
  double lg_a = 0.0;     ///< ∂h/∂v_i
  double lg_w = 0.0;     ///< ∂h/∂θ_i
  double mu = 0.0;       ///< μ_ij
  bool active = false;   ///< paper: CBF row tight; flockbox: this edge's speed cap binds
  // Flockbox only.
  double sigma_lo = 0.0; ///< s_lo − L(c_i + c_j)
  double sigma_up = 0.0; ///< s_up − L(c_i + c_j) (computed for every edge, enforced if adopted)
  double v_cap = 0.0;    ///< |v'| bound this edge imposes (m/s)
  bool adopted = false;  ///< upper band enforced (false = tentative edge)
  std::uint8_t zcbf_flag = 0;  ///< ZcbfDegeneracy bits
  // Flockbox directional only.
  double h_dir = 0.0;     ///< lower half-plane surplus ⟨e, x⟩ − d_r − δ − (Q_i + Q_j) (shared by both agents)
  double vp_slack = 0.0;  ///< adopted, virtual-point certificate: (r − δ) − ‖y_i‖ (this agent's own point)
  double cap_pos = 0.0;   ///< this edge's bound on v' > 0 at the chosen ω (m/s; +inf: none)
  double cap_neg = 0.0;   ///< this edge's bound on −v' for v' < 0 at the chosen ω (m/s; +inf: none)
  std::uint8_t cert = 0;  ///< FlockboxCertBits
};

/// NeighborSafetyTerms::cert bits (flockbox directional).
enum FlockboxCertBits : std::uint8_t {
  kCertLowerKept = 1,     ///< lower half-plane normal e not the fresh x/‖x‖ (kept or partly rotated)
  kCertUpperTracked = 2,  ///< upper virtual point tracked (not re-anchored this step)
  kCertUpperAgnostic = 4, ///< upper band held by the direction-agnostic row
  kCertCurvatureModel = 8 ///< curvature-bound displacement model (affine_gradient false, or Hessians differ)
};

/// One agent's filtered command and diagnostics. `neighbors` has one entry per current neighbour,
/// in the order of LocalView::neighbors (heap vector: the filters are not on an allocation-free path).
struct FilterResult {
  double a = 0.0;            ///< m/s²
  double omega = 0.0;        ///< rad/s
  QpStatus status = QpStatus::kOptimal;
  int iterations = 0;
  int active_rows = 0;
  double min_h = 0.0;        ///< min_j h_ij (0 with no neighbours)
  std::vector<NeighborSafetyTerms> neighbors;
  // Counters (per call; the simulation sums them).
  int degenerate_speed = 0;  ///< |v| < hold_speed (paper's extended state is singular there)
  int band_edge = 0;         ///< edges with h_ij ≤ 0 (μ outside (d_r, r)) or flockbox σ < 0
  int coincident = 0;        ///< edges with d_ij ≈ 0 or μ ≈ 0
  bool nan_input = false;    ///< non-finite input: brake with ω = 0
  bool dt_guard_scaled = false;  ///< paper: the discrete-time guard shrank the command
  bool infeasible = false;   ///< no admissible command satisfies the constraints: brake with ω = 0
  bool band_conflict = false;///< flockbox: a band cap holds the agent near v ≈ 0 against its nominal (Lemma lemma:equil)
  int obstacle_bound = 0;    ///< flockbox obstacle half-planes: an obstacle row clipped a_nom
  int tentative = 0;         ///< flockbox: current edges whose upper band is not (yet) enforced
  int adopted_lost = 0;      ///< flockbox: adopted edges no longer in the view (assumption violated)
  bool omega_changed = false;///< flockbox directional: ω ≠ clamp(ω_nom) chosen (the turn tightened the rows)
  int hessian_mismatch = 0;  ///< flockbox, affine_gradient: edges with ∇²J_i ≠ ∇²J_j (not quadratic): curvature model used
  double slack = 0.0;        ///< largest violation s a soft row was allowed (dcbf: γ/w, row units); 0 for hard rows
};

/// The filter's own verdict on its certificate for this call: a regular QP solution (status optimal, no
/// brake fallback) that violates none of its rows (no slack used), with every edge inside its band
/// (band_edge) and no adopted edge lost. "optimal" alone says the QP was solved, not that it was safe:
/// dcbf's soft rows are solved optimally while they let a violation through.
inline bool certificate_holds(const FilterResult& r) {
  return r.status == QpStatus::kOptimal && !r.infeasible && !r.nan_input && r.slack <= 0.0 && r.band_edge == 0 &&
         r.adopted_lost == 0;
}

}  // namespace flockbox
