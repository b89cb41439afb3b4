#include "safety/cbf_qp_solve.hpp"

#include "safety/cgal_qp_solver.hpp"
#include "safety/fast_cbf_qp_solver.hpp"

namespace flockbox {

CbfQpSolution solve_cbf_qp(const CbfQpProblem& p, QpBackend backend) {
  CbfQpSolution s;
  if (backend == QpBackend::kCgal) {
    CgalExactQpSolver().solve(p, s);
  } else {
    thread_local FastCbfQpSolver fast;
    fast.solve(p, s);
  }
  return s;
}

}  // namespace flockbox
