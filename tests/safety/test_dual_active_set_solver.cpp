#include "safety/dual_active_set_solver.hpp"

#include <gtest/gtest.h>

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include "core/random.hpp"
#include "safety/cgal_qp_solver.hpp"
#include "safety/qp_instances.hpp"

namespace flockbox {
namespace {

// Random dense QP: G = MᵀM + 0.1 I, m inequalities around a random point (feasible by design).
TEST(DualActiveSetSolver, RandomGeneralQpsMatchCgal) {
  Rng rng(5);
  DualActiveSetSolver s(12, 2, 30);
  double worst = 0.0;
  for (int t = 0; t < 300; ++t) {
    const int n = 2 + static_cast<int>(rng.index(7)), m = 1 + static_cast<int>(rng.index(20)),
              me = static_cast<int>(rng.index(2));
    Eigen::MatrixXd M(n, n), CI(n, m), CE(n, me);
    Eigen::VectorXd a(n), bi(m), be(me), x0(n), z(n);
    for (int i = 0; i < n; ++i) {
      a(i) = 3.0 * rng.normal();
      x0(i) = rng.normal();
      for (int k = 0; k < n; ++k) M(i, k) = rng.normal();
    }
    const Eigen::MatrixXd G = M.transpose() * M + 0.1 * Eigen::MatrixXd::Identity(n, n);
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < n; ++i) CI(i, j) = rng.normal();
      bi(j) = CI.col(j).dot(x0) - rng.uniform(0.0, 1.0);
    }
    for (int j = 0; j < me; ++j) {
      for (int i = 0; i < n; ++i) CE(i, j) = rng.normal();
      be(j) = CE.col(j).dot(x0);
    }
    ASSERT_EQ(s.solve(G, a, CE, be, CI, bi, z), QpStatus::kOptimal) << t;
    CGAL::Quadratic_program<double> qp(CGAL::LARGER, false, 0.0, false, 0.0);
    for (int i = 0; i < n; ++i) {
      qp.set_c(i, a(i));
      for (int k = 0; k <= i; ++k) qp.set_d(i, k, G(i, k));  // set_d takes 2D = G (lower triangle)
    }
    for (int j = 0; j < m; ++j) {
      for (int i = 0; i < n; ++i) qp.set_a(i, j, CI(i, j));
      qp.set_b(j, bi(j));
    }
    for (int j = 0; j < me; ++j) {
      for (int i = 0; i < n; ++i) qp.set_a(i, m + j, CE(i, j));
      qp.set_b(m + j, be(j));
      qp.set_r(m + j, CGAL::EQUAL);
    }
    const auto sol = CGAL::solve_quadratic_program(qp, CGAL::Gmpzf());
    ASSERT_TRUE(sol.is_optimal());
    auto it = sol.variable_values_begin();
    for (int i = 0; i < n; ++i, ++it) worst = std::max(worst, std::abs(z(i) - CGAL::to_double(*it)) / (1.0 + std::abs(z(i))));
  }
  EXPECT_LE(worst, 1e-8);
}

TEST(DualActiveSetSolver, DetectsInfeasibility) {
  DualActiveSetSolver s(2, 0, 4);
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(2, 2), CI(2, 2), CE(2, 0);
  Eigen::VectorXd a = Eigen::VectorXd::Zero(2), bi(2), be(0), z(2);
  CI << 1, -1, 0, 0;  // x ≥ 1 and −x ≥ 0
  bi << 1, 0;
  EXPECT_EQ(s.solve(G, a, CE, be, CI, bi, z), QpStatus::kInfeasible);
  bi << 1, -2;  // 1 ≤ x ≤ 2 → x = 1
  EXPECT_EQ(s.solve(G, a, CE, be, CI, bi, z), QpStatus::kOptimal);
  EXPECT_NEAR(z(0), 1.0, 1e-15);
  EXPECT_NEAR(z(1), 0.0, 1e-15);
  EXPECT_EQ(s.num_active(), 1);
  EXPECT_NEAR(s.active_multiplier(0), 1.0, 1e-15);
  Eigen::MatrixXd bad = -G;
  EXPECT_EQ(s.solve(bad, a, CE, be, CI, bi, z), QpStatus::kInvalidInput);
}

TEST(DualActiveSetSolver, CbfAdapterMatchesCgalIncludingInfeasible) {
  Rng rng(17);
  DualActiveSetSolver s;
  const CgalExactQpSolver ex;
  int infeasible = 0;
  for (int t = 0; t < 600; ++t) {
    const auto fam = t % 3 == 0 ? testing::QpFamily::kNonPositiveAlpha
                     : t % 3 == 1 ? testing::QpFamily::kGammaCap : testing::QpFamily::kGeneric;
    const testing::QpInstance q = testing::random_instance(rng, fam);
    const CbfQpSolution a = s.solve_cbf(q.problem()), b = ex.solve(q.problem());
    ASSERT_EQ(a.status, b.status) << t;
    if (a.status == QpStatus::kInfeasible) {
      ++infeasible;
      EXPECT_EQ(a.u, q.u_nom.cwiseMax(q.lo).cwiseMin(q.hi));
    }
    EXPECT_LE((a.u - b.u).norm(), 1e-9 * (1.0 + b.u.norm())) << t;
    for (std::size_t j = 0; j < q.rows.size(); ++j) EXPECT_NEAR(a.gamma[j], b.gamma[j], 1e-8 * (1 + std::abs(b.gamma[j])));
    EXPECT_EQ(a.active_box, b.active_box) << t;
  }
  EXPECT_GT(infeasible, 0);
}

}  // namespace
}  // namespace flockbox
