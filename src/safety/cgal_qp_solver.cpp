#include "safety/cgal_qp_solver.hpp"

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include <algorithm>

namespace flockbox {

QpStatus CgalExactQpSolver::solve(const CbfQpProblem& p, CbfQpSolution& out) const {
  if (!cbf_qp_input_valid(p)) {
    out = cbf_qp_invalid_solution(p);
    return out.status;
  }
  const int N = static_cast<int>(p.rows.size());
  // CGAL minimises xᵀDx + cᵀx + c0 and set_d(i, j, v) sets 2D_ij: pass the Hessian (I) itself.
  CGAL::Quadratic_program<double> qp(CGAL::LARGER, false, 0.0, false, 0.0);
  for (int k = 0; k < 2; ++k) {
    qp.set_l(k, true, p.lo[k]);
    qp.set_u(k, true, p.hi[k]);
    qp.set_d(k, k, 1.0);
    qp.set_c(k, -p.u_nom[k]);
  }
  double c0 = 0.5 * p.u_nom.squaredNorm();
  for (int j = 0; j < N; ++j) {
    const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
    const int v = 2 + j;
    qp.set_l(v, true, 0.0);
    if (r.gamma_max > 0.0) qp.set_u(v, true, r.gamma_max);
    qp.set_d(v, v, 1.0);
    qp.set_c(v, -r.gamma_ref);
    c0 += 0.5 * r.gamma_ref * r.gamma_ref;
    qp.set_a(0, j, r.g.x());
    qp.set_a(1, j, r.g.y());
    qp.set_a(v, j, r.alpha);
    qp.set_b(j, -r.c);
    qp.set_r(j, CGAL::LARGER);
  }
  qp.set_c0(c0);
  const CGAL::Quadratic_program_solution<CGAL::Gmpzf> sol = CGAL::solve_quadratic_program(qp, CGAL::Gmpzf());
  out = CbfQpSolution{};
  out.iterations = sol.number_of_iterations();
  if (sol.is_optimal()) {
    out.status = QpStatus::kOptimal;
    auto it = sol.variable_values_begin();
    for (int i = 0; i < 2 + N; ++i, ++it) {
      const double v = CGAL::to_double(*it);
      if (i < 2)
        out.u[i] = v;
      else
        out.gamma[i - 2] = v;
    }
  } else {
    // Infeasible (unbounded cannot occur: the objective is strictly convex).
    out.status = sol.is_infeasible() ? QpStatus::kInfeasible : QpStatus::kMaxIterations;
    out.u = p.u_nom.cwiseMax(p.lo).cwiseMin(p.hi);
    for (int j = 0; j < N; ++j) {
      const CbfRow& r = p.rows[static_cast<std::size_t>(j)];
      double g = std::max(r.gamma_ref, 0.0);
      if (r.gamma_max > 0.0) g = std::min(g, r.gamma_max);
      out.gamma[j] = g;
    }
  }
  cbf_qp_finalize(p, out);
  return out.status;
}

}  // namespace flockbox
