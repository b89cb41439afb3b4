#pragma once
// filter: "dcbf" — a baseline: a decentralised discrete-time CBF-QP with slack over each agent's k
// nearest neighbours (the decentralised CBF-QP baseline of the GCBF+ paper: Zhang, So, Garg & Fan,
// "GCBF+: a neural graph control barrier function framework for distributed safe multi-agent
// control", IEEE T-RO 2025), with both band edges as constraints. docs/safety.md §dcbf says what it
// guarantees and what it does not. For agent i and neighbour j, x = ∇J_j − ∇J_i:
//   barriers        h_lo = ‖x‖² − (d_r + δ)²,  h_up = (r − δ)² − ‖x‖²
//   condition       h(x_{t+1}) ≥ (1 − α) h(x_t), 0 < α ≤ 1, linearised at x_t; each agent takes half
//                   (its own step Δ∇J_i, budget α h / 2; the neighbour does the same with −x)
//   own step        Δ∇J_i ≈ ∇²J_i Δp_i,  Δp_i ≈ dt v o + dt² a o + (v dt²/2) ω o'   (v' = v + a dt, o' = do/dθ, first order in ω)
//   rows            lower: α h_lo/2 − 2 xᵀ∇²J_i Δp_i(u) ≥ −s,   upper: α h_up/2 + 2 xᵀ∇²J_i Δp_i(u) ≥ −s
//   QP              min ½‖u − u_nom‖² + ½ Σ γ²  with each row scaled by w and relaxed by γ ≥ 0 (s = γ/w),
//                   solved through the CbfQpProblem contract (α_row = 1, γ_ref = 0).
// Only the k nearest neighbours (smallest μ, ties by id) are constrained; the others are not.
// Obstacles (safety.obstacles): h_o = distance − margin (m), the same discrete condition, own step.
#include <vector>

#include "safety/safety_filter.hpp"

namespace flockbox {

struct DcbfParams {
  int neighbors = 8;            ///< k: nearest neighbours (by μ) given rows (2 rows each)
  double alpha = 0.2;           ///< α ∈ (0, 1]: h(x_{t+1}) ≥ (1 − α) h(x_t)
  double slack_weight = 1e3;    ///< w > 0: a violation s of a row costs ½ w² s²
};
inline DcbfParams DefaultDcbfParams() { return DcbfParams{}; }

class DcbfFilter final : public SafetyFilter {
 public:
  /// Throws std::invalid_argument unless dt > 0, 1 ≤ k, 2k + obstacle rows fit kMaxQpRows at k ≤ 24,
  /// α ∈ (0, 1], w > 0, a_min < 0 < a_max, ω_min ≤ 0 ≤ ω_max, r − δ > d_r + δ and b ∈ (0, min(−a_min, a_max)].
  DcbfFilter(const SafetyParams& params, QpBackend backend, const DcbfParams& dp = DefaultDcbfParams());
  void filter(const AgentSafetyInput& in, FilterResult& out) override;
  bool handles_obstacles() const override { return true; }

  /// Indices into in.view.neighbors of the constrained neighbours (k nearest by μ, ties by id).
  std::vector<int> constrained(const AgentSafetyInput& in) const;
  /// Unscaled rows c + g·u ≥ 0: (lower, upper) per constrained neighbour, in constrained() order, then
  /// one per obstacle (at most 16, nearest first). For tests.
  std::vector<CbfRow> rows(const AgentSafetyInput& in) const;

 private:
  SafetyParams p_;
  QpBackend backend_;
  DcbfParams d_;
};

}  // namespace flockbox
