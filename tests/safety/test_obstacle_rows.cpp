// Obstacle rows (paper filter) and the obstacle speed cap (flockbox filter): row assembly against
// obstacle_zcbf and a one-step prediction, the PaperFilter extra-row overload, and the cap's
// invariant in randomized discrete-time runs against a wall and discs (no margin entry, ever).
#include "safety/obstacle_rows.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "core/random.hpp"
#include "safety/paper_filter.hpp"

namespace flockbox {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

SafetyParams paper_params() {
  SafetyParams p = DefaultSafetyParamsDef();
  p.r = 3.0;
  p.d_r = 0.3;
  p.epsilon = 0.2;
  p.gamma_ref = 1.0;
  p.a_min = -2.0;
  p.a_max = 2.0;
  p.omega_min = -2.0;
  p.omega_max = 2.0;
  p.dt = 0.01;
  p.k_a = 2.0;
  return p;
}

SensedObstacle point_obstacle(const Vec2& p, double radius, const Vec2& q, int id) {
  return SensedObstacle{id, q, (q - p).norm() - radius};
}

TEST(ObstacleRows, RowsCarryTheZcbfTermsAlphaAndGammaRef) {
  Rng rng(5);
  for (const AlphaKind kind : {AlphaKind::kLinear, AlphaKind::kCubic}) {
    SafetyParams p = paper_params();
    p.alpha_kind = kind;
    p.alpha_gain = 1.7;
    p.gamma_ref = 0.6;
    p.gamma_max = 4.0;
    const ObstacleZcbfParams zp{0.07, p.epsilon};
    for (int trial = 0; trial < 200; ++trial) {
      const ObstacleRowAgent me{Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)), rng.uniform(-3.1, 3.1),
                                rng.uniform(-1.5, 1.5), rng.uniform(0.05, 0.2)};
      std::vector<SensedObstacle> obs;
      for (int k = 0; k < 4; ++k) {
        const double ang = rng.uniform(-3.1, 3.1);
        obs.push_back(point_obstacle(me.p, me.radius, me.p + rng.uniform(0.1, 2.0) * heading(ang), 10 + k));
      }
      std::vector<CbfRow> rows{CbfRow{}};  // cleared by the builder
      std::vector<ObstacleZcbfTerms> terms;
      build_obstacle_rows(me, obs, p, zp, rows, &terms);
      ASSERT_EQ(rows.size(), obs.size());
      ASSERT_EQ(terms.size(), obs.size());
      for (std::size_t k = 0; k < obs.size(); ++k) {
        const ObstacleZcbfTerms t = obstacle_zcbf(me.p, me.theta, me.v, obs[k].closest_point, me.radius, zp);
        EXPECT_EQ(terms[k].h, t.h);
        EXPECT_EQ(rows[k].c, t.Lf);
        EXPECT_EQ(rows[k].g.x(), t.Lg_a);
        EXPECT_EQ(rows[k].g.y(), t.Lg_omega);
        EXPECT_DOUBLE_EQ(rows[k].alpha, kind == AlphaKind::kLinear ? 1.7 * t.h : 1.7 * t.h * t.h * t.h);
        EXPECT_EQ(rows[k].gamma_ref, 0.6);
        EXPECT_EQ(rows[k].gamma_max, 4.0);
        // s = distance − margin: the surface distance the World reports.
        EXPECT_NEAR(t.s, obs[k].distance - zp.margin, 1e-12);
      }
    }
  }
}

// The assembled row is ḣ = c + gᵀu along the model (x, y, θ, v), v̇ = a, θ̇ = ω, for a point obstacle
// (q fixed): central difference along the flow.
TEST(ObstacleRows, RowPredictsTheRateOfHAlongTheFlow) {
  Rng rng(11);
  const SafetyParams p = paper_params();
  const ObstacleZcbfParams zp{0.05, p.epsilon};
  for (int trial = 0; trial < 2000; ++trial) {
    const double radius = 0.1;
    const Vec2 pos(rng.uniform(-2, 2), rng.uniform(-2, 2));
    const double th = rng.uniform(-3.1, 3.1), v = rng.uniform(-1.5, 1.5);
    const Vec2 q = pos + rng.uniform(0.3, 2.5) * heading(rng.uniform(-3.1, 3.1));
    const Vec2 u(rng.uniform(-2, 2), rng.uniform(-2, 2));
    std::vector<CbfRow> rows;
    const SensedObstacle o = point_obstacle(pos, radius, q, 0);
    build_obstacle_rows(ObstacleRowAgent{pos, th, v, radius}, std::span<const SensedObstacle>(&o, 1), p, zp, rows);
    const double e = 1e-6;
    auto h_at = [&](double s) {
      return obstacle_zcbf(pos + s * v * heading(th), th + s * u.y(), v + s * u.x(), q, radius, zp).h;
    };
    const double hdot = (h_at(e) - h_at(-e)) / (2 * e);
    EXPECT_NEAR(rows[0].c + rows[0].g.dot(u), hdot, 1e-6 * (1 + std::abs(hdot)));
  }
}

LocalView pair_view(OwnMeasurement& self, std::vector<NeighborMessage>& nbs, const Vec2& p, double th, double v,
                    const std::vector<Vec2>& others) {
  self = OwnMeasurement{};
  self.id = 0;
  self.grad = -2.0 * p;
  self.hess = -2.0 * Mat2::Identity();
  self.grad_offset = self.grad;
  self.hess_offset = self.hess;
  self.theta = th;
  self.v = v;
  nbs.clear();
  for (std::size_t k = 0; k < others.size(); ++k) {
    NeighborMessage m;
    m.id = static_cast<int>(k) + 1;
    m.grad = -2.0 * others[k];
    m.hess = -2.0 * Mat2::Identity();
    m.v = 0.3;
    m.theta = 0.5 * static_cast<double>(k);
    m.rel_pos = others[k] - p;
    nbs.push_back(m);
  }
  return LocalView{self, nbs};
}

TEST(ObstacleRows, PaperFilterWithoutExtraRowsIsUnchanged) {
  Rng rng(3);
  for (const bool guard : {false, true}) {
    SafetyParams p = paper_params();
    p.dt_guard = guard;
    const PaperFilter f(p, QpBackend::kFast);
    for (int trial = 0; trial < 300; ++trial) {
      OwnMeasurement self;
      std::vector<NeighborMessage> nbs;
      const Vec2 pos(rng.uniform(-1, 1), rng.uniform(-1, 1));
      std::vector<Vec2> others;
      for (int k = 0; k < 3; ++k) others.push_back(pos + rng.uniform(0.2, 1.2) * heading(rng.uniform(-3.1, 3.1)));
      const LocalView view = pair_view(self, nbs, pos, rng.uniform(-3, 3), rng.uniform(-1, 1), others);
      const double vn = rng.uniform(-1, 1), wn = rng.uniform(-2, 2);
      const FilterResult a = f.filter(view, vn, wn);
      std::vector<double> gam{1.0, 2.0};
      const FilterResult b = f.filter(view, vn, wn, {}, &gam);
      EXPECT_EQ(a.a, b.a);
      EXPECT_EQ(a.omega, b.omega);
      EXPECT_EQ(a.status, b.status);
      EXPECT_EQ(a.active_rows, b.active_rows);
      ASSERT_EQ(a.neighbors.size(), b.neighbors.size());
      for (std::size_t j = 0; j < a.neighbors.size(); ++j) EXPECT_EQ(a.neighbors[j].gamma, b.neighbors[j].gamma);
      EXPECT_TRUE(gam.empty());
    }
  }
}

TEST(ObstacleRows, PaperFilterObeysObstacleRows) {
  const SafetyParams p = paper_params();
  const PaperFilter f(p, QpBackend::kFast);
  const ObstacleZcbfParams zp{0.05, p.epsilon};
  Rng rng(17);
  int slowed = 0, changed = 0;
  for (int trial = 0; trial < 500; ++trial) {
    OwnMeasurement self;
    std::vector<NeighborMessage> nbs;
    const Vec2 pos(0.0, 0.0);
    const double th = rng.uniform(-0.3, 0.3);
    const double v = rng.uniform(0.2, 1.0);
    const LocalView view = pair_view(self, nbs, pos, th, v, {Vec2(-0.6, 0.2)});
    // A wall ahead (closest point on x = X) and a disc to the side.
    const double radius = 0.1;
    std::vector<SensedObstacle> obs{point_obstacle(pos, radius, Vec2(rng.uniform(0.25, 0.6), 0.0), 0),
                                    point_obstacle(pos, radius, Vec2(0.2, rng.uniform(0.3, 1.0)), 1)};
    std::vector<CbfRow> rows;
    build_obstacle_rows(ObstacleRowAgent{pos, th, v, radius}, obs, p, zp, rows);
    std::vector<double> gam;
    const double v_nom = 1.5;
    const FilterResult r = f.filter(view, v_nom, 0.0, rows, &gam);
    ASSERT_EQ(r.status, QpStatus::kOptimal);
    ASSERT_EQ(gam.size(), rows.size());
    ASSERT_EQ(r.neighbors.size(), 1u);
    const Vec2 u(r.a, r.omega);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      EXPECT_GE(gam[k], 0.0);
      EXPECT_GE(rows[k].c + rows[k].g.dot(u) + rows[k].alpha * gam[k], -1e-9);
    }
    const FilterResult free = f.filter(view, v_nom, 0.0);
    if (r.a < free.a - 1e-9) ++slowed;
    if (r.a < free.a - 1e-9 || std::abs(r.omega - free.omega) > 1e-9) ++changed;
  }
  // The wall ahead changes the command in almost every trial, mostly by braking (else by turning).
  EXPECT_GT(changed, 480);
  EXPECT_GT(slowed, 300);
}

TEST(ObstacleRows, PaperFilterDefinedBehavioursWithExtraRows) {
  const SafetyParams p = paper_params();
  const PaperFilter f(p, QpBackend::kFast);
  OwnMeasurement self;
  std::vector<NeighborMessage> nbs;
  const LocalView view = pair_view(self, nbs, Vec2::Zero(), 0.0, 0.8, {Vec2(0.5, 0.3)});
  // Non-finite obstacle terms → c = NaN → brake with nan_input.
  std::vector<CbfRow> rows;
  const SensedObstacle bad{0, Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0), 0.5};
  build_obstacle_rows(ObstacleRowAgent{Vec2::Zero(), 0.0, 0.8, 0.1}, std::span<const SensedObstacle>(&bad, 1), p,
                      ObstacleZcbfParams{0.05, 0.2}, rows);
  ASSERT_TRUE(std::isnan(rows[0].c));
  FilterResult r = f.filter(view, 1.0, 0.0, rows);
  EXPECT_TRUE(r.nan_input);
  EXPECT_EQ(r.status, QpStatus::kInvalidInput);
  EXPECT_DOUBLE_EQ(r.a, -std::min(p.brake, 0.8 / p.dt));
  // More than kMaxQpRows rows in total → brake, infeasible.
  std::vector<CbfRow> many(kMaxQpRows, CbfRow{0.1, Vec2(-0.1, 0.0), 1.0, 1.0, 0.0});
  r = f.filter(view, 1.0, 0.0, many);
  EXPECT_TRUE(r.infeasible);
  EXPECT_EQ(r.omega, 0.0);
  many.pop_back();
  r = f.filter(view, 1.0, 0.0, many);  // 1 neighbour + 63 = 64 rows: solved
  EXPECT_FALSE(r.infeasible);
}

// ----------------------------------------------------------------------------- flockbox cap

ObstacleCapParams cap_params(double b = 1.5, double dt = 0.02) {
  ObstacleCapParams c;
  c.brake = b;
  c.dt = dt;
  c.margin = 0.05;
  c.sensing_range = 1.5;
  c.a_min = -2.0;
  c.a_max = 2.0;
  return c;
}

TEST(ObstacleCap, SpeedCapSolvesTheRowExactly) {
  const ObstacleCapParams c = cap_params();
  EXPECT_NO_THROW(validate(c));
  EXPECT_EQ(obstacle_speed_cap(0.0, c), 0.0);
  EXPECT_EQ(obstacle_speed_cap(-0.5 * c.slack_tol, c), 0.0);
  EXPECT_EQ(obstacle_speed_cap(-2.0 * c.slack_tol, c), -1.0);
  EXPECT_EQ(obstacle_speed_cap(std::numeric_limits<double>::quiet_NaN(), c), -1.0);
  EXPECT_EQ(obstacle_speed_cap(kInf, c), kInf);
  double prev = 0.0;
  for (double K = 1e-9; K < 100; K *= 1.3) {
    const double vc = obstacle_speed_cap(K, c);
    EXPECT_NEAR(obstacle_next_cost(vc, c), K, 1e-12 * (1 + K));
    EXPECT_NEAR(obstacle_next_cost(-vc, c), K, 1e-12 * (1 + K));
    EXPECT_GT(vc, prev);
    prev = vc;
  }
  ObstacleCapParams bad = c;
  bad.sensing_range = c.margin;
  EXPECT_THROW(validate(bad), std::invalid_argument);
  bad = c;
  bad.brake = 3.0;  // > min(−a_min, a_max)
  EXPECT_THROW(validate(bad), std::invalid_argument);
}

TEST(ObstacleCap, BrakingSatisfiesEveryRowThatHoldsTheInvariant) {
  Rng rng(8);
  for (int k = 0; k < 20000; ++k) {
    const ObstacleCapParams c = cap_params(rng.uniform(0.2, 2.0), rng.uniform(0.001, 0.1));
    const double v = rng.uniform(-3, 3);
    const double vb = v + obstacle_brake_accel(v, c) * c.dt;
    EXPECT_LE(std::abs(vb), std::abs(v));
    EXPECT_LE(obstacle_next_cost(vb, c), obstacle_commitment(v, c) + 1e-15);
    // So for any s_o ≥ c(v) braking lies in the obstacle interval.
    const double s_o = obstacle_commitment(v, c) + rng.uniform(0.0, 0.1);
    const AccelInterval iv = obstacle_accel_interval(v, obstacle_speed_cap(s_o, c), c);
    ASSERT_FALSE(iv.empty());
    EXPECT_GE(obstacle_brake_accel(v, c), iv.lo - 1e-9);
    EXPECT_LE(obstacle_brake_accel(v, c), iv.hi + 1e-9);
  }
}

TEST(ObstacleCap, ClampOfClampIsTheProjectionOntoTheIntersection) {
  Rng rng(21);
  const ObstacleCapParams c = cap_params();
  for (int k = 0; k < 20000; ++k) {
    const double v = rng.uniform(-2, 2);
    const double a_b = obstacle_brake_accel(v, c);
    const double s_o = obstacle_commitment(v, c) + rng.uniform(0.0, 0.5);
    const double v_cap = obstacle_speed_cap(s_o, c);
    const AccelInterval B = obstacle_accel_interval(v, v_cap, c);
    // A: some other filter's interval inside the box, containing braking.
    const double a_lo = rng.uniform(c.a_min, a_b), a_hi = rng.uniform(a_b, c.a_max);
    const double a_nom = rng.uniform(-4, 4);
    const double a_f = std::clamp(a_nom, a_lo, a_hi);
    const ObstacleClamp out = clamp_to_obstacles(v, a_f, v_cap, c);
    ASSERT_FALSE(out.infeasible);
    const double lo = std::max(a_lo, B.lo), hi = std::min(a_hi, B.hi);
    ASSERT_LE(lo, hi);
    EXPECT_DOUBLE_EQ(out.a, std::clamp(a_nom, lo, hi));
    EXPECT_EQ(out.clipped, out.a != a_f);
  }
  // Empty interval (margin already entered) → braking, infeasible.
  const ObstacleClamp e = clamp_to_obstacles(1.0, 0.5, -1.0, c);
  EXPECT_TRUE(e.infeasible);
  EXPECT_EQ(e.a, obstacle_brake_accel(1.0, c));
  FilterResult fr;
  fr.a = 0.5;
  fr.omega = 1.0;
  ObstacleCap cap;
  cap.v_cap = -1.0;
  apply_obstacle_cap(1.0, cap, c, -2.0, 2.0, fr);
  EXPECT_TRUE(fr.infeasible);
  EXPECT_EQ(fr.status, QpStatus::kInfeasible);
  EXPECT_EQ(fr.omega, 0.0);
}

TEST(ObstacleCap, TightestRowAndSensingCap) {
  const ObstacleCapParams c = cap_params();
  ObstacleCap cap = obstacle_cap({}, c);
  EXPECT_EQ(cap.binding, -1);
  EXPECT_DOUBLE_EQ(cap.v_cap, obstacle_speed_cap(c.sensing_range - c.margin, c));
  std::vector<SensedObstacle> obs{{3, Vec2(1, 0), 0.9}, {5, Vec2(0, 1), 0.4}, {7, Vec2(-1, 0), 1.2}};
  cap = obstacle_cap(obs, c);
  EXPECT_EQ(cap.binding, 1);
  EXPECT_DOUBLE_EQ(cap.v_cap, obstacle_speed_cap(0.4 - c.margin, c));
  EXPECT_DOUBLE_EQ(cap.min_slack, 0.4 - c.margin);
  EXPECT_EQ(cap.violated, 0);
  obs.push_back({9, Vec2(0, -1), 0.01});
  cap = obstacle_cap(obs, c);
  EXPECT_EQ(cap.violated, 1);
  EXPECT_EQ(cap.v_cap, -1.0);
  obs.push_back({11, Vec2(0, -1), c.sensing_range + 0.1});
  EXPECT_THROW(obstacle_cap(obs, c), std::invalid_argument);
}

// Randomized 1-agent discrete-time runs against a wall x = X and discs, some of them beyond the sensing
// range at the start. The "filter" is the box only (its interval contains braking); the obstacle cap
// is applied on top. Adversarial nominal: full throttle at random headings and turn rates. Integrators:
// semi-implicit Euler and the exact unicycle chord (|Δp| ≤ |v'| dt for both).
TEST(ObstacleCap, RandomizedRunsNeverEnterTheMargin) {
  struct Disc {
    Vec2 c;
    double r;
  };
  Rng rng(2024);
  int came_close = 0;
  long capped = 0, steps = 0;
  const int seeds = 300;
  for (int seed = 0; seed < seeds; ++seed) {
    ObstacleCapParams c = cap_params(rng.uniform(0.5, 2.0), rng.uniform(0.005, 0.05));
    c.margin = rng.uniform(0.0, 0.1);
    c.sensing_range = c.margin + rng.uniform(0.05, 2.0);
    const double radius = rng.uniform(0.05, 0.2);
    const double wall_x = 3.0;
    std::vector<Disc> discs;
    for (int k = 0; k < 4; ++k) discs.push_back({Vec2(rng.uniform(-3, 2.5), rng.uniform(-3, 3)), rng.uniform(0.1, 0.6)});
    // Start at rest outside every margin.
    Vec2 p;
    auto slack_of = [&](const Vec2& x, int k, Vec2* q) {
      if (k == 0) {
        if (q) *q = Vec2(wall_x, x.y());
        return wall_x - x.x() - radius - c.margin;
      }
      const Disc& d = discs[static_cast<std::size_t>(k - 1)];
      const Vec2 rel = x - d.c;
      if (q) *q = d.c + d.r * rel / rel.norm();
      return rel.norm() - d.r - radius - c.margin;
    };
    const int n_obs = 1 + static_cast<int>(discs.size());
    for (int tries = 0;; ++tries) {
      ASSERT_LT(tries, 10000);
      p = Vec2(rng.uniform(-4, 2.8), rng.uniform(-4, 4));
      bool ok = true;
      for (int k = 0; k < n_obs; ++k) ok = ok && slack_of(p, k, nullptr) > 0.0;
      if (ok) break;
    }
    double th = rng.uniform(-3.14, 3.14), v = 0.0;
    const bool chord = rng.uniform() < 0.5;
    double min_slack = kInf;
    for (int step = 0; step < 1500; ++step) {
      std::vector<SensedObstacle> sensed;
      for (int k = 0; k < n_obs; ++k) {
        Vec2 q;
        const double s = slack_of(p, k, &q);
        ASSERT_GE(s, -1e-12) << "seed " << seed << " step " << step << " obstacle " << k;
        min_slack = std::min(min_slack, s);
        if (s + c.margin <= c.sensing_range) {
          // Invariant c(v) ≤ s_o for every sensed obstacle (up to round-off).
          ASSERT_LE(obstacle_commitment(v, c), s + 1e-12) << "seed " << seed << " step " << step;
          sensed.push_back(SensedObstacle{k, q, s + c.margin});
        }
      }
      const ObstacleCap cap = obstacle_cap(sensed, c);
      // Adversarial nominal: mostly full throttle, sometimes reverse; random turning.
      const double a_nom = rng.uniform() < 0.8 ? (rng.uniform() < 0.7 ? 5.0 : -5.0) : rng.uniform(-5, 5);
      const double omega = rng.uniform(-2, 2);
      FilterResult fr;
      fr.a = std::clamp(a_nom, c.a_min, c.a_max);
      fr.omega = omega;
      const ObstacleClamp cl = apply_obstacle_cap(v, cap, c, -2.0, 2.0, fr);
      ASSERT_FALSE(cl.infeasible) << "seed " << seed << " step " << step;
      capped += cl.clipped ? 1 : 0;
      ++steps;
      const double v_next = v + fr.a * c.dt;
      ASSERT_LE(std::abs(v_next), cap.v_cap + 1e-12);
      if (chord) {
        const double x = fr.omega * c.dt / 2;
        const double sinc = std::abs(x) < 1e-8 ? 1.0 : std::sin(x) / x;
        p += v_next * c.dt * sinc * heading(th + x);
        th += fr.omega * c.dt;
      } else {
        th += fr.omega * c.dt;
        p += v_next * c.dt * heading(th);
      }
      v = v_next;
      if (p.norm() > 50) break;  // left the scene
    }
    if (min_slack < 0.02) ++came_close;
  }
  EXPECT_GT(came_close, seeds / 2) << "the runs must actually press against the obstacles";
  EXPECT_GT(capped, steps / 20);
}

}  // namespace
}  // namespace flockbox
