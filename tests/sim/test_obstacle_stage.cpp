// ObstacleStage against a Box2D World with a few obstacles and an arena: per-agent sensing,
// paper rows, the flockbox cap, and a closed loop in velocity mode that never enters the margin.
#include "sim/obstacle_stage.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "core/random.hpp"
#include "scenario/scenario_error.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

Scenario stage_scenario(FilterKind filter) {
  Scenario s;
  s.source_file = "stage.json";
  s.n = 2;
  s.radius = 0.1;
  s.dt = 0.02;
  s.safety.filter = filter;
  s.safety.obstacles = true;
  s.safety.obstacle_margin = 0.05;
  s.safety.sensing_range = 1.5;
  s.safety.epsilon = 0.2;
  s.safety.a_min = -2.0;
  s.safety.a_max = 2.0;
  s.safety.braking = 1.5;
  return s;
}

std::vector<ObstacleDef> obstacles() {
  return {CircleObstacle(Vec2(2.0, 0.0), 0.5), BoxObstacle(Vec2(-1.5, 1.5), Vec2(0.4, 0.2), 0.3),
          PolygonObstacle({Vec2(0.0, -2.0), Vec2(1.0, -2.2), Vec2(0.5, -1.4)})};
}

World make_world(const std::vector<Vec2>& agents, const std::vector<ObstacleDef>& obs) {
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
  return World(wd, bodies, obs, arena);
}

AgentData agent_data(const World& w, int i) {
  const AgentKinematics k = w.agent(i);
  AgentData a;
  a.p = k.position;
  a.theta = k.theta;
  a.v = k.v;
  return a;
}

TEST(ObstacleStage, WantedOnlyWithObstaclesAndAFilter) {
  Scenario s = stage_scenario(FilterKind::kFlockbox);
  EXPECT_TRUE(ObstacleStage::wanted(s));
  s.safety.filter = FilterKind::kOff;
  EXPECT_FALSE(ObstacleStage::wanted(s));
  s = stage_scenario(FilterKind::kPaper);
  s.safety.obstacles = false;
  EXPECT_FALSE(ObstacleStage::wanted(s));
}

TEST(ObstacleStage, RejectsASensingRangeInsideTheMargin) {
  Scenario s = stage_scenario(FilterKind::kFlockbox);
  s.safety.sensing_range = 0.05;
  try {
    ObstacleStage st(s);
    FAIL() << "expected a ScenarioError";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("stage.json"), std::string::npos) << m;
    EXPECT_NE(m.find("safety.sensing_range"), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
  s = stage_scenario(FilterKind::kFlockbox);
  s.safety.obstacle_margin = -0.1;
  EXPECT_THROW(ObstacleStage{s}, ScenarioError);
}

TEST(ObstacleStage, SensesNearestFirstWithinRangeLikeTheWorld) {
  const Scenario s = stage_scenario(FilterKind::kFlockbox);
  World w = make_world({Vec2(0.6, -0.4), Vec2(-3.0, -2.0)}, obstacles());
  ObstacleStage st(s);
  Rng rng(4);
  std::vector<SensedObstacle> got;
  std::vector<ObstacleProximity> ref;
  long total = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Vec2 p(rng.uniform(-3.8, 3.8), rng.uniform(-2.8, 2.8));
    w.set_agent_state(0, p, 0.0, 0.0);
    for (int i = 0; i < 2; ++i) {
      st.sense(w, i, got);
      w.sense_obstacles(i, s.safety.sensing_range, ref);
      ASSERT_EQ(got.size(), ref.size());
      for (std::size_t k = 1; k < got.size(); ++k) EXPECT_LE(got[k - 1].distance, got[k].distance);
      for (const ObstacleProximity& r : ref) {
        const auto it = std::find_if(got.begin(), got.end(), [&](const SensedObstacle& g) { return g.id == r.obstacle; });
        ASSERT_NE(it, got.end());
        EXPECT_EQ(it->distance, r.distance);
        EXPECT_EQ(it->closest_point, r.closest_point);
        EXPECT_LE(it->distance, s.safety.sensing_range);
      }
      total += static_cast<long>(got.size());
      // Nothing within range was missed: the nearest obstacle overall, if within range, is there.
      const double nearest = w.min_obstacle_clearance(i);
      if (nearest <= s.safety.sensing_range) {
        ASSERT_FALSE(got.empty());
        EXPECT_NEAR(got.front().distance, nearest, 1e-12);
      }
    }
  }
  EXPECT_EQ(st.stats().calls, 600);
  EXPECT_EQ(st.stats().sensed, total);
  EXPECT_GT(total, 300);
}

TEST(ObstacleStage, PaperRowsAreTheZcbfRowsOfTheNearestSensedObstacles) {
  const Scenario s = stage_scenario(FilterKind::kPaper);
  World w = make_world({Vec2(1.2, -1.9), Vec2(-3.0, -2.0)}, obstacles());
  w.set_agent_state(0, Vec2(1.2, -1.9), 0.7, 0.4);
  ObstacleStage st(s, 2);
  const AgentData a = agent_data(w, 0);
  const std::span<const CbfRow> rows = st.paper_rows(w, 0, a);
  const auto& sensed = st.last_sensed();
  ASSERT_GE(sensed.size(), 3u);  // circle, polygon and the wall at y = −3 are within 1.5 m
  ASSERT_EQ(rows.size(), 2u);    // truncated to the nearest two
  EXPECT_EQ(st.stats().truncated, 1);
  const ObstacleZcbfParams zp{s.safety.obstacle_margin, s.safety.epsilon};
  for (std::size_t k = 0; k < rows.size(); ++k) {
    const ObstacleZcbfTerms t = obstacle_zcbf(a.p, a.theta, a.v, sensed[k].closest_point, s.radius, zp);
    EXPECT_EQ(rows[k].c, t.Lf);
    EXPECT_EQ(rows[k].g, Vec2(t.Lg_a, t.Lg_omega));
    EXPECT_DOUBLE_EQ(rows[k].alpha, s.safety.alpha_gain * t.h);
    EXPECT_EQ(rows[k].gamma_ref, s.safety.gamma_ref);
    EXPECT_EQ(st.last_terms()[k].h, t.h);
    EXPECT_NEAR(t.s, sensed[k].distance - s.safety.obstacle_margin, 1e-5);  // float32 Box2D positions
  }
  // Nothing within a 0.5 m range: no rows.
  Scenario near = s;
  near.safety.sensing_range = 0.5;
  ObstacleStage short_range(near);
  w.set_agent_state(0, Vec2(0.0, 0.5), 0.0, 0.0);
  EXPECT_TRUE(short_range.paper_rows(w, 0, agent_data(w, 0)).empty());
}

TEST(ObstacleStage, FlockboxCapClampsTowardAnObstacleAndBrakesInsideTheMargin) {
  const Scenario s = stage_scenario(FilterKind::kFlockbox);
  World w = make_world({Vec2(1.3, 0.0), Vec2(-3.0, -2.0)}, obstacles());
  ObstacleStage st(s);
  // 0.1 m from the circle's surface (0.05 m beyond the margin), heading at it with 0.3 m/s
  // (c(0.3) = 0.036 m ≤ 0.05 m: the invariant holds; v_cap(0.05) ≈ 0.332 m/s < 0.3 + 2·0.02).
  w.set_agent_state(0, Vec2(1.3, 0.0), 0.0, 0.3);
  FilterResult fr;
  fr.a = 2.0;
  fr.omega = 0.4;
  ObstacleCap cap = st.apply_flockbox_cap(w, 0, agent_data(w, 0), fr);
  EXPECT_EQ(st.last_sensed().front().id, 0);
  EXPECT_NEAR(cap.min_slack, 0.05, 1e-5);
  EXPECT_LT(fr.a, 2.0);
  EXPECT_LE(std::abs(agent_data(w, 0).v + fr.a * s.dt), cap.v_cap + 1e-12);
  EXPECT_EQ(fr.omega, 0.4);  // ω is not constrained by the obstacle rows
  EXPECT_EQ(st.stats().capped, 1);
  // Inside the margin: the interval is empty → brake, ω = 0, infeasible.
  w.set_agent_state(0, Vec2(1.37, 0.0), 0.0, 0.5);
  fr = FilterResult{};
  fr.a = 1.0;
  fr.omega = 0.4;
  cap = st.apply_flockbox_cap(w, 0, agent_data(w, 0), fr);
  EXPECT_LT(cap.min_slack, 0.0);
  EXPECT_TRUE(fr.infeasible);
  EXPECT_EQ(fr.omega, 0.0);
  EXPECT_NEAR(fr.a, -std::min(1.5, 0.5 / s.dt), 1e-5);
  EXPECT_EQ(st.stats().infeasible, 1);
  EXPECT_EQ(st.stats().violated, 1);
}

// The whole flockbox step: a clip at ω ≠ 0 re-runs the filter at ω = 0 (braking admissible there).
TEST(ObstacleStage, FilterFlockboxRefiltersAtZeroTurnWhenTheCapClips) {
  const Scenario s = stage_scenario(FilterKind::kFlockbox);
  World w = make_world({Vec2(1.3, 0.0), Vec2(-3.0, -2.0)}, obstacles());
  w.set_agent_state(0, Vec2(1.3, 0.0), 0.0, 0.3);
  SafetyParams p = DefaultSafetyParamsDef();
  p.dt = s.dt;
  p.brake = 1.5;
  p.a_min = s.safety.a_min;
  p.a_max = s.safety.a_max;
  p.omega_min = -3.0;
  p.omega_max = 3.0;
  const FlockboxFilter filter(p);
  ObstacleStage st(s);
  const AgentData a = agent_data(w, 0);
  OwnMeasurement self;
  self.id = 0;
  self.grad = -2.0 * a.p;
  self.hess = -2.0 * Mat2::Identity();
  self.theta = a.theta;
  self.v = a.v;
  const LocalView view{self, {}};
  FlockboxFilterState state;
  // Far from the cap: nothing changes, no re-filter.
  FlockboxFilterState ref_state;
  const FilterResult ref = filter.filter(view, 0.35, 1.0, ref_state);
  FilterResult fr = st.filter_flockbox(filter, view, 0.35, 1.0, state, w, 0, a);
  EXPECT_EQ(fr.a, ref.a);
  EXPECT_EQ(fr.omega, ref.omega);
  EXPECT_EQ(st.stats().refiltered, 0);
  // Full throttle: the obstacle interval clips a at ω = 1 → filtered again at ω = 0, then capped.
  state = FlockboxFilterState{};
  fr = st.filter_flockbox(filter, view, 3.0, 1.0, state, w, 0, a);
  EXPECT_EQ(st.stats().refiltered, 1);
  EXPECT_EQ(fr.omega, 0.0);
  EXPECT_LT(fr.a, p.a_max);
  EXPECT_LE(std::abs(a.v + fr.a * s.dt), obstacle_speed_cap(st.last_sensed().front().distance - 0.05, st.cap_params()) + 1e-12);
  EXPECT_TRUE(state.initialized);
  EXPECT_FALSE(fr.infeasible);
}

// Closed loop through Box2D (velocity mode, exact-unicycle chord): nominal full throttle with random
// turning; the cap alone keeps every agent out of the margin of every obstacle and wall.
TEST(ObstacleStage, ClosedLoopInBox2DNeverEntersTheMargin) {
  const Scenario s = stage_scenario(FilterKind::kFlockbox);
  Rng rng(77);
  double worst = 1e300;
  long capped = 0;
  for (int seed = 0; seed < 6; ++seed) {
    // One agent (agent–agent contacts would push it: outside the cap's assumptions).
    World w = make_world({Vec2(-0.5 + 0.2 * seed, 0.3)}, obstacles());
    w.set_agent_state(0, Vec2(-0.5 + 0.2 * seed, 0.3), rng.uniform(-3.1, 3.1), 0.0);
    ObstacleStage st(s);
    std::vector<double> omega(1, 0.0);
    for (int step = 0; step < 1500; ++step) {
      for (int i = 0; i < 1; ++i) {
        const AgentData a = agent_data(w, i);
        FilterResult fr;
        fr.a = std::clamp(rng.uniform() < 0.85 ? 3.0 : -3.0, s.safety.a_min, s.safety.a_max);
        if (step % 25 == 0) omega[static_cast<std::size_t>(i)] = rng.uniform(-2.0, 2.0);
        fr.omega = omega[static_cast<std::size_t>(i)];
        st.apply_flockbox_cap(w, i, a, fr);
        ASSERT_FALSE(fr.infeasible) << "seed " << seed << " step " << step << " agent " << i;
        w.command_velocity(i, a.v + fr.a * s.dt, fr.omega, s.dt);
      }
      w.step(s.dt);
      for (int i = 0; i < 1; ++i) {
        const double clearance = w.min_obstacle_clearance(i);
        worst = std::min(worst, clearance);
        ASSERT_GE(clearance, s.safety.obstacle_margin - 2e-5) << "seed " << seed << " step " << step;
      }
    }
    EXPECT_EQ(w.contacts().agent_obstacle_begins, 0);
    capped += st.stats().capped;
  }
  EXPECT_LT(worst, s.safety.obstacle_margin + 0.02) << "the runs must press against the obstacles";
  EXPECT_GT(capped, 100);
}

}  // namespace
}  // namespace flockbox
