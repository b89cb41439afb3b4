// ObstacleGuard: the paper rows of the nearest sensed obstacles, the flockbox cap and its counters,
// and the flockbox adapter's re-filter at ω = 0 when the cap clips a turning command.
#include "safety/obstacle_guard.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "safety/flockbox_filter.hpp"
#include "safety/flockbox_safety_filter.hpp"

namespace flockbox {
namespace {

SafetyParams guard_params() {
  SafetyParams p = DefaultSafetyParamsDef();
  p.dt = 0.02;
  p.epsilon = 0.2;
  p.a_min = -2.0;
  p.a_max = 2.0;
  p.omega_min = -3.0;
  p.omega_max = 3.0;
  p.brake = 1.5;
  return p;
}

ObstacleGuardDef guard_def() {
  ObstacleGuardDef d = DefaultObstacleGuardDef();
  d.margin = 0.05;
  d.sensing_range = 1.5;
  d.radius = 0.1;
  return d;
}

TEST(ObstacleGuard, RejectsASensingRangeInsideTheMargin) {
  ObstacleGuardDef d = guard_def();
  d.sensing_range = 0.05;
  EXPECT_THROW(ObstacleGuard(guard_params(), d), std::invalid_argument);
  d = guard_def();
  d.margin = -0.1;
  EXPECT_THROW(ObstacleGuard(guard_params(), d), std::invalid_argument);
  d = guard_def();
  d.max_paper_rows = kMaxQpRows + 1;
  EXPECT_THROW(ObstacleGuard(guard_params(), d), std::invalid_argument);
}

TEST(ObstacleGuard, PaperRowsAreTheZcbfRowsOfTheNearestSensedObstacles) {
  ObstacleGuardDef d = guard_def();
  d.max_paper_rows = 2;
  ObstacleGuard g(guard_params(), d);
  const Vec2 p(1.2, -1.9);
  const std::vector<SensedObstacle> sensed = {
      {1, Vec2(1.0, -1.5), 0.35}, {0, Vec2(1.7, -1.2), 0.76}, {3, Vec2(1.2, -3.0), 1.0}};
  g.observe(sensed);
  const auto rows = g.paper_rows(p, 0.7, 0.4, sensed);
  ASSERT_EQ(rows.size(), 2u);  // truncated to the nearest two
  EXPECT_EQ(g.stats().truncated, 1);
  EXPECT_EQ(g.stats().paper_rows, 2);
  EXPECT_EQ(g.stats().calls, 1);
  EXPECT_EQ(g.stats().sensed, 3);
  EXPECT_NEAR(g.stats().min_slack, 0.30, 1e-15);
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const ObstacleZcbfTerms t = obstacle_zcbf(p, 0.7, 0.4, sensed[k].closest_point, d.radius, g.zcbf_params());
    EXPECT_EQ(rows[k].c, t.Lf);
    EXPECT_EQ(rows[k].g, Vec2(t.Lg_a, t.Lg_omega));
    EXPECT_DOUBLE_EQ(rows[k].alpha, guard_params().alpha_gain * t.h);
    EXPECT_EQ(g.last_terms()[k].h, t.h);
  }
  EXPECT_TRUE(g.paper_rows(p, 0.7, 0.4, {}).empty());
}

TEST(ObstacleGuard, CapClampsTowardAnObstacleAndBrakesInsideTheMargin) {
  ObstacleGuard g(guard_params(), guard_def());
  // 0.1 m from the surface (0.05 m beyond the margin) at 0.3 m/s: c(0.3) = 0.036 ≤ 0.05.
  const std::vector<SensedObstacle> near = {{0, Vec2(1.5, 0.0), 0.1}};
  FilterResult fr;
  fr.a = 2.0;
  fr.omega = 0.4;
  ObstacleCap cap = g.cap(near);
  g.apply(0.3, cap, fr);
  EXPECT_NEAR(cap.min_slack, 0.05, 1e-15);
  EXPECT_LT(fr.a, 2.0);
  EXPECT_LE(std::abs(0.3 + fr.a * 0.02), cap.v_cap + 1e-12);
  EXPECT_EQ(fr.omega, 0.4);
  EXPECT_EQ(g.stats().capped, 1);
  // Inside the margin: empty interval → brake, ω = 0, infeasible.
  const std::vector<SensedObstacle> inside = {{0, Vec2(1.5, 0.0), 0.03}};
  fr = FilterResult{};
  fr.a = 1.0;
  fr.omega = 0.4;
  g.observe(inside);
  cap = g.cap(inside);
  g.apply(0.5, cap, fr);
  EXPECT_LT(cap.min_slack, 0.0);
  EXPECT_TRUE(fr.infeasible);
  EXPECT_EQ(fr.omega, 0.0);
  EXPECT_DOUBLE_EQ(fr.a, -1.5);
  EXPECT_EQ(g.stats().infeasible, 1);
  EXPECT_EQ(g.stats().violated, 1);
}

TEST(ObstacleGuard, FlockboxAdapterRefiltersAtZeroTurnWhenTheCapClips) {
  SafetyParams p = guard_params();
  p.directional_obstacles = false;  // the direction-agnostic cap (obstacle half-planes off)
  ObstacleGuard g(p, guard_def());
  FlockboxSafetyFilter adapter(p, 1);
  const FlockboxFilter direct(p);
  OwnMeasurement self;
  self.id = 0;
  self.grad = -2.0 * Vec2(1.3, 0.0);
  self.hess = -2.0 * Mat2::Identity();
  self.v = 0.3;
  const std::vector<SensedObstacle> sensed = {{0, Vec2(1.5, 0.0), 0.1}};
  AgentSafetyInput in;
  in.view = LocalView{self, {}};
  in.position = Vec2(1.3, 0.0);
  in.obstacles = sensed;
  in.guard = &g;
  // Far from the cap: the adapter's result is the filter's, no re-filter.
  in.v_nom = 0.35;
  in.omega_nom = 1.0;
  FlockboxFilterState ref_state;
  const FilterResult ref = direct.filter(in.view, 0.35, 1.0, ref_state);
  FilterResult fr;
  adapter.filter(in, fr);
  EXPECT_EQ(fr.a, ref.a);
  EXPECT_EQ(fr.omega, ref.omega);
  EXPECT_EQ(g.stats().refiltered, 0);
  // Full throttle: the cap clips a at ω = 1 → filtered again at ω = 0, then capped.
  FlockboxSafetyFilter fresh(p, 1);
  in.v_nom = 3.0;
  fr = FilterResult{};
  fresh.filter(in, fr);
  EXPECT_EQ(g.stats().refiltered, 1);
  EXPECT_EQ(fr.omega, 0.0);
  EXPECT_LT(fr.a, p.a_max);
  EXPECT_LE(std::abs(0.3 + fr.a * p.dt), obstacle_speed_cap(0.1 - 0.05, g.cap_params()) + 1e-12);
  EXPECT_TRUE(fresh.state(0).initialized);
  EXPECT_FALSE(fr.infeasible);
}

}  // namespace
}  // namespace flockbox
