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
#include <algorithm>
#include <cmath>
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

/// Solver selection (scenario key `qp`: "fast" | "cgal").
enum class QpBackend : std::uint8_t { kFast = 0, kCgal = 1 };

/// True when all data are finite, lo ≤ hi, N ≤ kMaxQpRows and γ_max ≥ 0.
inline bool cbf_qp_input_valid(const CbfQpProblem& p) {
  if (!p.u_nom.allFinite() || !p.lo.allFinite() || !p.hi.allFinite()) return false;
  if (p.lo.x() > p.hi.x() || p.lo.y() > p.hi.y()) return false;
  if (p.rows.size() > static_cast<std::size_t>(kMaxQpRows)) return false;
  for (const CbfRow& r : p.rows) {
    if (!std::isfinite(r.c) || !r.g.allFinite() || !std::isfinite(r.alpha) || !std::isfinite(r.gamma_ref) ||
        !std::isfinite(r.gamma_max) || r.gamma_max < 0.0)
      return false;
  }
  return true;
}

/// The kInvalidInput answer: u = [clamp(0), clamp(0)] where the box is usable (else 0), γ = 0.
inline CbfQpSolution cbf_qp_invalid_solution(const CbfQpProblem& p) {
  CbfQpSolution s;
  s.status = QpStatus::kInvalidInput;
  for (int k = 0; k < 2; ++k) {
    const double lo = p.lo[k], hi = p.hi[k];
    s.u[k] = (std::isfinite(lo) && std::isfinite(hi) && lo <= hi) ? std::clamp(0.0, lo, hi) : 0.0;
  }
  s.num_rows = static_cast<int>(std::min<std::size_t>(p.rows.size(), kMaxQpRows));
  return s;
}

/// Fills objective, active_box (exact equality with a bound) and active_rows from u and γ.
/// A row counts as active when it is tight (relative 1e-9) and γ_j > γ_ref,j (or it cannot be
/// relaxed further: α_j ≤ 0 or γ_j at its cap).
inline void cbf_qp_finalize(const CbfQpProblem& p, CbfQpSolution& s) {
  const Vec2 du = s.u - p.u_nom;
  double obj = 0.5 * du.squaredNorm();
  s.active_box = 0;
  if (s.u.x() == p.lo.x()) s.active_box |= 1u;
  if (s.u.x() == p.hi.x()) s.active_box |= 2u;
  if (s.u.y() == p.lo.y()) s.active_box |= 4u;
  if (s.u.y() == p.hi.y()) s.active_box |= 8u;
  s.active_rows = 0;
  s.num_rows = static_cast<int>(p.rows.size());
  for (int j = 0; j < s.num_rows; ++j) {
    const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
    const double gj = s.gamma[j];
    obj += 0.5 * (gj - r.gamma_ref) * (gj - r.gamma_ref);
    const double lhs = r.c + r.g.dot(s.u) + r.alpha * gj;
    const double scale = std::abs(r.c) + std::abs(r.g.x() * s.u.x()) + std::abs(r.g.y() * s.u.y()) +
                         std::abs(r.alpha * gj);
    const bool tight = std::abs(lhs) <= 1e-9 * (1.0 + scale);
    const bool pushed = gj > r.gamma_ref * (1.0 + 1e-12) + 1e-15 || r.alpha <= 0.0 ||
                        (r.gamma_max > 0.0 && gj >= r.gamma_max);
    if (tight && pushed) ++s.active_rows;
  }
  s.objective = obj;
}

}  // namespace flockbox
