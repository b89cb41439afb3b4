#pragma once
// Exact reference for the CBF-QP: CGAL::solve_quadratic_program over CGAL::Gmpzf (exact
// arithmetic on the double inputs). Slow (~10–100 µs per QP); the `qp: "cgal"` backend and the
// oracle of the solver tests.
#include "safety/cbf_qp_problem.hpp"

namespace flockbox {

class CgalExactQpSolver {
 public:
  /// kOptimal: the exact minimiser rounded to double. kInfeasible: the same point as
  /// DualActiveSetSolver (u = clamp(u_nom), γ = clamp(γ_ref, 0, γ_max)). kInvalidInput: see
  /// cbf_qp_invalid_solution. iterations is CGAL's pivot count.
  QpStatus solve(const CbfQpProblem& p, CbfQpSolution& out) const;
  CbfQpSolution solve(const CbfQpProblem& p) const {
    CbfQpSolution s;
    solve(p, s);
    return s;
  }
};

}  // namespace flockbox
