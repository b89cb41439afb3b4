// filter "si_barrier": the rows are half of each pair's barrier derivative at the look-ahead points
// (checked against finite differences), the QP solution satisfies every row and the box, the
// look-ahead band is the centres' band shrunk by 2·L·l, and the defined behaviours.
#include "safety/si_barrier_filter.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "safety/obstacle_guard.hpp"
#include "safety/paper_filter.hpp"
#include "safety_scene.hpp"

namespace flockbox {
namespace {

SafetyParams si_params(double lipschitz) {
  SafetyParams p = DefaultSafetyParamsDef();
  p.r = 3.0;
  p.d_r = 0.3;
  p.dt = 0.01;
  p.lipschitz = lipschitz;
  return p;
}

TEST(SiBarrierFilter, RowsAreHalfTheBarrierDerivativeAtTheLookAheadPoints) {
  Rng rng(8);
  int checked = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const test::SafetyScene sc = test::random_safety_scene(rng, 4, 3.0, 1.5);
    const SafetyParams p = si_params(sc.lipschitz());
    const SiBarrierFilter f(p, QpBackend::kFast);
    const double l = DefaultSiBarrierParams().projection;
    for (int i = 0; i < 4; ++i) {
      const AgentSafetyInput in = test::agent_input(sc, i);
      const auto rows = f.rows(in);
      ASSERT_EQ(rows.size(), sc.msgs[i].size());
      const OwnMeasurement& s = sc.selves[i];
      for (std::size_t k = 0; k < sc.msgs[i].size(); ++k) {
        const NeighborMessage& nb = sc.msgs[i][k];
        const Vec2 gj = nb.grad + l * (nb.hess * heading(nb.theta));
        const Vec2 u(rng.uniform(-2, 2), rng.uniform(-3, 3));
        // Own look-ahead point moving with ż_i = o v' + o⊥ l ω for a short τ (quadratic J: exact gradients).
        const Vec2 o = heading(s.theta), on(-o.y(), o.x());
        const Vec2 zdot = o * (s.v + u.x() * p.dt) + on * (l * u.y());
        auto h_lo = [&](double tau) {
          const Vec2 gi = s.grad + l * (s.hess * o) + tau * (s.hess * zdot);
          return (gj - gi).squaredNorm() - f.lower_radius() * f.lower_radius();
        };
        const double tau = 1e-6;
        const double dh = (h_lo(tau) - h_lo(-tau)) / (2 * tau);
        const Vec2 x = gj - s.grad - l * (s.hess * o);
        const double row = rows[k].c + rows[k].g.dot(u);
        if (f.lower_row(x)) {
          EXPECT_LT(x.norm(), 0.5 * (f.lower_radius() + f.upper_radius()));
          EXPECT_NEAR(row - 0.5 * alpha_of(p, h_lo(0.0)), dh, 1e-6 * (1 + std::abs(dh)));
        } else {
          const double h_up0 = f.upper_radius() * f.upper_radius() - x.squaredNorm();
          EXPECT_NEAR(row - 0.5 * alpha_of(p, h_up0), -dh, 1e-6 * (1 + std::abs(dh)));
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 100);
}

// At rest with every pair inside the look-ahead band, stopping (ż = 0) satisfies every row: the QP is
// always feasible. Moving, the hard rows and the acceleration box often are not (the agent cannot
// change ż fast enough): then it brakes, counted — the baseline's known weakness (docs/safety.md).
TEST(SiBarrierFilter, SolutionKeepsEveryRowAndTheBox) {
  Rng rng(9);
  int solved = 0, braked = 0, at_rest_braked = 0, at_rest = 0;
  for (int trial = 0; trial < 400; ++trial) {
    const int n = 2 + static_cast<int>(rng.index(6));
    test::SafetyScene sc = test::random_safety_scene(rng, n, 3.0, 1.5);
    const bool rest = trial % 2 == 0;
    if (rest) {
      for (auto& s : sc.selves) s.v = 0.0;
      for (auto& box : sc.msgs)
        for (auto& m : box) m.v = 0.0;
    }
    const SafetyParams p = si_params(sc.lipschitz());
    SiBarrierFilter f(p, QpBackend::kFast);
    for (int i = 0; i < n; ++i) {
      const AgentSafetyInput in = test::agent_input(sc, i);
      FilterResult r;
      f.filter(in, r);
      EXPECT_GE(r.a, p.a_min);
      EXPECT_LE(r.a, p.a_max);
      EXPECT_GE(r.omega, p.omega_min);
      EXPECT_LE(r.omega, p.omega_max);
      ASSERT_EQ(r.neighbors.size(), sc.msgs[i].size());
      bool in_band = true;
      const double l = DefaultSiBarrierParams().projection;
      for (const auto& m : sc.msgs[i]) {
        const double x = (m.grad + l * (m.hess * heading(m.theta)) - sc.selves[i].grad -
                          l * (sc.selves[i].hess * heading(sc.selves[i].theta))).norm();
        in_band = in_band && x > f.lower_radius() && x < f.upper_radius();
      }
      if (rest && in_band) {
        ++at_rest;
        at_rest_braked += r.infeasible;
      }
      if (r.infeasible) {
        ++braked;
        continue;
      }
      ++solved;
      for (const CbfRow& row : f.rows(in)) {
        const double lhs = row.c + row.g.dot(Vec2(r.a, r.omega));
        EXPECT_GE(lhs, -1e-7 * (1 + std::abs(row.c) + row.g.norm())) << "trial " << trial << " agent " << i;
      }
    }
  }
  std::printf("si_barrier random scenes: solved %d, braked %d; at rest inside the band %d (braked %d)\n", solved, braked,
              at_rest, at_rest_braked);
  EXPECT_GT(at_rest, 50);
  EXPECT_EQ(at_rest_braked, 0);
  EXPECT_GT(solved, 100);
}

TEST(SiBarrierFilter, DefinedBehaviours) {
  SafetyParams p = si_params(2.0);
  SiBarrierFilter f(p, QpBackend::kFast);
  OwnMeasurement s;
  s.grad = Vec2(1, 0);
  s.hess = -2.0 * Mat2::Identity();
  s.v = 0.4;
  AgentSafetyInput in;
  in.view = LocalView{s, {}};
  in.v_nom = 0.5;
  in.omega_nom = 9.0;
  FilterResult r;
  f.filter(in, r);  // no neighbours: the nominal clipped to the box
  EXPECT_NEAR(r.a, p.k_a * (0.5 - 0.4), 1e-12);
  EXPECT_NEAR(r.omega, p.omega_max, 1e-12);
  EXPECT_EQ(r.min_h, 0.0);
  in.v_nom = std::numeric_limits<double>::quiet_NaN();
  r = FilterResult{};
  f.filter(in, r);
  EXPECT_TRUE(r.nan_input);
  EXPECT_EQ(r.status, QpStatus::kInvalidInput);
  EXPECT_EQ(r.a, -std::min(p.brake, 0.4 / p.dt));
  EXPECT_EQ(r.omega, 0.0);
  // The look-ahead band: d_r + 2 L l < r − 2 L l, else rejected.
  EXPECT_DOUBLE_EQ(f.lower_radius(), p.d_r + 2 * 2.0 * 0.05);
  EXPECT_DOUBLE_EQ(f.upper_radius(), p.r - 2 * 2.0 * 0.05);
  p.lipschitz = 20.0;
  EXPECT_THROW(SiBarrierFilter(p, QpBackend::kFast), std::invalid_argument);
  EXPECT_THROW(SiBarrierFilter(si_params(2.0), QpBackend::kFast, SiBarrierParams{0.0}), std::invalid_argument);
}

TEST(SiBarrierFilter, ObstacleRowIsTheDerivativeOfTheLookAheadClearance) {
  const SafetyParams p = si_params(2.0);
  ObstacleGuardDef gd = DefaultObstacleGuardDef();
  gd.radius = 0.1;
  ObstacleGuard g(p, gd);
  SiBarrierFilter f(p, QpBackend::kFast);
  OwnMeasurement s;
  s.hess = -2.0 * Mat2::Identity();
  s.theta = 0.3;
  s.v = 0.5;
  const std::vector<SensedObstacle> obs = {{0, Vec2(1.0, 0.4), 0.7}};
  AgentSafetyInput in;
  in.view = LocalView{s, {}};
  in.position = Vec2(0.1, 0.1);
  in.obstacles = obs;
  in.guard = &g;
  const auto rows = f.rows(in);
  ASSERT_EQ(rows.size(), 1u);
  const double l = DefaultSiBarrierParams().projection, keep = 0.1 + gd.margin + l;
  const Vec2 o = heading(s.theta), on(-o.y(), o.x());
  const Vec2 u(-0.7, 1.3);
  const Vec2 zdot = o * (s.v + u.x() * p.dt) + on * (l * u.y());
  auto h = [&](double tau) { return (in.position + l * o + tau * zdot - obs[0].closest_point).squaredNorm() - keep * keep; };
  const double dh = (h(1e-6) - h(-1e-6)) / 2e-6;
  EXPECT_NEAR(rows[0].c + rows[0].g.dot(u) - alpha_of(p, h(0.0)), dh, 1e-6);
}

}  // namespace
}  // namespace flockbox
