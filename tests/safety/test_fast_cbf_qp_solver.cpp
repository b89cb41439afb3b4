#include "safety/fast_cbf_qp_solver.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <new>

#include "safety/cbf_qp_solve.hpp"
#include "safety/cgal_qp_solver.hpp"
#include "safety/dual_active_set_solver.hpp"
#include "safety/qp_instances.hpp"

// Allocation counter: counts operator new while g_count_allocs is set.
namespace {
std::atomic<bool> g_count_allocs{false};
std::atomic<long> g_allocs{0};
}  // namespace
__attribute__((noinline)) void* operator new(std::size_t n) {
  if (g_count_allocs.load(std::memory_order_relaxed)) g_allocs.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
__attribute__((noinline)) void operator delete(void* p) noexcept { std::free(p); }
__attribute__((noinline)) void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace flockbox {
namespace {

using testing::QpFamily;
using testing::QpInstance;

// Error scale for u: its magnitude; for γ_j: its magnitude plus the u error amplified by ‖g_j‖/α_j.
double u_scale(const CbfQpProblem& p) {
  return 1.0 + p.u_nom.cwiseAbs().maxCoeff() + p.lo.cwiseAbs().maxCoeff() + p.hi.cwiseAbs().maxCoeff();
}

// KKT residual of a fast solution for rows with α > 0, no caps, γ_ref ≥ 0 (the eliminated form).
double kkt_residual(const CbfQpProblem& p, const CbfQpSolution& s) {
  Vec2 res = s.u - p.u_nom;
  double worst = 0.0, terms = u_scale(p);  // terms: magnitude of the stationarity sum
  for (std::size_t j = 0; j < p.rows.size(); ++j) {
    const CbfRow& r = p.rows[j];
    const double lam = (s.gamma[j] - r.gamma_ref) / r.alpha;  // multiplier of the row
    const double slack = r.c + r.g.dot(s.u) + r.alpha * s.gamma[j];
    const double sc = 1.0 + std::abs(r.c) + r.g.norm() * s.u.norm() + std::abs(r.alpha * s.gamma[j]);
    worst = std::max(worst, std::max(0.0, -slack) / sc);            // primal feasibility
    worst = std::max(worst, std::max(0.0, -lam) / (1.0 + std::abs(lam)));  // dual feasibility
    if (lam > 0.0) worst = std::max(worst, std::abs(slack) / sc);    // complementarity
    res -= lam * r.g;
    // λ_j g_j = r_j ĝ_j (ĝ = g/α) is computed from terms of size (|c|/α + γ_ref + ‖ĝ‖‖u‖)‖ĝ‖.
    const double gh = r.g.norm() / r.alpha;
    terms += std::abs(lam) * r.g.norm() + (std::abs(r.c) / r.alpha + r.gamma_ref + gh * s.u.norm()) * gh;
  }
  for (int k = 0; k < 2; ++k) {
    double v = std::abs(res[k]);
    if (p.lo[k] == p.hi[k]) v = 0.0;
    else if (s.u[k] == p.lo[k]) v = std::max(0.0, -res[k]);
    else if (s.u[k] == p.hi[k]) v = std::max(0.0, res[k]);
    else if (s.u[k] < p.lo[k] || s.u[k] > p.hi[k]) v = 1.0;
    worst = std::max(worst, v / terms);
  }
  return worst;
}

TEST(FastCbfQpSolver, MatchesCgalOnRandomFamilies) {
  // CGAL Gmpzf costs ~1 ms at N ≤ 10 and seconds at N = 64: many20 gets few exact checks,
  // many64 is checked against the dual solver and KKT below.
  constexpr int kPerFamily = 910;
  FastCbfQpSolver fast;
  const CgalExactQpSolver exact;
  Rng rng(20240611);
  int total = 0, infeasible = 0;
  for (int f = 0; f < static_cast<int>(QpFamily::kCount); ++f) {
    const auto fam = static_cast<QpFamily>(f);
    if (fam == QpFamily::kMany64) continue;
    const int count = fam == QpFamily::kMany20 ? 20 : kPerFamily;
    double max_du = 0.0, max_dg = 0.0, max_kkt = 0.0;
    int max_it = 0;
    for (int i = 0; i < count; ++i, ++total) {
      const QpInstance inst = testing::random_instance(rng, fam);
      const CbfQpProblem p = inst.problem();
      const CbfQpSolution a = fast.solve(p);
      const CbfQpSolution b = exact.solve(p);
      ASSERT_EQ(a.status, b.status) << testing::family_name(fam) << " #" << i;
      ASSERT_EQ(a.num_rows, static_cast<int>(p.rows.size()));
      if (b.status != QpStatus::kOptimal) {
        ++infeasible;
        continue;
      }
      const double us = u_scale(p);
      const double du = (a.u - b.u).cwiseAbs().maxCoeff() / us;
      max_du = std::max(max_du, du);
      for (std::size_t j = 0; j < p.rows.size(); ++j) {
        const CbfRow& r = p.rows[j];
        const double amp = r.alpha > 0.0 ? std::min(r.g.norm() / r.alpha, 1e6) : 1.0;
        const double dg = std::abs(a.gamma[j] - b.gamma[j]) / (1.0 + std::abs(b.gamma[j]) + amp * us);
        max_dg = std::max(max_dg, dg);
      }
      EXPECT_NEAR(a.objective, b.objective, 1e-9 * (1.0 + std::abs(b.objective))) << testing::family_name(fam);
      bool eliminated = true;
      for (const CbfRow& r : p.rows) eliminated = eliminated && r.alpha > 0.0 && r.gamma_max == 0.0;
      if (eliminated) max_kkt = std::max(max_kkt, kkt_residual(p, a));
      max_it = std::max(max_it, a.iterations);
    }
    std::printf("%-12s max|du|/s=%.2e max|dgamma|/s=%.2e kkt=%.2e max_iter=%d\n", testing::family_name(fam), max_du,
                max_dg, max_kkt, max_it);
    EXPECT_LE(max_du, 1e-9) << testing::family_name(fam);
    EXPECT_LE(max_dg, 1e-9) << testing::family_name(fam);
    EXPECT_LE(max_kkt, 1e-9) << testing::family_name(fam);
  }
  std::printf("instances=%d infeasible=%d delegated=%ld\n", total, infeasible, fast.delegated());
  EXPECT_GE(total, 10000);
  EXPECT_GT(infeasible, 0);  // the α ≤ 0 family must exercise infeasibility
}

TEST(FastCbfQpSolver, MatchesDualSolverAt64Rows) {
  FastCbfQpSolver fast;
  DualActiveSetSolver dual;
  Rng rng(99);
  double max_du = 0.0, max_kkt = 0.0;
  for (int i = 0; i < 300; ++i) {
    const QpInstance q = testing::random_instance(rng, QpFamily::kMany64);
    const CbfQpProblem p = q.problem();
    const CbfQpSolution a = fast.solve(p), b = dual.solve_cbf(p);
    ASSERT_EQ(a.status, QpStatus::kOptimal);
    ASSERT_EQ(b.status, QpStatus::kOptimal);
    max_du = std::max(max_du, (a.u - b.u).cwiseAbs().maxCoeff() / u_scale(p));
    max_kkt = std::max(max_kkt, kkt_residual(p, a));
  }
  EXPECT_LE(max_du, 1e-9);
  EXPECT_LE(max_kkt, 1e-9);
}

TEST(FastCbfQpSolver, ClosedFormSingleRow) {
  // One row a ≥ 1 with α = 1, γ_ref = 0, c = −1, g = [1, 0]: φ = ½(a−a_nom)² + ½max(0, 1 − a)², a_nom = 0 → a = ½.
  const CbfRow row{-1.0, Vec2(1.0, 0.0), 1.0, 0.0, 0.0};
  FastCbfQpSolver s;
  const CbfQpSolution x = s.solve(CbfQpProblem{Vec2(0.0, 0.3), Vec2(-2, -2), Vec2(2, 2), std::span(&row, 1)});
  EXPECT_EQ(x.status, QpStatus::kOptimal);
  EXPECT_NEAR(x.u.x(), 0.5, 1e-15);
  EXPECT_NEAR(x.u.y(), 0.3, 1e-15);
  EXPECT_NEAR(x.gamma[0], 0.5, 1e-15);
  EXPECT_EQ(x.active_rows, 1);
  EXPECT_EQ(x.active_box, 0);
  EXPECT_NEAR(x.objective, 0.25, 1e-15);
  EXPECT_EQ(s.delegated(), 0);
}

TEST(FastCbfQpSolver, BoxBitsAndInvalidInput) {
  FastCbfQpSolver s;
  CbfQpProblem p{Vec2(5.0, -5.0), Vec2(-1, -2), Vec2(1, 2), {}};
  CbfQpSolution x = s.solve(p);
  EXPECT_EQ(x.status, QpStatus::kOptimal);
  EXPECT_EQ(x.u, Vec2(1.0, -2.0));
  EXPECT_EQ(x.active_box, 2u | 4u);
  p.u_nom.x() = std::numeric_limits<double>::quiet_NaN();
  x = s.solve(p);
  EXPECT_EQ(x.status, QpStatus::kInvalidInput);
  EXPECT_EQ(x.u, Vec2(0.0, 0.0));
  p.u_nom.x() = 0.0;
  p.lo = Vec2(0.5, 0.0);
  p.hi = Vec2(0.0, 1.0);
  EXPECT_EQ(s.solve(p).status, QpStatus::kInvalidInput);
  const CbfRow bad{std::numeric_limits<double>::infinity(), Vec2(1, 0), 1, 1, 0};
  EXPECT_EQ(s.solve(CbfQpProblem{Vec2(0, 0), Vec2(-1, -1), Vec2(1, 1), std::span(&bad, 1)}).status,
            QpStatus::kInvalidInput);
  std::vector<CbfRow> many(kMaxQpRows + 1);
  EXPECT_EQ(s.solve(CbfQpProblem{Vec2(0, 0), Vec2(-1, -1), Vec2(1, 1), many}).status, QpStatus::kInvalidInput);
}

TEST(FastCbfQpSolver, InfeasibleReturnsBoxMinimiser) {
  // α = 0 row needs a ≥ 3 but a ≤ 2.
  const CbfRow row{-3.0, Vec2(1.0, 0.0), 0.0, 1.0, 0.0};
  FastCbfQpSolver s;
  const CbfQpSolution x = s.solve(CbfQpProblem{Vec2(5.0, 0.5), Vec2(-2, -2), Vec2(2, 2), std::span(&row, 1)});
  EXPECT_EQ(x.status, QpStatus::kInfeasible);
  EXPECT_EQ(x.u, Vec2(2.0, 0.5));
  EXPECT_EQ(x.gamma[0], 1.0);
}

TEST(FastCbfQpSolver, SolveDoesNotAllocate) {
  FastCbfQpSolver fast;
  CbfQpSolution out;
  Rng rng(7);
  std::vector<QpInstance> insts;
  for (int f = 0; f < static_cast<int>(QpFamily::kCount); ++f)
    for (int i = 0; i < 50; ++i) insts.push_back(testing::random_instance(rng, static_cast<QpFamily>(f)));
  std::vector<CbfQpProblem> probs;
  for (const auto& q : insts) probs.push_back(q.problem());
  g_allocs = 0;
  g_count_allocs = true;
  for (const auto& p : probs) fast.solve(p, out);
  g_count_allocs = false;
  EXPECT_EQ(g_allocs.load(), 0);
  EXPECT_GT(fast.delegated(), 0);  // the dual path was exercised too
}

TEST(FastCbfQpSolver, BackendEntryPointAgrees) {
  Rng rng(11);
  for (int i = 0; i < 50; ++i) {
    const QpInstance q = testing::realistic_instance(rng, 6);
    const CbfQpSolution a = solve_cbf_qp(q.problem(), QpBackend::kFast);
    const CbfQpSolution b = solve_cbf_qp(q.problem(), QpBackend::kCgal);
    EXPECT_EQ(a.status, b.status);
    EXPECT_LE((a.u - b.u).norm(), 1e-9);
    EXPECT_EQ(a.active_rows, b.active_rows);
  }
}

}  // namespace
}  // namespace flockbox
