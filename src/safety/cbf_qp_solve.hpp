#pragma once
// One entry point for both CBF-QP backends (scenario key `qp`).
#include "safety/cbf_qp_problem.hpp"

namespace flockbox {

/// kFast: FastCbfQpSolver (thread-local instance, allocation-free after first use);
/// kCgal: CgalExactQpSolver. Statuses and fallback points as documented by each solver.
CbfQpSolution solve_cbf_qp(const CbfQpProblem& p, QpBackend backend);

}  // namespace flockbox
