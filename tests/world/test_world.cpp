#include "world/world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/random.hpp"

namespace flockbox {
namespace {

constexpr double kPi = std::numbers::pi;

AgentBodyDef agent_at(const Vec2& p, double theta, double radius = 0.1, double v0 = 0.0) {
  AgentBodyDef a = DefaultAgentBodyDef();
  a.position = p;
  a.theta = theta;
  a.radius = radius;
  a.v0 = v0;
  return a;
}

WorldDef world_def(ActuationMode mode) {
  WorldDef d = DefaultWorldDef();
  d.mode = mode;
  return d;
}

World make_world(const WorldDef& d, const std::vector<AgentBodyDef>& agents,
                 const std::vector<ObstacleDef>& obstacles = {}, const ArenaDef& arena = DefaultArenaDef()) {
  return World(d, agents, obstacles, arena);
}

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "<did not throw>";
}
bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// Accumulated float32 rounding of positions over a few hundred steps (half-ulp ~1e-7 per step).
constexpr double kFloatTol = 2e-4;

// ---------------------------------------------------------------- velocity mode (unicycle)

TEST(WorldVelocity, StraightLineMatchesUnicycle) {
  const Vec2 p0(0.3, -0.2);
  const double theta = 0.7, v = 0.8, dt = 0.01;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at(p0, theta)});
  for (int k = 1; k <= 500; ++k) {
    w.command_velocity(0, v, 0.0);
    w.step(dt);
    const AgentKinematics s = w.agent(0);
    ASSERT_LT((s.position - (p0 + v * k * dt * heading(theta))).norm(), kFloatTol) << "step " << k;
    ASSERT_NEAR(s.theta, theta, 1e-6);
    ASSERT_NEAR(s.v, v, 1e-6);
    ASSERT_NEAR(s.lateral_speed, 0.0, 1e-6);
  }
  EXPECT_NEAR(w.time(), 5.0, 1e-9);
}

Vec2 unicycle_circle(const Vec2& p0, double th0, double v, double om, double t) {
  return p0 + (v / om) * Vec2(std::sin(th0 + om * t) - std::sin(th0), -std::cos(th0 + om * t) + std::cos(th0));
}

TEST(WorldVelocity, ZeroOrderHoldTurnMatchesAnalyticCircle) {
  const Vec2 p0(1.0, 2.0);
  const double th0 = -0.4, v = 0.5, om = 1.3, dt = 0.01;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at(p0, th0)});
  for (int k = 1; k <= 600; ++k) {  // > 1 revolution
    w.command_velocity(0, v, om, dt);
    w.step(dt);
    const AgentKinematics s = w.agent(0);
    const double t = k * dt;
    ASSERT_LT((s.position - unicycle_circle(p0, th0, v, om, t)).norm(), kFloatTol) << "step " << k;
    ASSERT_NEAR(wrap_angle(s.theta - (th0 + om * t)), 0.0, kFloatTol) << "step " << k;
    ASSERT_NEAR(s.omega, om, 1e-6);
  }
}

TEST(WorldVelocity, EulerCommandMatchesDiscreteUnicycleAndZohIsCloser) {
  const Vec2 p0(0.0, 0.0);
  const double th0 = 0.2, v = 1.0, om = 2.0, dt = 0.02;
  World euler = make_world(world_def(ActuationMode::kVelocity), {agent_at(p0, th0)});
  World zoh = make_world(world_def(ActuationMode::kVelocity), {agent_at(p0, th0)});
  Vec2 p = p0;
  double th = th0;
  for (int k = 1; k <= 200; ++k) {
    euler.command_velocity(0, v, om);
    euler.step(dt);
    zoh.command_velocity(0, v, om, dt);
    zoh.step(dt);
    p += v * dt * heading(th);  // Box2D: velocity v·o(θ_k), then θ += ω dt
    th += om * dt;
    ASSERT_LT((euler.agent(0).position - p).norm(), kFloatTol) << "step " << k;
  }
  const Vec2 exact = unicycle_circle(p0, th0, v, om, 200 * dt);
  const double e_euler = (euler.agent(0).position - exact).norm();
  const double e_zoh = (zoh.agent(0).position - exact).norm();
  EXPECT_GT(e_euler, 5e-3);  // O(v·dt) offset of forward Euler
  EXPECT_LT(e_zoh, kFloatTol);
}

TEST(WorldVelocity, AngleStaysAccurateOverManyTurns) {
  // Box2D never wraps angles; World rewraps so float resolution does not decay.
  const double om = 3.0, dt = 0.01;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.0)});
  for (int k = 1; k <= 3000; ++k) {
    w.command_velocity(0, 0.0, om, dt);
    w.step(dt);
  }
  EXPECT_NEAR(wrap_angle(w.agent(0).theta - om * 30.0), 0.0, 2e-3);
  EXPECT_LE(std::abs(w.agent(0).theta), kPi);
}

// The speed is the unicycle's state, kept exact: reading it back from the body (the chord velocity
// along the new heading) would shrink it by sin(ωdt)/(ωdt) every step of a turn.
TEST(WorldVelocity, SpeedIsAnExactStateWhileTurning) {
  const double om = 3.0, dt = 0.01, a = 0.1;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.2, 0.1, 0.8)});
  EXPECT_EQ(w.agent(0).v, 0.8);  // v0 of the body def
  double v = 0.8;
  for (int k = 1; k <= 1000; ++k) {
    w.command_velocity(0, w.agent(0).v + a * dt, om, dt);  // v' = v + a dt, as the filtered step does
    w.step(dt);
    v += a * dt;
    const AgentKinematics s = w.agent(0);
    ASSERT_EQ(s.v, v) << "step " << k;
    ASSERT_EQ(s.omega, om) << "step " << k;
    // The body itself moves on the chord: its read-back forward speed is v·sin(ωdt)/(ωdt) (float32).
    ASSERT_NEAR(s.body_v, v * std::sin(om * dt) / (om * dt), 1e-5 * v) << "step " << k;
  }
  EXPECT_NEAR(v, 1.8, 1e-12);
  w.set_agent_state(0, {1, 1}, 0.0, 0.3, -1.0);
  EXPECT_EQ(w.agent(0).v, 0.3);
  EXPECT_EQ(w.agent(0).omega, -1.0);
}

TEST(WorldVelocity, StepRejectsSpeedAboveBox2dCap) {
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.0)});
  w.command_velocity(0, 300.0, 0.0);
  const std::string m = message_of([&] { w.step(0.01); });
  EXPECT_TRUE(has(m, "agent 0 would move 3 m")) << m;
  EXPECT_TRUE(has(m, "b2_maxTranslation")) << m;
  EXPECT_THROW(w.step(0.0), std::invalid_argument);
  EXPECT_THROW(w.step(std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
}

// A command given with its dt that exceeds Box2D's per-step caps is held at kStepCapFraction of them
// and counted, so a run goes on (before: World::step threw and the run folder lost its summary).
TEST(WorldVelocity, ACommandAboveBox2dCapIsHeldAndCounted) {
  const double dt = 0.01, vmax = kStepCapFraction * 2.0 / dt, wmax = kStepCapFraction * (kPi / 2) / dt;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.0), agent_at({5, 0}, 0.0)});
  EXPECT_EQ(w.step_cap().held_commands, 0);
  EXPECT_TRUE(std::isnan(w.step_cap().first_time));
  w.command_velocity(0, 1.0, 0.5, dt);
  w.command_velocity(1, 1.0, 0.5, dt);
  w.step(dt);
  EXPECT_EQ(w.step_cap().held_commands, 0) << "commands within the caps are untouched";
  const Vec2 before = w.agent(1).position;
  w.command_velocity(0, 1.0, 0.5, dt);
  w.command_velocity(1, -300.0, 400.0, dt);  // asks for 3 m and 4 rad in one step
  ASSERT_NO_THROW(w.step(dt));
  const StepCapStats c = w.step_cap();
  EXPECT_EQ(c.held_commands, 1);
  EXPECT_EQ(c.first_agent, 1);
  EXPECT_DOUBLE_EQ(c.first_time, dt);
  EXPECT_DOUBLE_EQ(c.first_move, 3.0);
  EXPECT_DOUBLE_EQ(c.first_turn, 4.0);
  EXPECT_EQ(w.agent(1).v, -vmax) << "the speed state is the held speed";
  EXPECT_NEAR(w.agent(1).omega, wmax, 1e-4);  // Box2D's cap is a float
  EXPECT_EQ(w.agent(0).v, 1.0);
  EXPECT_NEAR((w.agent(1).position - before).norm(), vmax * dt * std::sin(wmax * dt / 2) / (wmax * dt / 2), 1e-4);
}

TEST(WorldForce, AStepAboveBox2dCapIsHeldAndCounted) {
  const double dt = 0.01, vmax = kStepCapFraction * 2.0 / dt;
  for (const bool exact : {false, true}) {
    WorldDef d = world_def(ActuationMode::kForce);
    d.max_force_accel = 1e5;
    d.max_angular_accel = 1e7;
    d.exact_turn_rate = exact;
    World w = make_world(d, {agent_at({0, 0}, 0.0, 0.1, 150.0)});
    w.command_force(0, 1e4, 0.0, dt);  // 150 + 100 m/s: 2.5 m in one step
    ASSERT_NO_THROW(w.step(dt));
    EXPECT_EQ(w.step_cap().held_commands, 1);
    EXPECT_NEAR(w.agent(0).v, vmax, 1e-3);
    EXPECT_NEAR(w.agent(0).position.x(), vmax * dt, 1e-4);
    w.command_force(0, 0.0, 1e4, dt);  // turn 100 rad in one step
    ASSERT_NO_THROW(w.step(dt));
    EXPECT_EQ(w.step_cap().held_commands, 2);
    EXPECT_LE(std::abs(w.agent(0).theta), kPi / 2);
  }
}

TEST(WorldVelocity, ModeAndIndexAreChecked) {
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.0)});
  EXPECT_THROW(w.command_force(0, 1.0, 0.0, 0.01), std::logic_error);
  EXPECT_THROW(w.command_velocity(1, 1.0, 0.0), std::out_of_range);
  EXPECT_THROW(w.agent(-1), std::out_of_range);
  EXPECT_THROW(w.command_velocity(0, std::numeric_limits<double>::quiet_NaN(), 0.0), std::invalid_argument);
  World f = make_world(world_def(ActuationMode::kForce), {agent_at({0, 0}, 0.0)});
  EXPECT_THROW(f.command_velocity(0, 1.0, 0.0), std::logic_error);
  EXPECT_THROW(f.command_force(0, 1.0, 0.0, 0.0), std::invalid_argument);
}

// ---------------------------------------------------------------- force mode

TEST(WorldForce, ImpulseRemovesLateralVelocity) {
  const double dt = 0.01;
  World w = make_world(world_def(ActuationMode::kForce), {agent_at({0, 0}, 0.3)});
  w.set_agent_state(0, {0.5, 0.5}, 0.3, 0.5, 0.0, 0.4);
  ASSERT_NEAR(w.agent(0).lateral_speed, 0.4, 1e-6);  // the setup really slides sideways
  w.command_force(0, 0.0, 0.0, dt);
  w.step(dt);
  EXPECT_NEAR(w.agent(0).lateral_speed, 0.0, 1e-6);
  EXPECT_NEAR(w.agent(0).v, 0.5, 1e-6);
}

TEST(WorldForce, NonholonomicConstraintHoldsWhileTurning) {
  const double dt = 0.01;
  World w = make_world(world_def(ActuationMode::kForce), {agent_at({0, 0}, 0.0)});
  for (int k = 0; k < 300; ++k) {
    w.command_force(0, 0.5, 2.0, dt);
    ASSERT_NEAR(w.agent(0).lateral_speed, 0.0, 1e-6) << "after impulse, step " << k;
    w.step(dt);
    const AgentKinematics s = w.agent(0);
    // The heading turns by ω·dt during the step while the velocity keeps its direction.
    ASSERT_LE(std::abs(s.lateral_speed), std::abs(s.v) * std::abs(s.omega) * dt * 1.01 + 1e-6) << "step " << k;
  }
}

// Force mode reads v back from the body. Measured: with a = 0 and a deadbeat turn at ω, the no-slip
// impulse projects the velocity onto the turned heading, so v shrinks by cos(ωdt) per step (the
// wheels' lateral impulse takes that kinetic energy; O(dt²) per step, like any first-order scheme).
TEST(WorldForce, NoSlipImpulseProjectsTheSpeedOntoTheTurnedHeading) {
  const double om = 3.0, dt = 0.01;
  WorldDef d = world_def(ActuationMode::kForce);
  d.torque_gain = 1000.0;  // deadbeat: ω = om after the first step
  World w = make_world(d, {agent_at({0, 0}, 0.0, 0.1, 0.8)});
  w.command_force(0, 0.0, om, dt);
  w.step(dt);
  const double v1 = w.agent(0).v;
  for (int k = 1; k <= 100; ++k) {
    w.command_force(0, 0.0, om, dt);
    w.step(dt);
  }
  EXPECT_NEAR(w.agent(0).v, v1 * std::pow(std::cos(om * dt), 100), 1e-5);
  EXPECT_LT(w.agent(0).v, v1 - 0.03);  // 0.8·(1 − cos(0.03)^100) ≈ 0.036 lost
}

TEST(WorldForce, ConstantAccelerationGivesVEqualsAT) {
  const double a = 1.5, dt = 0.01;
  World w = make_world(world_def(ActuationMode::kForce), {agent_at({0, 0}, 0.0, 0.15)});
  for (int k = 1; k <= 150; ++k) {
    w.command_force(0, a, 0.0, dt);
    w.step(dt);
    const AgentKinematics s = w.agent(0);
    ASSERT_NEAR(s.v, a * k * dt, 5e-5) << "step " << k;
    // Semi-implicit Euler: x_k = Σ_{j≤k} a j dt² = a dt² k(k+1)/2.
    ASSERT_NEAR(s.position.x(), a * dt * dt * k * (k + 1) / 2.0, 5e-5) << "step " << k;
  }
}

TEST(WorldForce, AccelerationIsClampedToMaxForceAccel) {
  WorldDef d = world_def(ActuationMode::kForce);
  d.max_force_accel = 2.0;
  World w = make_world(d, {agent_at({0, 0}, 0.0)});
  for (int k = 0; k < 10; ++k) {
    w.command_force(0, -50.0, 0.0, 0.01);
    w.step(0.01);
  }
  EXPECT_NEAR(w.agent(0).v, -0.2, 1e-5);
}

// flockbox mode (WorldDef::exact_turn_rate): the heading after the step is θ + ω dt whatever the torque
// gain, as the filter's step model assumes; the default (torque tracking) lags with k·dt < 1.
TEST(WorldForce, ExactTurnRateGivesTheCommandedHeading) {
  const double dt = 0.01;
  Rng rng(21);
  WorldDef d = world_def(ActuationMode::kForce);
  d.torque_gain = 50.0;  // k·dt = 0.5: first-order lag without the option
  d.exact_turn_rate = true;
  WorldDef lag = d;
  lag.exact_turn_rate = false;
  World w = make_world(d, {agent_at({0, 0}, 0.0)});
  World l = make_world(lag, {agent_at({0, 0}, 0.0)});
  double worst = 0.0, worst_lag = 0.0;
  for (int k = 0; k < 200; ++k) {
    const double omega = rng.uniform(-3.0, 3.0), a = rng.uniform(-2.0, 2.0);
    const double th = w.agent(0).theta, th_l = l.agent(0).theta;
    w.command_force(0, a, omega, dt);
    l.command_force(0, a, omega, dt);
    w.step(dt);
    l.step(dt);
    worst = std::max(worst, std::abs(wrap_angle(w.agent(0).theta - (th + omega * dt))));
    worst_lag = std::max(worst_lag, std::abs(wrap_angle(l.agent(0).theta - (th_l + omega * dt))));
  }
  EXPECT_LT(worst, 1e-6);      // float32 angle
  EXPECT_GT(worst_lag, 1e-3);  // the cause of the force-mode certificate failures (docs/safety.md)
}

TEST(WorldForce, OmegaTracksTargetDeadbeatAndFirstOrder) {
  const double dt = 0.01, target = 1.7;
  WorldDef d = world_def(ActuationMode::kForce);
  d.torque_gain = 1000.0;  // k·dt ≥ 1: deadbeat
  World fast = make_world(d, {agent_at({0, 0}, 0.0)});
  fast.command_force(0, 0.0, target, dt);
  fast.step(dt);
  EXPECT_NEAR(fast.agent(0).omega, target, 1e-5);

  d.torque_gain = 20.0;  // error shrinks by (1 − k·dt) = 0.8 per step
  World slow = make_world(d, {agent_at({0, 0}, 0.0)});
  for (int k = 1; k <= 30; ++k) {
    slow.command_force(0, 0.0, target, dt);
    slow.step(dt);
    ASSERT_NEAR(slow.agent(0).omega, target * (1.0 - std::pow(0.8, k)), 1e-5) << "step " << k;
  }
}

// ---------------------------------------------------------------- contacts

TEST(WorldContacts, HeadOnAgentsBeginExactlyOnce) {
  // Gap 2.015 − 0.2 = 1.815 m closes at 1 m/s: analytic first touch t* = 1.815 s.
  const double dt = 0.01, t_star = 1.815;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({-1.0, 0}, 0.0), agent_at({1.015, 0}, kPi)});
  EXPECT_NEAR(w.min_agent_surface_gap(), 1.815, 1e-6);
  for (int k = 0; k < 400; ++k) {
    w.command_velocity(0, 0.5, 0.0);
    w.command_velocity(1, 0.5, 0.0);
    w.step(dt);
    if (w.time() < t_star - 1e-9) {
      ASSERT_EQ(w.contacts().agent_agent_begins, 0) << "t=" << w.time();
    }
  }
  const ContactStats c = w.contacts();
  EXPECT_EQ(c.agent_agent_begins, 1);
  EXPECT_EQ(c.agent_obstacle_begins, 0);
  EXPECT_EQ(c.first_pair_a, 0);
  EXPECT_EQ(c.first_pair_b, 1);
  // Recorded at the start of the step whose positions first overlap: within one step after t*.
  EXPECT_GE(c.first_agent_agent_time, t_star - 1e-6);
  EXPECT_LE(c.first_agent_agent_time, t_star + dt + 1e-6);
  EXPECT_TRUE(std::isnan(c.first_agent_obstacle_time));
  EXPECT_EQ(w.touching_agent_pairs(), 1);
  EXPECT_EQ(w.touching_obstacle_pairs(), 0);
  // Pushed together but held apart by the solver to within Box2D's linear slop (5 mm).
  EXPECT_LE(w.min_agent_surface_gap(), 0.0);
  EXPECT_GT(w.min_agent_surface_gap(), -0.01);
}

struct ObstacleCase {
  const char* name;
  std::vector<ObstacleDef> obstacles;
  bool arena;
  int expected_obstacle;
  double t_star;  // analytic first touch for a 0.1 m agent from the origin at 1 m/s along +x; NaN if not simple
};

class WorldObstacleContacts : public ::testing::TestWithParam<ObstacleCase> {};

TEST_P(WorldObstacleContacts, DrivenAgentRecordsObstacleContact) {
  const ObstacleCase& oc = GetParam();
  const double dt = 0.01;
  ArenaDef arena = DefaultArenaDef();
  if (oc.arena) {
    arena.enabled = true;
    arena.xmin = -3.0;
    arena.xmax = 2.003;
    arena.ymin = -3.0;
    arena.ymax = 3.0;
  }
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.0)}, oc.obstacles, arena);
  double clearance_before = w.min_obstacle_clearance(0);
  for (int k = 0; k < 300; ++k) {
    w.command_velocity(0, 1.0, 0.0);
    const long before = w.contacts().agent_obstacle_begins;
    w.step(dt);
    if (before == 0 && w.contacts().agent_obstacle_begins == 1) {
      // Box2D saw the overlap in the positions this step started from; our geometry agrees.
      EXPECT_LE(clearance_before, 1e-5);
      EXPECT_GT(clearance_before, -dt - 1e-5);
    }
    clearance_before = w.min_obstacle_clearance(0);
  }
  const ContactStats c = w.contacts();
  EXPECT_GE(c.agent_obstacle_begins, 1);
  EXPECT_EQ(c.agent_agent_begins, 0);
  EXPECT_EQ(c.first_obstacle_agent, 0);
  EXPECT_EQ(c.first_obstacle, oc.expected_obstacle);
  EXPECT_EQ(w.touching_obstacle_pairs(), 1);
  EXPECT_LE(w.min_obstacle_clearance(0), 1e-6);
  EXPECT_GT(w.min_obstacle_clearance(0), -0.01);
  if (!std::isnan(oc.t_star)) {
    EXPECT_GE(c.first_agent_obstacle_time, oc.t_star - 1e-6);
    EXPECT_LE(c.first_agent_obstacle_time, oc.t_star + dt + 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Shapes, WorldObstacleContacts,
    ::testing::Values(
        ObstacleCase{"circle", {CircleObstacle({2.003, 0}, 0.5)}, false, 0, 1.403},
        ObstacleCase{"box", {BoxObstacle({2.003, 0}, {0.5, 1.0})}, false, 0, 1.403},
        ObstacleCase{"rotated_box", {BoxObstacle({2.2, 0.0}, {0.5, 2.0}, 0.3)}, false, 0,
                     std::numeric_limits<double>::quiet_NaN()},
        ObstacleCase{"polygon", {PolygonObstacle({{1.503, -1.0}, {3.0, -0.5}, {3.0, 0.7}, {1.503, 1.0}})}, false, 0,
                     1.403},
        ObstacleCase{"wall", {}, true, 1, 1.903}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(WorldContacts, FarApartAgentsRecordNone) {
  std::vector<AgentBodyDef> agents;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) agents.push_back(agent_at({-4.0 + 2.0 * i, -4.0 + 2.0 * j}, 0.5));
  ArenaDef arena = DefaultArenaDef();
  arena.enabled = true;
  World w = make_world(world_def(ActuationMode::kVelocity), agents, {CircleObstacle({0, 8}, 0.5)}, arena);
  for (int k = 0; k < 200; ++k) {
    for (int i = 0; i < w.agent_count(); ++i) w.command_velocity(i, 0.5, 0.0);
    w.step(0.01);
  }
  EXPECT_EQ(w.contacts().agent_agent_begins, 0);
  EXPECT_EQ(w.contacts().agent_obstacle_begins, 0);
  EXPECT_EQ(w.touching_agent_pairs(), 0);
  EXPECT_NEAR(w.min_agent_surface_gap(), 1.8, kFloatTol);
}

TEST(WorldContacts, MovedWorldKeepsCountingContacts) {
  World a = make_world(world_def(ActuationMode::kVelocity), {agent_at({-0.5, 0}, 0.0), agent_at({0.5, 0}, kPi)});
  World b = std::move(a);
  for (int k = 0; k < 100; ++k) {
    b.command_velocity(0, 0.5, 0.0);
    b.command_velocity(1, 0.5, 0.0);
    b.step(0.01);
  }
  EXPECT_EQ(b.contacts().agent_agent_begins, 1);
}

TEST(WorldContacts, MinAgentSurfaceGapMatchesBruteForce) {
  Rng rng(42);
  std::vector<AgentBodyDef> agents;
  for (int i = 0; i < 300; ++i)
    agents.push_back(agent_at({rng.uniform(-5, 5), rng.uniform(-5, 5)}, 0.0, rng.uniform(0.05, 0.2)));
  World w = make_world(world_def(ActuationMode::kVelocity), agents);
  double brute = std::numeric_limits<double>::infinity();
  for (int i = 0; i < w.agent_count(); ++i)
    for (int j = i + 1; j < w.agent_count(); ++j)
      brute = std::min(brute, (w.agent(i).position - w.agent(j).position).norm() - w.agent_radius(i) - w.agent_radius(j));
  EXPECT_DOUBLE_EQ(w.min_agent_surface_gap(), brute);
}

// ---------------------------------------------------------------- geometry queries

// Analytic surface distance and closest point, in double, for the test shapes.
struct Closest {
  Vec2 point;
  double distance;  // from the centre, before subtracting the agent radius
};

Closest closest_on_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 e = b - a;
  const double t = std::clamp((p - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
  const Vec2 q = a + t * e;
  return {q, (p - q).norm()};
}

Closest closest_on_polygon(const Vec2& p, const std::vector<Vec2>& v) {
  Closest best{v[0], std::numeric_limits<double>::infinity()};
  bool inside = true;
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Vec2& a = v[k];
    const Vec2& b = v[(k + 1) % v.size()];
    const Closest c = closest_on_segment(p, a, b);
    if (c.distance < best.distance) best = c;
    const Vec2 e = b - a;
    if (e.x() * (p - a).y() - e.y() * (p - a).x() < 0.0) inside = false;
  }
  if (inside) best.distance = -best.distance;
  return best;
}

std::vector<Vec2> box_corners(const Vec2& c, const Vec2& h, double angle) {
  const Eigen::Rotation2Dd R(angle);
  return {c + R * Vec2(-h.x(), -h.y()), c + R * Vec2(h.x(), -h.y()), c + R * Vec2(h.x(), h.y()),
          c + R * Vec2(-h.x(), h.y())};
}

class WorldQueries : public ::testing::Test {
 protected:
  const Vec2 circle_c{2.0, 0.5};
  const double circle_r = 0.5;
  const Vec2 box_c{0.0, 2.0}, box_h{1.0, 0.25};
  const double box_angle = 0.6;
  const std::vector<Vec2> poly{{1.0, -3.0}, {3.0, -3.5}, {3.5, -2.0}, {2.5, -0.5}, {1.0, -1.5}};
  const double agent_r = 0.1;

  World make() {
    ArenaDef arena = DefaultArenaDef();
    arena.enabled = true;
    arena.xmin = -5;
    arena.xmax = 6;
    arena.ymin = -6;
    arena.ymax = 5;
    return make_world(world_def(ActuationMode::kVelocity), {agent_at({0, 0}, 0.0, agent_r), agent_at({-3, -3}, 0.0)},
                      {CircleObstacle(circle_c, circle_r), BoxObstacle(box_c, box_h, box_angle), PolygonObstacle(poly)},
                      arena);
  }

  Closest analytic(int obstacle, const Vec2& p) const {
    if (obstacle == 0) {
      const Vec2 d = p - circle_c;
      return {circle_c + circle_r * d.normalized(), d.norm() - circle_r};
    }
    if (obstacle == 1) return closest_on_polygon(p, box_corners(box_c, box_h, box_angle));
    return closest_on_polygon(p, poly);
  }
};

TEST_F(WorldQueries, SenseObstaclesMatchesAnalyticGeometry) {
  World w = make();
  const std::vector<Vec2> probes{{0, 0}, {1.5, 2.5}, {-2, 1}, {1.2, 0.3}, {0.5, -1.0}, {3.6, -3.8}, {2.0, -2.0}};
  std::vector<ObstacleProximity> out;
  for (const Vec2& p : probes) {
    w.set_agent_state(0, p, 0.3, 0.0);
    w.sense_obstacles(0, 100.0, out);
    ASSERT_EQ(out.size(), 7u);  // 3 obstacles + 4 walls
    for (int k = 0; k < 3; ++k) {
      ASSERT_EQ(out[static_cast<std::size_t>(k)].obstacle, k);
      const Closest c = analytic(k, p);
      const ObstacleProximity& got = out[static_cast<std::size_t>(k)];
      EXPECT_NEAR(got.distance, c.distance - agent_r, 2e-5) << "obstacle " << k << " probe " << p.transpose();
      EXPECT_LT((got.closest_point - c.point).norm(), 2e-5) << "obstacle " << k << " probe " << p.transpose();
    }
    // Walls: xmin, xmax, ymin, ymax.
    EXPECT_NEAR(out[3].distance, p.x() + 5 - agent_r, 2e-5);
    EXPECT_NEAR(out[4].distance, 6 - p.x() - agent_r, 2e-5);
    EXPECT_NEAR(out[5].distance, p.y() + 6 - agent_r, 2e-5);
    EXPECT_NEAR(out[6].distance, 5 - p.y() - agent_r, 2e-5);
    double expect_min = std::numeric_limits<double>::infinity();
    for (const auto& o : out) expect_min = std::min(expect_min, o.distance);
    EXPECT_NEAR(w.min_obstacle_clearance(0), expect_min, 1e-9);
  }
}

TEST_F(WorldQueries, RangeFilterIncludesExactlyTheObstaclesWithinRange) {
  World w = make();
  std::vector<ObstacleProximity> out;
  const Vec2 p(0.0, 0.0);
  const double d_circle = analytic(0, p).distance - agent_r;  // ≈ 1.46
  const double d_box = analytic(1, p).distance - agent_r;
  ASSERT_LT(d_box, d_circle);
  w.sense_obstacles(0, d_box - 1e-3, out);
  EXPECT_TRUE(out.empty());
  w.sense_obstacles(0, d_box + 1e-3, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].obstacle, 1);
  w.sense_obstacles(0, d_circle + 1e-3, out);
  ASSERT_GE(out.size(), 2u);
  EXPECT_EQ(out[0].obstacle, 0);
  EXPECT_EQ(out[1].obstacle, 1);
  EXPECT_THROW(w.sense_obstacles(0, -1.0, out), std::invalid_argument);
}

TEST_F(WorldQueries, PenetrationGivesNegativeDistance) {
  World w = make();
  std::vector<ObstacleProximity> out;
  const Vec2 inside_poly(2.5, -2.5);
  w.set_agent_state(0, inside_poly, 0.0, 0.0);
  w.sense_obstacles(0, 0.0, out);
  ASSERT_EQ(out.size(), 1u);
  const Closest c = analytic(2, inside_poly);
  ASSERT_LT(c.distance, 0.0);
  EXPECT_NEAR(out[0].distance, c.distance - agent_r, 2e-5);
  EXPECT_LT((out[0].closest_point - c.point).norm(), 2e-5);
  const Vec2 overlap_circle = circle_c + Vec2(0.55, 0.0);
  w.set_agent_state(0, overlap_circle, 0.0, 0.0);
  EXPECT_NEAR(w.min_obstacle_clearance(0), -0.05, 2e-6);
}

TEST_F(WorldQueries, LineOfSight) {
  World w = make();
  EXPECT_FALSE(w.line_of_sight({0.5, 0.5}, {3.5, 0.5}));      // through the circle
  EXPECT_TRUE(w.line_of_sight({0.5, 1.1}, {3.5, 1.1}));       // just above it
  EXPECT_FALSE(w.line_of_sight({0.0, 0.5}, {0.0, 3.5}));      // through the rotated box
  EXPECT_FALSE(w.line_of_sight({0.0, -2.5}, {4.0, -2.5}));    // through the polygon
  EXPECT_TRUE(w.line_of_sight({-2.9, -3.5}, {-3.1, -2.0}));   // through agent 1: agents never block
  EXPECT_FALSE(w.line_of_sight({0.0, -0.2}, {7.0, -0.2}));    // out through the xmax wall
  EXPECT_TRUE(w.line_of_sight({-1.0, -1.0}, {-1.0, -1.0}));   // a free point
  EXPECT_FALSE(w.line_of_sight(circle_c, circle_c));           // a point inside an obstacle
}

// ---------------------------------------------------------------- construction and determinism

TEST(WorldConstruction, InvalidDefsThrowWithNumbers) {
  const WorldDef d = world_def(ActuationMode::kVelocity);
  std::string m = message_of([&] { make_world(d, {agent_at({0, 0}, 0.0, 0.0)}); });
  EXPECT_TRUE(has(m, "agent 0 radius must be > 0, got 0")) << m;
  m = message_of([&] { make_world(d, {agent_at({0, std::nan("")}, 0.0)}); });
  EXPECT_TRUE(has(m, "agent 0 position must be finite")) << m;
  m = message_of([&] { make_world(d, {}, {PolygonObstacle({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}})}); });
  EXPECT_TRUE(has(m, "not strictly convex")) << m;
  std::vector<Vec2> nine;
  for (int k = 0; k < 9; ++k) nine.push_back(heading(k * 2.0 * kPi / 9.0));
  m = message_of([&] { make_world(d, {}, {CircleObstacle({5, 5}, 1), PolygonObstacle(nine)}); });
  EXPECT_TRUE(has(m, "obstacle 1: polygon needs 3..8 vertices")) << m;
  ArenaDef arena = DefaultArenaDef();
  arena.enabled = true;
  m = message_of([&] { make_world(d, {agent_at({9.95, 0}, 0.0)}, {}, arena); });
  EXPECT_TRUE(has(m, "agent 0 at (9.95, 0) with radius 0.1 is not inside the arena x [-10, 10]")) << m;
}

TEST(WorldConstruction, InitialSpeedAndCounts) {
  ArenaDef arena = DefaultArenaDef();
  arena.enabled = true;
  World w = make_world(world_def(ActuationMode::kVelocity), {agent_at({1, 1}, 0.5, 0.1, 0.7), agent_at({-1, 1}, 0.0)},
                       {CircleObstacle({5, 5}, 1)}, arena);
  EXPECT_EQ(w.agent_count(), 2);
  EXPECT_EQ(w.obstacle_count(), 1);
  EXPECT_EQ(w.wall_count(), 4);
  EXPECT_NEAR(w.agent(0).v, 0.7, 1e-6);
  EXPECT_NEAR(w.agent(0).theta, 0.5, 1e-7);
  EXPECT_DOUBLE_EQ(w.agent_radius(0), 0.1);
}

struct Snapshot {
  std::vector<double> values;
  long aa = 0, ao = 0;
};

Snapshot run_crowd(ActuationMode mode) {
  Rng rng(7);
  std::vector<AgentBodyDef> agents;
  for (int i = 0; i < 40; ++i) {
    const Vec2 p(rng.uniform(-4, 4), rng.uniform(-4, 4));
    agents.push_back(agent_at(p, std::atan2(-p.y(), -p.x()), rng.uniform(0.1, 0.2)));  // all head for the centre
  }
  ArenaDef arena = DefaultArenaDef();
  arena.enabled = true;
  arena.xmin = arena.ymin = -5;
  arena.xmax = arena.ymax = 5;
  World w(world_def(mode), agents, std::vector<ObstacleDef>{CircleObstacle({0, 0}, 0.5)}, arena);
  const double dt = 0.01;
  for (int k = 0; k < 300; ++k) {
    for (int i = 0; i < w.agent_count(); ++i) {
      const double om = std::sin(0.05 * k + i);
      if (mode == ActuationMode::kVelocity)
        w.command_velocity(i, 1.0, om, dt);
      else
        w.command_force(i, 1.0 - w.agent(i).v, om, dt);
    }
    w.step(dt);
  }
  Snapshot s;
  for (int i = 0; i < w.agent_count(); ++i) {
    const AgentKinematics a = w.agent(i);
    s.values.insert(s.values.end(), {a.position.x(), a.position.y(), a.theta, a.v, a.omega, a.lateral_speed});
  }
  s.aa = w.contacts().agent_agent_begins;
  s.ao = w.contacts().agent_obstacle_begins;
  return s;
}

TEST(WorldDeterminism, IdenticalWorldsAreBitIdentical) {
  for (ActuationMode mode : {ActuationMode::kVelocity, ActuationMode::kForce}) {
    const Snapshot a = run_crowd(mode), b = run_crowd(mode);
    ASSERT_EQ(a.values.size(), b.values.size());
    EXPECT_EQ(std::memcmp(a.values.data(), b.values.data(), a.values.size() * sizeof(double)), 0);
    EXPECT_EQ(a.aa, b.aa);
    EXPECT_EQ(a.ao, b.ao);
    EXPECT_GT(a.aa, 0);  // the crowd really collides, so the contact solver is covered
    EXPECT_GT(a.ao, 0);
  }
}

}  // namespace
}  // namespace flockbox
