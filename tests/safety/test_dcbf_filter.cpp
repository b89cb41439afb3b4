// filter "dcbf": the k nearest neighbours (by μ) are the constrained ones, each row is the linearised
// one-step condition h(x_{t+1}) ≥ (1 − α) h(x_t) with the agent's own half (checked against the
// barrier evaluated at the predicted step), the slack is the only way a row is violated, and the
// defined behaviours.
#include "safety/dcbf_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "safety/obstacle_guard.hpp"
#include "safety_scene.hpp"

namespace flockbox {
namespace {

SafetyParams dcbf_params() {
  SafetyParams p = DefaultSafetyParamsDef();
  p.r = 3.0;
  p.d_r = 0.3;
  p.dt = 0.01;
  p.band_margin = 1e-3 * (p.r - p.d_r);
  return p;
}

TEST(DcbfFilter, ConstrainsTheKNearestNeighbours) {
  Rng rng(12);
  const test::SafetyScene sc = test::random_safety_scene(rng, 14, 100.0, 2.0);  // everyone a neighbour
  DcbfParams dp = DefaultDcbfParams();
  dp.neighbors = 5;
  const DcbfFilter f(dcbf_params(), QpBackend::kFast, dp);
  const AgentSafetyInput in = test::agent_input(sc, 3);
  const std::vector<int> idx = f.constrained(in);
  ASSERT_EQ(idx.size(), 5u);
  double worst_in = 0.0, best_out = 1e300;
  for (std::size_t k = 0; k < sc.msgs[3].size(); ++k) {
    const double mu = (sc.msgs[3][k].grad - sc.selves[3].grad).norm();
    const bool chosen = std::find(idx.begin(), idx.end(), static_cast<int>(k)) != idx.end();
    if (chosen) worst_in = std::max(worst_in, mu);
    else best_out = std::min(best_out, mu);
  }
  EXPECT_LE(worst_in, best_out);
  EXPECT_EQ(f.rows(in).size(), 10u);
}

TEST(DcbfFilter, RowsAreTheLinearisedOneStepConditionOwnHalf) {
  Rng rng(13);
  const SafetyParams p = dcbf_params();
  const DcbfFilter f(p, QpBackend::kFast);
  const double al = DefaultDcbfParams().alpha, lo = p.d_r + p.band_margin, up = p.r - p.band_margin;
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const test::SafetyScene sc = test::random_safety_scene(rng, 5, 3.0, 1.5);
    for (int i = 0; i < 5; ++i) {
      const AgentSafetyInput in = test::agent_input(sc, i);
      const auto rows = f.rows(in);
      const auto idx = f.constrained(in);
      const OwnMeasurement& s = sc.selves[i];
      const Vec2 u(rng.uniform(-2, 2), rng.uniform(-3, 3));
      const Vec2 o = heading(s.theta), on(-o.y(), o.x());
      const Vec2 dp = p.dt * s.v * o + p.dt * p.dt * u.x() * o + 0.5 * s.v * p.dt * p.dt * u.y() * on;
      for (std::size_t r = 0; r < idx.size(); ++r) {
        const Vec2 x = sc.msgs[i][static_cast<std::size_t>(idx[r])].grad - s.grad;
        const Vec2 x1 = x - s.hess * dp;  // own half of the step only
        const double h_lo = x.squaredNorm() - lo * lo, h_lo1 = x1.squaredNorm() - lo * lo;
        const double h_up = up * up - x.squaredNorm(), h_up1 = up * up - x1.squaredNorm();
        const double second = (s.hess * dp).squaredNorm();  // the linearisation drops ‖Δ‖²
        // row = α h/2 + (h(x1) − h(x)) up to the second-order term.
        EXPECT_NEAR(rows[2 * r].c + rows[2 * r].g.dot(u), 0.5 * al * h_lo + (h_lo1 - h_lo - second), 1e-12 * (1 + std::abs(h_lo)));
        EXPECT_NEAR(rows[2 * r + 1].c + rows[2 * r + 1].g.dot(u), 0.5 * al * h_up + (h_up1 - h_up + second),
                    1e-12 * (1 + std::abs(h_up)));
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

TEST(DcbfFilter, OnlyTheSlackViolatesARowAndTheBoxHolds) {
  Rng rng(14);
  const SafetyParams p = dcbf_params();
  DcbfFilter f(p, QpBackend::kFast);
  const double w = DefaultDcbfParams().slack_weight;
  int slack_used = 0, total = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + static_cast<int>(rng.index(8));
    const test::SafetyScene sc = test::random_safety_scene(rng, n, 3.0, 1.5);
    for (int i = 0; i < n; ++i) {
      const AgentSafetyInput in = test::agent_input(sc, i);
      FilterResult r;
      f.filter(in, r);
      ASSERT_FALSE(r.infeasible);
      EXPECT_GE(r.a, p.a_min);
      EXPECT_LE(r.a, p.a_max);
      EXPECT_GE(r.omega, p.omega_min);
      EXPECT_LE(r.omega, p.omega_max);
      const auto rows = f.rows(in);
      const auto idx = f.constrained(in);
      double largest = 0.0;
      for (std::size_t k = 0; k < idx.size(); ++k) largest = std::max(largest, r.neighbors[static_cast<std::size_t>(idx[k])].gamma);
      EXPECT_EQ(r.slack, largest) << trial;  // no obstacles here: the pairs' slacks are all there is
      if (r.slack > 0.0) {
        EXPECT_FALSE(certificate_holds(r)) << trial;  // "optimal", yet a row is violated
      }
      EXPECT_EQ(r.status, QpStatus::kOptimal);
      for (std::size_t k = 0; k < idx.size(); ++k) {
        const double s = r.neighbors[static_cast<std::size_t>(idx[k])].gamma;  // violation allowed (row units)
        for (int e = 0; e < 2; ++e) {
          const CbfRow& row = rows[2 * k + static_cast<std::size_t>(e)];
          EXPECT_GE(row.c + row.g.dot(Vec2(r.a, r.omega)) + s, -1e-9 * (1 + std::abs(row.c))) << trial;
          ++total;
        }
        slack_used += s > 0.0;
      }
    }
  }
  EXPECT_GT(total, 500);
  EXPECT_GT(slack_used, 0);  // the slack and certificate checks above were exercised
  std::printf("dcbf: rows %d, pairs using slack %d (w = %g)\n", total, slack_used, w);
}

TEST(DcbfFilter, DefinedBehaviours) {
  SafetyParams p = dcbf_params();
  DcbfFilter f(p, QpBackend::kFast);
  OwnMeasurement s;
  s.grad = Vec2(1, 0);
  s.hess = -2.0 * Mat2::Identity();
  s.v = -0.3;
  AgentSafetyInput in;
  in.view = LocalView{s, {}};
  in.v_nom = 0.2;
  in.omega_nom = -7.0;
  FilterResult r;
  f.filter(in, r);
  EXPECT_NEAR(r.a, std::min(p.a_max, p.k_a * (0.2 + 0.3)), 1e-9);
  EXPECT_NEAR(r.omega, p.omega_min, 1e-9);
  EXPECT_EQ(r.slack, 0.0);  // no neighbour: no row, nothing relaxed
  EXPECT_TRUE(certificate_holds(r));
  in.omega_nom = std::numeric_limits<double>::infinity();
  r = FilterResult{};
  f.filter(in, r);
  EXPECT_TRUE(r.nan_input);
  EXPECT_FALSE(certificate_holds(r));  // the brake fallback certifies nothing
  EXPECT_EQ(r.a, std::min(p.brake, 0.3 / p.dt));
  EXPECT_THROW(DcbfFilter(p, QpBackend::kFast, DcbfParams{0, 0.2, 1e3}), std::invalid_argument);
  EXPECT_THROW(DcbfFilter(p, QpBackend::kFast, DcbfParams{8, 1.5, 1e3}), std::invalid_argument);
  EXPECT_THROW(DcbfFilter(p, QpBackend::kFast, DcbfParams{8, 0.2, 0.0}), std::invalid_argument);
  // An obstacle row: α h_o + bᵀΔp(u) ≥ 0 with h_o = distance − margin.
  ObstacleGuard g(p, DefaultObstacleGuardDef());
  const std::vector<SensedObstacle> obs = {{0, Vec2(1.0, 0.0), 0.4}};
  in.omega_nom = 0.0;
  in.obstacles = obs;
  in.guard = &g;
  const auto rows = f.rows(in);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].c, DefaultDcbfParams().alpha * (0.4 - DefaultObstacleGuardDef().margin) + (-1.0) * (p.dt * s.v), 1e-15);
}

}  // namespace
}  // namespace flockbox
