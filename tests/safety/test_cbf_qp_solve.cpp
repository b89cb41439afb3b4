#include "safety/cbf_qp_solve.hpp"

#include <gtest/gtest.h>

using namespace flockbox;

TEST(QpBackend, BothBackendsSolveTheSameProblem) {
  CbfRow rows[2];
  rows[0] = CbfRow{-1.0, Vec2(1.0, 0.5), 0.5, 1.0, 0.0};
  rows[1] = CbfRow{0.3, Vec2(-0.2, 1.0), 2.0, 1.0, 0.0};
  CbfQpProblem p;
  p.u_nom = Vec2(1.5, -2.0);
  p.lo = Vec2(-2, -3);
  p.hi = Vec2(2, 3);
  p.rows = rows;
  const CbfQpSolution a = solve_cbf_qp(p, QpBackend::kFast);
  const CbfQpSolution b = solve_cbf_qp(p, QpBackend::kCgal);
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR((a.u - b.u).norm(), 0.0, 1e-9);
}
