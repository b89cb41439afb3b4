#pragma once
#include "safety/paper_filter.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {
/// The QP solver a scenario names (`safety.qp`): the fast structured solver, or CGAL's exact one.
QpSolveFn make_qp_solve_fn(QpBackendChoice choice);
}  // namespace flockbox
