#include "sim/qp_backend.hpp"

#include <memory>

#include "safety/cgal_qp_solver.hpp"
#include "safety/fast_cbf_qp_solver.hpp"

namespace flockbox {

QpSolveFn make_qp_solve_fn(QpBackendChoice choice) {
  if (choice == QpBackendChoice::kCgal) {
    auto solver = std::make_shared<CgalExactQpSolver>();
    return [solver](const CbfQpProblem& p) { return solver->solve(p); };
  }
  auto solver = std::make_shared<FastCbfQpSolver>();
  return [solver](const CbfQpProblem& p) { return solver->solve(p); };
}

}  // namespace flockbox
