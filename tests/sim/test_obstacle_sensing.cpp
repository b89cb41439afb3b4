// ObstacleSensing against a Box2D World with a few obstacles and an arena (nearest first, nothing
// within range missed), and a closed loop in velocity mode where the guard's cap alone keeps one
// agent out of the margin of every obstacle and wall.
#include "sim/obstacle_sensing.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/random.hpp"
#include "safety/obstacle_guard.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

constexpr double kDt = 0.02, kRange = 1.5, kMargin = 0.05;

std::vector<ObstacleDef> obstacles() {
  return {CircleObstacle(Vec2(2.0, 0.0), 0.5), BoxObstacle(Vec2(-1.5, 1.5), Vec2(0.4, 0.2), 0.3),
          PolygonObstacle({Vec2(0.0, -2.0), Vec2(1.0, -2.2), Vec2(0.5, -1.4)})};
}

World make_world(const std::vector<Vec2>& agents) {
  WorldDef wd = DefaultWorldDef();
  wd.mode = ActuationMode::kVelocity;
  std::vector<AgentBodyDef> bodies;
  for (const Vec2& p : agents) {
    AgentBodyDef b = DefaultAgentBodyDef();
    b.position = p;
    b.radius = 0.1;
    bodies.push_back(b);
  }
  ArenaDef arena = DefaultArenaDef();
  arena.enabled = true;
  arena.xmin = -4;
  arena.xmax = 4;
  arena.ymin = -3;
  arena.ymax = 3;
  arena.wall_thickness = 0.3;
  return World(wd, bodies, obstacles(), arena);
}

TEST(ObstacleSensing, SensesNearestFirstWithinRangeLikeTheWorld) {
  World w = make_world({Vec2(0.6, -0.4), Vec2(-3.0, -2.0)});
  ObstacleSensing sensing;
  Rng rng(4);
  std::vector<SensedObstacle> got;
  std::vector<ObstacleProximity> ref;
  long total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    w.set_agent_state(0, Vec2(rng.uniform(-3.8, 3.8), rng.uniform(-2.8, 2.8)), 0.0, 0.0);
    for (int i = 0; i < 2; ++i) {
      sensing.sense(w, i, kRange, got);
      w.sense_obstacles(i, kRange, ref);
      ASSERT_EQ(got.size(), ref.size());
      for (std::size_t k = 1; k < got.size(); ++k) EXPECT_LE(got[k - 1].distance, got[k].distance);
      for (const ObstacleProximity& r : ref) {
        const auto it = std::find_if(got.begin(), got.end(), [&](const SensedObstacle& g) { return g.id == r.obstacle; });
        ASSERT_NE(it, got.end());
        EXPECT_EQ(it->distance, r.distance);
        EXPECT_EQ(it->closest_point, r.closest_point);
        EXPECT_LE(it->distance, kRange);
      }
      total += static_cast<long>(got.size());
      const double nearest = w.min_obstacle_clearance(i);
      if (nearest <= kRange) {
        ASSERT_FALSE(got.empty());
        EXPECT_NEAR(got.front().distance, nearest, 1e-12);
      }
    }
  }
  EXPECT_GT(total, 300);
}

// Nominal full throttle with random turning; the cap alone keeps the agent out of the margin.
TEST(ObstacleSensing, ClosedLoopInBox2DNeverEntersTheMargin) {
  SafetyParams p = DefaultSafetyParamsDef();
  p.dt = kDt;
  p.a_min = -2.0;
  p.a_max = 2.0;
  p.brake = 1.5;
  ObstacleGuardDef gd = DefaultObstacleGuardDef();
  gd.margin = kMargin;
  gd.sensing_range = kRange;
  gd.radius = 0.1;
  Rng rng(77);
  double worst = 1e300;
  long capped = 0;
  std::vector<SensedObstacle> sensed;
  for (int seed = 0; seed < 6; ++seed) {
    World w = make_world({Vec2(-0.5 + 0.2 * seed, 0.3)});
    w.set_agent_state(0, Vec2(-0.5 + 0.2 * seed, 0.3), rng.uniform(-3.1, 3.1), 0.0);
    ObstacleGuard guard(p, gd);
    ObstacleSensing sensing;
    double omega = 0.0;
    for (int step = 0; step < 1500; ++step) {
      const double v = w.agent(0).v;
      FilterResult fr;
      fr.a = std::clamp(rng.uniform() < 0.85 ? 3.0 : -3.0, p.a_min, p.a_max);
      if (step % 25 == 0) omega = rng.uniform(-2.0, 2.0);
      fr.omega = omega;
      sensing.sense(w, 0, kRange, sensed);
      guard.observe(sensed);
      guard.apply(v, guard.cap(sensed), fr);
      ASSERT_FALSE(fr.infeasible) << "seed " << seed << " step " << step;
      w.command_velocity(0, v + fr.a * kDt, fr.omega, kDt);
      w.step(kDt);
      const double clearance = w.min_obstacle_clearance(0);
      worst = std::min(worst, clearance);
      ASSERT_GE(clearance, kMargin - 2e-5) << "seed " << seed << " step " << step;
    }
    EXPECT_EQ(w.contacts().agent_obstacle_begins, 0);
    EXPECT_EQ(guard.stats().calls, 1500);
    capped += guard.stats().capped;
  }
  EXPECT_LT(worst, kMargin + 0.02) << "the runs must press against the obstacles";
  EXPECT_GT(capped, 100);
}

}  // namespace
}  // namespace flockbox
