#include "safety/cgal_qp_solver.hpp"

#include <gtest/gtest.h>

namespace flockbox {
namespace {

TEST(CgalExactQpSolver, NoRowsIsBoxProjection) {
  const CbfQpSolution s = CgalExactQpSolver().solve(CbfQpProblem{Vec2(3.0, 0.25), Vec2(-1, -1), Vec2(1, 1), {}});
  EXPECT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_EQ(s.u, Vec2(1.0, 0.25));
  EXPECT_EQ(s.active_box, 2u);
  EXPECT_DOUBLE_EQ(s.objective, 2.0);  // ½·2² — checks the D = ½·Hessian convention
}

TEST(CgalExactQpSolver, SingleRowClosedForm) {
  // c = −1, g = [1, 0], α = 1, γ_ref = 0: minimise ½a² + ½γ² s.t. a + γ ≥ 1 → a = γ = ½.
  const CbfRow row{-1.0, Vec2(1.0, 0.0), 1.0, 0.0, 0.0};
  const CbfQpSolution s = CgalExactQpSolver().solve(CbfQpProblem{Vec2(0, 0), Vec2(-2, -2), Vec2(2, 2), std::span(&row, 1)});
  ASSERT_EQ(s.status, QpStatus::kOptimal);
  EXPECT_DOUBLE_EQ(s.u.x(), 0.5);
  EXPECT_DOUBLE_EQ(s.u.y(), 0.0);
  EXPECT_DOUBLE_EQ(s.gamma[0], 0.5);
  EXPECT_EQ(s.active_rows, 1);
  EXPECT_DOUBLE_EQ(s.objective, 0.25);
}

TEST(CgalExactQpSolver, InactiveRowKeepsGammaRef) {
  const CbfRow row{5.0, Vec2(1.0, 1.0), 2.0, 1.0, 0.0};
  const CbfQpSolution s =
      CgalExactQpSolver().solve(CbfQpProblem{Vec2(0.5, -0.5), Vec2(-1, -1), Vec2(1, 1), std::span(&row, 1)});
  EXPECT_EQ(s.u, Vec2(0.5, -0.5));
  EXPECT_EQ(s.gamma[0], 1.0);
  EXPECT_EQ(s.active_rows, 0);
  EXPECT_EQ(s.objective, 0.0);
}

TEST(CgalExactQpSolver, CapAndNonPositiveAlpha) {
  // γ ≤ 0.25 with a + γ ≥ 1, a ≤ 2: a = 0.75.
  CbfRow row{-1.0, Vec2(1.0, 0.0), 1.0, 0.0, 0.25};
  CbfQpSolution s = CgalExactQpSolver().solve(CbfQpProblem{Vec2(0, 0), Vec2(-2, -2), Vec2(2, 2), std::span(&row, 1)});
  EXPECT_DOUBLE_EQ(s.u.x(), 0.75);
  EXPECT_DOUBLE_EQ(s.gamma[0], 0.25);
  // α = −1: a − γ ≥ 3 needs a ≥ 3 > 2: infeasible, box minimiser returned.
  row = CbfRow{-3.0, Vec2(1.0, 0.0), -1.0, 1.0, 0.0};
  s = CgalExactQpSolver().solve(CbfQpProblem{Vec2(0, 0), Vec2(-2, -2), Vec2(2, 2), std::span(&row, 1)});
  EXPECT_EQ(s.status, QpStatus::kInfeasible);
  EXPECT_EQ(s.u, Vec2(0.0, 0.0));
  EXPECT_EQ(s.gamma[0], 1.0);
}

TEST(CgalExactQpSolver, InvalidInput) {
  EXPECT_EQ(CgalExactQpSolver().solve(CbfQpProblem{Vec2(0, 0), Vec2(1, 0), Vec2(0, 1), {}}).status,
            QpStatus::kInvalidInput);
}

}  // namespace
}  // namespace flockbox
