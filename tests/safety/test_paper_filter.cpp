// filter: "paper" — rows as built, box and γ ≥ 0, defined degenerate behaviours, and the measured
// (pinned) rate at which the faithful filter lets h cross zero in discrete time (docs/math.md).
#include "safety/paper_filter.hpp"

#include "safety/braking_envelope.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "core/random.hpp"

namespace flockbox {
namespace {

constexpr double kPi = std::numbers::pi;

SafetyParams paper_params() {
  SafetyParams p = DefaultSafetyParamsDef();
  p.r = 1.5;
  p.d_r = 0.3;
  p.epsilon = 0.2;
  p.gamma_ref = 1.0;
  p.alpha_gain = 1.0;
  p.a_min = -2.0;
  p.a_max = 2.0;
  p.omega_min = -2.0;
  p.omega_max = 2.0;
  p.dt = 0.01;
  p.k_a = 2.0;
  return p;
}

struct Field {
  Mat2 H;
  Vec2 c;
  Vec2 grad(const Vec2& p) const { return -2.0 * H * (p - c); }
  Mat2 hess() const { return -2.0 * H; }
};

struct Agent {
  Vec2 p;
  double theta;
  double v;
};

NeighborMessage message(const Field& f, const Agent& self, const Agent& other, int id) {
  NeighborMessage nb;
  nb.id = id;
  nb.grad = f.grad(other.p);
  nb.hess = f.hess();
  nb.v = other.v;
  nb.theta = other.theta;
  nb.rel_pos = other.p - self.p;
  return nb;
}

OwnMeasurement own(const Field& f, const Agent& a) {
  OwnMeasurement s;
  s.grad = f.grad(a.p);
  s.hess = f.hess();
  s.theta = a.theta;
  s.v = a.v;
  return s;
}

double h_of(const Field& f, const Agent& i, const Agent& j, const SafetyParams& p) {
  return inter_agent_zcbf(own(f, i), message(f, i, j, 1), ZcbfParams{p.r, p.d_r, p.epsilon}).h;
}

CbfQpSolution always(QpStatus st) {
  CbfQpSolution s;
  s.status = st;
  return s;
}

TEST(PaperFilter, RowsAreTheLieDerivativesAndAlpha) {
  Rng rng(11);
  for (const AlphaKind kind : {AlphaKind::kLinear, AlphaKind::kCubic}) {
    SafetyParams p = paper_params();
    p.alpha_kind = kind;
    p.alpha_gain = 2.5;
    const PaperFilter filt(p, QpBackend::kFast);
    for (int k = 0; k < 2000; ++k) {
      const double phi = rng.uniform(0, kPi);
      Mat2 R;
      R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
      const Field f{R * Vec2(rng.uniform(0.3, 2), rng.uniform(0.3, 2)).asDiagonal() * R.transpose(), Vec2::Zero()};
      const Agent i{Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2)), rng.uniform(-kPi, kPi), rng.uniform(-2, 2)};
      std::vector<Agent> js;
      std::vector<NeighborMessage> nbs;
      for (int m = 0; m < 3; ++m) {
        const double ang = rng.uniform(-kPi, kPi);
        const Vec2 u(std::cos(ang), std::sin(ang));
        const double mu = rng.uniform(p.d_r + 0.05, p.r - 0.05);
        js.push_back({i.p + mu / (2.0 * f.H * u).norm() * u, rng.uniform(-kPi, kPi), rng.uniform(-2, 2)});
        nbs.push_back(message(f, i, js.back(), m));
      }
      LocalView view{own(f, i), std::span<const NeighborMessage>(nbs)};
      const std::vector<CbfRow> rows = filt.build_rows(view);
      ASSERT_EQ(rows.size(), 3u);
      const double e = 1e-6;
      for (int m = 0; m < 3; ++m) {
        const Agent& j = js[m];
        auto h = [&](const Agent& s) { return h_of(f, s, j, p); };
        const Vec2 dir = i.v * heading(i.theta);
        const double fd_c = (h({i.p + e * dir, i.theta, i.v}) - h({i.p - e * dir, i.theta, i.v})) / (2 * e);
        const double fd_a = (h({i.p, i.theta, i.v + e}) - h({i.p, i.theta, i.v - e})) / (2 * e);
        const double fd_w = (h({i.p, i.theta + e, i.v}) - h({i.p, i.theta - e, i.v})) / (2 * e);
        EXPECT_NEAR(rows[m].c, fd_c, 1e-5 * (1 + std::abs(fd_c)));
        EXPECT_NEAR(rows[m].g.x(), fd_a, 1e-6 * (1 + std::abs(fd_a)));
        EXPECT_NEAR(rows[m].g.y(), fd_w, 1e-6 * (1 + std::abs(fd_w)));
        const double hv = h(i);
        EXPECT_NEAR(rows[m].alpha, kind == AlphaKind::kLinear ? 2.5 * hv : 2.5 * hv * hv * hv, 1e-13);
        EXPECT_EQ(rows[m].gamma_ref, p.gamma_ref);
        EXPECT_EQ(rows[m].gamma_max, 0.0);
      }
    }
  }
}

TEST(PaperFilter, SolutionInBoxWithNonNegativeGammaAndRowsHold) {
  Rng rng(12);
  const SafetyParams p = paper_params();
  const PaperFilter fast(p, QpBackend::kFast);
  const PaperFilter cgal(p, QpBackend::kCgal);
  const Field f{Mat2::Identity(), Vec2::Zero()};
  for (int k = 0; k < 3000; ++k) {
    const Agent i{Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2)), rng.uniform(-kPi, kPi), rng.uniform(-2, 2)};
    std::vector<NeighborMessage> nbs;
    const int n = 1 + static_cast<int>(rng.index(4));
    for (int m = 0; m < n; ++m) {
      const double ang = rng.uniform(-kPi, kPi);
      const double mu = rng.uniform(p.d_r + 1e-3, p.r - 1e-3);
      const Agent j{i.p + mu / 2.0 * Vec2(std::cos(ang), std::sin(ang)), rng.uniform(-kPi, kPi), rng.uniform(-2, 2)};
      nbs.push_back(message(f, i, j, m));
    }
    LocalView view{own(f, i), std::span<const NeighborMessage>(nbs)};
    const double v_nom = rng.uniform(-3, 3), w_nom = rng.uniform(-3, 3);
    const FilterResult r = fast.filter(view, v_nom, w_nom);
    ASSERT_EQ(r.status, QpStatus::kOptimal) << k;
    EXPECT_FALSE(r.infeasible);
    EXPECT_GE(r.a, p.a_min);
    EXPECT_LE(r.a, p.a_max);
    EXPECT_GE(r.omega, p.omega_min);
    EXPECT_LE(r.omega, p.omega_max);
    ASSERT_EQ(r.neighbors.size(), static_cast<std::size_t>(n));
    const std::vector<CbfRow> rows = fast.build_rows(view);
    double min_h = 1e300;
    for (int m = 0; m < n; ++m) {
      EXPECT_GE(r.neighbors[m].gamma, 0.0);
      const double slack = rows[m].c + rows[m].g.dot(Vec2(r.a, r.omega)) + rows[m].alpha * r.neighbors[m].gamma;
      EXPECT_GE(slack, -1e-8 * (1 + std::abs(rows[m].c)));
      min_h = std::min(min_h, r.neighbors[m].h);
    }
    EXPECT_EQ(r.min_h, min_h);
    if (k % 100 == 0) {  // the CGAL exact backend agrees
      const FilterResult rc = cgal.filter(view, v_nom, w_nom);
      EXPECT_NEAR(rc.a, r.a, 1e-6 * (1 + std::abs(r.a))) << k;
      EXPECT_NEAR(rc.omega, r.omega, 1e-6 * (1 + std::abs(r.omega))) << k;
    }
  }
}

TEST(PaperFilter, DefinedDegenerateBehaviours) {
  const SafetyParams p = paper_params();
  const Field f{Mat2::Identity(), Vec2::Zero()};
  const PaperFilter filt(p, QpBackend::kFast);
  const Agent i{Vec2::Zero(), 0.0, 0.5};
  // NaN input → brake (the braking envelope's a_b = −min(b, v/dt) for v > 0), ω = 0.
  {
    std::vector<NeighborMessage> nbs{message(f, i, {Vec2(0.4, 0), kPi, 0.0}, 1)};
    nbs[0].theta = std::numeric_limits<double>::quiet_NaN();
    const FilterResult r = filt.filter({own(f, i), nbs}, 1.0, 1.0);
    EXPECT_TRUE(r.nan_input);
    EXPECT_EQ(r.status, QpStatus::kInvalidInput);
    EXPECT_EQ(r.a, -std::min(p.brake, 0.5 / p.dt));
    EXPECT_EQ(r.omega, 0.0);
  }
  // Solver reports infeasible → brake with ω = 0, flagged.
  {
    const PaperFilter bad(p, [](const CbfQpProblem&) { return always(QpStatus::kInfeasible); });
    std::vector<NeighborMessage> nbs{message(f, i, {Vec2(0.4, 0), kPi, 0.0}, 1)};
    const FilterResult r = bad.filter({own(f, i), nbs}, 1.0, 1.0);
    EXPECT_TRUE(r.infeasible);
    EXPECT_EQ(r.status, QpStatus::kInfeasible);
    EXPECT_EQ(r.a, BrakingEnvelope(p.brake, p.dt).brake_accel(0.5));
    EXPECT_EQ(r.omega, 0.0);
  }
  // Beyond the band edge (h ≤ 0, α ≤ 0): counted; whatever the solver says, the output is finite
  // and in the box.
  {
    std::vector<NeighborMessage> nbs{message(f, i, {Vec2(0.1, 0), kPi, 1.0}, 1)};  // μ = 0.2 < d_r
    const FilterResult r = filt.filter({own(f, i), nbs}, 1.0, 0.0);
    EXPECT_EQ(r.band_edge, 1);
    EXPECT_LT(r.min_h, 0.0);
    EXPECT_TRUE(std::isfinite(r.a) && std::isfinite(r.omega));
    EXPECT_GE(r.a, p.a_min);
    EXPECT_LE(r.a, p.a_max);
    if (r.infeasible) {
      EXPECT_EQ(r.omega, 0.0);
    }
  }
  // Coincident agents: counted, finite.
  {
    std::vector<NeighborMessage> nbs{message(f, i, i, 1)};
    const FilterResult r = filt.filter({own(f, i), nbs}, 1.0, 0.0);
    EXPECT_EQ(r.coincident, 1);
    EXPECT_TRUE(std::isfinite(r.a) && std::isfinite(r.omega));
  }
  // v ≈ 0: counted, regular solve ((x, y, θ, v) is smooth there).
  {
    const Agent still{Vec2::Zero(), 0.0, 0.0};
    std::vector<NeighborMessage> nbs{message(f, still, {Vec2(0.4, 0), kPi, 0.0}, 1)};
    const FilterResult r = filt.filter({own(f, still), nbs}, 1.0, 0.0);
    EXPECT_EQ(r.degenerate_speed, 1);
    EXPECT_EQ(r.status, QpStatus::kOptimal);
  }
  // More neighbours than the solvers hold → brake.
  {
    std::vector<NeighborMessage> nbs;
    for (int m = 0; m <= kMaxQpRows; ++m) nbs.push_back(message(f, i, {Vec2(0.4, 0.001 * m), kPi, 0.0}, m));
    const FilterResult r = filt.filter({own(f, i), nbs}, 1.0, 0.0);
    EXPECT_TRUE(r.infeasible);
    EXPECT_EQ(r.omega, 0.0);
  }
  EXPECT_THROW(PaperFilter(p, QpSolveFn{}), std::invalid_argument);
}

TEST(PaperFilter, GammaCapAndDtGuardOnlyWhenAsked) {
  SafetyParams p = paper_params();
  const Field f{Mat2::Identity(), Vec2::Zero()};
  // Head-on at speed near the lower edge: the faithful QP raises γ.
  const Agent i{Vec2::Zero(), 0.0, 1.5};
  const Agent j{Vec2(0.18, 0), kPi, 1.5};  // μ = 0.36, D small
  std::vector<NeighborMessage> nbs{message(f, i, j, 1)};
  const LocalView view{own(f, i), nbs};
  const FilterResult plain = PaperFilter(p, QpBackend::kFast).filter(view, 1.5, 0.0);
  EXPECT_FALSE(plain.dt_guard_scaled);
  EXPECT_GT(plain.neighbors[0].gamma, p.gamma_ref);
  p.gamma_max = 2.0;
  const PaperFilter capped(p, QpBackend::kFast);
  EXPECT_EQ(capped.build_rows(view)[0].gamma_max, 2.0);
  const FilterResult rc = capped.filter(view, 1.5, 0.0);
  if (!rc.infeasible) {
    EXPECT_LE(rc.neighbors[0].gamma, 2.0 + 1e-12);
  }
  p.gamma_max = 0.0;
  p.dt_guard = true;
  // Find a step where the unguarded command's first-order prediction drops below h/2 but maximal
  // braking keeps it above: there the guard must land exactly on φ ≥ h/2; elsewhere it brakes.
  const ZcbfParams zp{p.r, p.d_r, p.epsilon};
  int exact = 0, braked = 0;
  for (double sep = 0.16; sep < 0.7; sep += 0.02) {
  const Agent jj{Vec2(sep, 0.05), kPi, 1.0};
  const std::vector<NeighborMessage> nbs2{message(f, i, jj, 1)};
  const LocalView view2{own(f, i), nbs2};
  const ZcbfTerms t = inter_agent_zcbf(view2.self, nbs2[0], zp);
  const double drift = t.Lf + inter_agent_zcbf_neighbor_drift(view2.self, nbs2[0], zp);
  for (double dt = 0.005; dt < 0.5; dt *= 1.25) {
    p.dt = dt;
    const FilterResult un = PaperFilter([&] { SafetyParams q = p; q.dt_guard = false; return q; }(), QpBackend::kFast)
                                .filter(view2, 1.5, 0.0);
    const FilterResult rg = PaperFilter(p, QpBackend::kFast).filter(view2, 1.5, 0.0);
    auto phi = [&](double a, double w) { return t.h + dt * (drift + t.Lg_a * a + t.Lg_omega * w); };
    const double target = 0.5 * t.h;
    if (phi(un.a, un.omega) >= target) {
      EXPECT_FALSE(rg.dt_guard_scaled);
      EXPECT_EQ(rg.a, un.a);
      continue;
    }
    EXPECT_TRUE(rg.dt_guard_scaled);
    double best_w = 0.0;  // u_safe = [a_min, ω_s], ω_s ∈ {0, ω_min, ω_max} best for this row
    for (const double w : {p.omega_min, p.omega_max}) {
      if (phi(p.a_min, w) > phi(p.a_min, best_w)) best_w = w;
    }
    if (phi(p.a_min, best_w) >= target) {
      EXPECT_NEAR(phi(rg.a, rg.omega), target, 1e-12);
      ++exact;
    } else {
      EXPECT_EQ(rg.a, p.a_min);
      EXPECT_EQ(rg.omega, best_w);
      ++braked;
    }
  }
  }
  EXPECT_GT(exact, 0);
  EXPECT_GT(braked, 0);
}

struct CrossingStats {
  int seeds = 0;
  int h_crossed = 0;     // some step with h_ij ≤ 0
  int mu_below_dr = 0;   // some step with μ_ij ≤ d_r (a "collision" in gradient space)
  int mu_above_r = 0;    // edge broken
  double worst_mu = 1e300;
};

// Two agents facing each other, nominal v_nom toward each other, both running the faithful filter;
// semi-implicit Euler. Identity field (paper's simulations), random start.
CrossingStats approaching_pair(const SafetyParams& p, int seeds, int steps) {
  const Field f{Mat2::Identity(), Vec2::Zero()};
  const PaperFilter filt(p, QpBackend::kFast);
  CrossingStats cs;
  for (int s = 0; s < seeds; ++s) {
    Rng rng(777 + s);
    const double d0 = rng.uniform(0.45, 0.7);  // μ0 = 2 d0 ∈ (0.9, 1.4)
    Agent a{Vec2(-d0 / 2, 0), rng.uniform(-0.3, 0.3), rng.uniform(0.0, 1.0)};
    Agent b{Vec2(d0 / 2, rng.uniform(-0.05, 0.05)), kPi + rng.uniform(-0.3, 0.3), rng.uniform(0.0, 1.0)};
    const double v_nom = rng.uniform(0.5, 2.0);
    bool crossed = false, below = false, above = false;
    for (int k = 0; k < steps; ++k) {
      std::vector<NeighborMessage> na{message(f, a, b, 1)}, nb{message(f, b, a, 0)};
      const FilterResult ra = filt.filter({own(f, a), na}, v_nom, 0.0);
      const FilterResult rb = filt.filter({own(f, b), nb}, v_nom, 0.0);
      for (auto* pr : {&ra, &rb}) {
        EXPECT_GE(pr->a, p.a_min);
        EXPECT_LE(pr->a, p.a_max);
      }
      a.v += ra.a * p.dt;
      a.theta += ra.omega * p.dt;
      a.p += a.v * p.dt * heading(a.theta);
      b.v += rb.a * p.dt;
      b.theta += rb.omega * p.dt;
      b.p += b.v * p.dt * heading(b.theta);
      const double mu = (f.grad(b.p) - f.grad(a.p)).norm();
      cs.worst_mu = std::min(cs.worst_mu, mu);
      crossed = crossed || h_of(f, a, b, p) <= 0.0;
      below = below || mu <= p.d_r;
      above = above || mu >= p.r;
      if (below || above) break;  // edge gone: the rows no longer exist
    }
    ++cs.seeds;
    cs.h_crossed += crossed ? 1 : 0;
    cs.mu_below_dr += below ? 1 : 0;
    cs.mu_above_r += above ? 1 : 0;
  }
  return cs;
}

TEST(PaperFilter, PinnedCrossingRateOnAnApproachingPair) {
  // Measured truth, not a target: the faithful filter (linear α, gain 1, γ_ref 1, no cap, no guard)
  // on 200 seeded head-on pairs, 20 s at dt = 0.01. If a solver or filter change moves these
  // numbers, re-measure and explain; do not tune parameters to make the paper look better.
  const CrossingStats cs = approaching_pair(paper_params(), 200, 2000);
  std::printf("paper filter, approaching pair: h crossed 0 in %d/%d seeds, mu <= d_r in %d, mu >= r in %d, "
              "worst mu %.6f (d_r %.2f)\n",
              cs.h_crossed, cs.seeds, cs.mu_below_dr, cs.mu_above_r, cs.worst_mu, paper_params().d_r);
  EXPECT_EQ(cs.seeds, 200);
  EXPECT_EQ(cs.h_crossed, 200);
  EXPECT_EQ(cs.mu_below_dr, 175);
  EXPECT_EQ(cs.mu_above_r, 25);
  EXPECT_LT(cs.worst_mu, paper_params().d_r);
  // Same seeds with the options beyond the paper, measured and pinned the same way.
  SafetyParams g = paper_params();
  g.dt_guard = true;
  const CrossingStats cg = approaching_pair(g, 200, 2000);
  std::printf("  + dt_guard: h crossed %d/%d, mu <= d_r %d, mu >= r %d, worst mu %.6f\n", cg.h_crossed, cg.seeds,
              cg.mu_below_dr, cg.mu_above_r, cg.worst_mu);
  EXPECT_EQ(cg.h_crossed, 200);  // the guard changes nothing at dt = 0.01: the failure is not a one-step crossing
  EXPECT_EQ(cg.mu_below_dr, 175);
  SafetyParams c = paper_params();
  c.gamma_max = 5.0;
  const CrossingStats cc = approaching_pair(c, 200, 2000);
  std::printf("  + gamma_max 5: h crossed %d/%d, mu <= d_r %d, mu >= r %d, worst mu %.6f\n", cc.h_crossed, cc.seeds,
              cc.mu_below_dr, cc.mu_above_r, cc.worst_mu);
  EXPECT_EQ(cc.h_crossed, 200);
  EXPECT_EQ(cc.mu_below_dr, 180);
}

}  // namespace
}  // namespace flockbox
