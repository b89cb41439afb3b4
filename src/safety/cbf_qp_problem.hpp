#pragma once
// One agent's CBF-QP (QP_framework:leader / QP_framework:follower):
//
//   minimise  ½‖u − u_nom‖² + ½‖γ − γ_ref‖²        over z = [u; γ] = [a, ω, γ_1 … γ_N]
//   s.t.      c_j + g_jᵀ u + α_j γ_j ≥ 0           (one row per neighbour; c = Lf h, g = Lg h, α_j = α(h_j))
//             lo ≤ u ≤ hi                          (admissible box U_adm)
//             γ_j ≥ 0
//
// Rows with α_j > 0 can always be relaxed by γ_j (Theorem thm:feasibility); rows with α_j ≤ 0 arise
// only after a discrete-time crossing of h = 0 and are solved by the general dual active-set method.
#include <cstdint>
#include <span>
#include <string_view>

#include "core/math_types.hpp"

namespace flockbox {

struct CbfRow {
  double c = 0.0;          ///< Lf_i h_ij (drift term)
  Vec2 g = Vec2::Zero();   ///< Lg_i h_ij = [∂ḣ/∂a, ∂ḣ/∂ω]
  double alpha = 1.0;      ///< α(h_ij)
  double gamma_ref = 1.0;  ///< γ_ref,ij ≥ 0
  double gamma_max = 0.0;  ///< optional cap on γ_ij (0 = none, the paper). Not part of the paper.
};

struct CbfQpProblem {
  Vec2 u_nom = Vec2::Zero();          ///< [a_nom, ω_nom]
  Vec2 lo = Vec2(-1.0, -1.0);         ///< [a_min, ω_min]
  Vec2 hi = Vec2(1.0, 1.0);           ///< [a_max, ω_max]
  std::span<const CbfRow> rows;       ///< (N_i) one per current neighbour
};

enum class QpStatus : std::uint8_t {
  kOptimal = 0,        ///< KKT satisfied to round-off
  kInfeasible = 1,     ///< no u in the box satisfies the rows (possible only with α ≤ 0 rows or γ caps)
  kMaxIterations = 2,  ///< iteration cap hit; the returned point is feasible for the box but may be suboptimal
  kInvalidInput = 3,   ///< NaN/Inf in the data, or lo > hi
};

inline std::string_view to_string(QpStatus s) {
  switch (s) {
    case QpStatus::kOptimal: return "optimal";
    case QpStatus::kInfeasible: return "infeasible";
    case QpStatus::kMaxIterations: return "max_iterations";
    case QpStatus::kInvalidInput: return "invalid_input";
  }
  return "unknown";
}

/// Capacity for neighbours in the allocation-free solvers.
inline constexpr int kMaxQpRows = 64;

struct CbfQpSolution {
  QpStatus status = QpStatus::kOptimal;
  Vec2 u = Vec2::Zero();               ///< [a*, ω*]
  double gamma[kMaxQpRows] = {};       ///< (N_i) γ*_j
  int num_rows = 0;
  int iterations = 0;
  int active_rows = 0;                 ///< CBF rows holding with equality (γ_j above γ_ref or α ≤ 0 and tight)
  std::uint8_t active_box = 0;         ///< bit 0: a at lo, 1: a at hi, 2: ω at lo, 3: ω at hi
  double objective = 0.0;
};

}  // namespace flockbox
