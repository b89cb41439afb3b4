#pragma once
// Structure-exploiting CBF-QP solver. For rows with α_j > 0, no cap and γ_ref,j ≥ 0, γ is
// eliminated: γ_j*(u) = max(γ_ref,j, −(c_j + g_jᵀu)/α_j), leaving over the box
//
//   φ(u) = ½‖u − u_nom‖² + ½ Σ_j max(0, r_j(u))²,   r_j(u) = −(c_j/α_j + γ_ref,j) − (g_j/α_j)ᵀu.
//
// Newton-type active-set method: at u, with A = {j : r_j(u) > 0}, minimise the quadratic model
// of φ for pattern A over the box exactly (2×2 least squares by Givens QR; box patterns checked by
// KKT signs), then backtrack (Armijo) on φ along the segment. Stops when the KKT conditions of φ
// hold (relative 1e-12) or the step vanishes; once the pattern of the minimiser is found the step
// is exact, so this takes 1–5 iterations in practice.
//
// Delegated to the embedded DualActiveSetSolver (same answer, slower): any α_j ≤ 0, any γ cap,
// γ_ref < 0, |g_j/α_j| > 1e7 (ill-conditioned elimination), or the iteration cap / a failed line
// search. All workspace is fixed-size or allocated in the constructor: solve() never allocates.
// Invalid input (NaN/Inf, lo > hi, N > kMaxQpRows) → kInvalidInput with cbf_qp_invalid_solution.
#include "safety/cbf_qp_problem.hpp"
#include "safety/dual_active_set_solver.hpp"

namespace flockbox {

class FastCbfQpSolver {
 public:
  FastCbfQpSolver() = default;

  QpStatus solve(const CbfQpProblem& p, CbfQpSolution& out);
  CbfQpSolution solve(const CbfQpProblem& p) {
    CbfQpSolution s;
    solve(p, s);
    return s;
  }

  /// Solves handed to the dual active-set solver since construction.
  long delegated() const { return delegated_; }

  int max_iterations = 30;

 private:
  double phi(const Vec2& u, const Vec2& u_nom, int n) const;
  QpStatus delegate(const CbfQpProblem& p, CbfQpSolution& out);

  DualActiveSetSolver dual_;
  double gh_[kMaxQpRows][2] = {};  // g_j / α_j
  double bh_[kMaxQpRows] = {};     // c_j / α_j + γ_ref,j
  long delegated_ = 0;
};

}  // namespace flockbox
