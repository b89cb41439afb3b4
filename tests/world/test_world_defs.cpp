#include "world/world_defs.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace flockbox {
namespace {

template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "<did not throw>";
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(WorldDefs, DefaultsAreValid) {
  EXPECT_NO_THROW(validate(DefaultWorldDef()));
  EXPECT_NO_THROW(validate(DefaultAgentBodyDef(), 0));
  EXPECT_NO_THROW(validate(DefaultObstacleDef(), 0));
  ArenaDef arena = DefaultArenaDef();
  EXPECT_FALSE(arena.enabled);
  arena.enabled = true;
  EXPECT_NO_THROW(validate(arena));
  const WorldDef w = DefaultWorldDef();
  EXPECT_EQ(w.velocity_iterations, 8);
  EXPECT_EQ(w.position_iterations, 3);
  EXPECT_EQ(w.mode, ActuationMode::kVelocity);
}

TEST(WorldDefs, AgentRejectsBadNumbers) {
  AgentBodyDef a = DefaultAgentBodyDef();
  a.radius = 0.0;
  std::string m = message_of([&] { validate(a, 7); });
  EXPECT_TRUE(has(m, "agent 7 radius must be > 0")) << m;
  a.radius = -0.1;
  EXPECT_TRUE(has(message_of([&] { validate(a, 0); }), "-0.1")) << message_of([&] { validate(a, 0); });
  a = DefaultAgentBodyDef();
  a.position.x() = kNaN;
  m = message_of([&] { validate(a, 3); });
  EXPECT_TRUE(has(m, "agent 3 position must be finite")) << m;
  a = DefaultAgentBodyDef();
  a.density = 0.0;
  EXPECT_TRUE(has(message_of([&] { validate(a, 0); }), "density"));
  a = DefaultAgentBodyDef();
  a.theta = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(has(message_of([&] { validate(a, 0); }), "theta"));
}

TEST(WorldDefs, ObstacleRejectsBadCircleAndBox) {
  EXPECT_TRUE(has(message_of([] { validate(CircleObstacle({0, 0}, 0.0), 2); }), "obstacle 2 radius must be > 0"));
  EXPECT_TRUE(has(message_of([] { validate(CircleObstacle({kNaN, 0}, 1.0), 0); }), "center must be finite"));
  const std::string m = message_of([] { validate(BoxObstacle({0, 0}, {1.0, -0.5}), 4); });
  EXPECT_TRUE(has(m, "obstacle 4 half_extents.y must be > 0, got -0.5")) << m;
  EXPECT_TRUE(has(message_of([] { validate(BoxObstacle({0, 0}, {1, 1}, kNaN), 0); }), "angle"));
}

TEST(WorldDefs, PolygonAcceptsConvexCcw) {
  EXPECT_NO_THROW(validate(PolygonObstacle({{0, 0}, {1, 0}, {0, 1}}), 0));
  std::vector<Vec2> octagon;
  for (int k = 0; k < 8; ++k) octagon.push_back(heading(k * std::numbers::pi / 4.0));
  EXPECT_NO_THROW(validate(PolygonObstacle(octagon), 0));
}

TEST(WorldDefs, PolygonRejectsNonConvexClockwiseAndTooMany) {
  // Dart: vertex 2 is a reflex corner.
  std::string m = message_of([] { validate(PolygonObstacle({{0, 0}, {2, 0}, {1, 0.5}, {2, 2}, {0, 2}}), 5); });
  EXPECT_TRUE(has(m, "obstacle 5: polygon is not strictly convex and counter-clockwise at vertex 2 (1, 0.5)")) << m;
  m = message_of([] { validate(PolygonObstacle({{0, 0}, {0, 1}, {1, 0}}), 0); });  // clockwise
  EXPECT_TRUE(has(m, "not strictly convex and counter-clockwise")) << m;
  std::vector<Vec2> nine;
  for (int k = 0; k < 9; ++k) nine.push_back(heading(k * 2.0 * std::numbers::pi / 9.0));
  m = message_of([&] { validate(PolygonObstacle(nine), 1); });
  EXPECT_TRUE(has(m, "obstacle 1: polygon needs 3..8 vertices (Box2D b2_maxPolygonVertices), got 9")) << m;
  m = message_of([] { validate(PolygonObstacle({{0, 0}, {1, 0}}), 0); });
  EXPECT_TRUE(has(m, "got 2")) << m;
  // Pentagram: every turn is a left turn, but it winds twice.
  std::vector<Vec2> star;
  for (int k = 0; k < 5; ++k) star.push_back(heading(k * 4.0 * std::numbers::pi / 5.0));
  m = message_of([&] { validate(PolygonObstacle(star), 0); });
  EXPECT_TRUE(has(m, "winds 2")) << m;
  m = message_of([] { validate(PolygonObstacle({{0, 0}, {1, 0}, {2, 0}, {1, 1}}), 0); });  // collinear
  EXPECT_TRUE(has(m, "at vertex 1")) << m;
  m = message_of([] { validate(PolygonObstacle({{0, 0}, {1, 0}, {1.0 + 1e-4, 1e-4}, {0, 1}}), 0); });
  EXPECT_TRUE(has(m, "edge 1 has length")) << m;
  m = message_of([] { validate(PolygonObstacle({{0, 0}, {1, kNaN}, {0, 1}}), 0); });
  EXPECT_TRUE(has(m, "vertex 1 must be finite")) << m;
}

TEST(WorldDefs, WorldAndArenaRejectBadNumbers) {
  WorldDef w = DefaultWorldDef();
  w.velocity_iterations = 0;
  EXPECT_TRUE(has(message_of([&] { validate(w); }), "velocity_iterations must be >= 1, got 0"));
  w = DefaultWorldDef();
  w.restitution = 1.5;
  EXPECT_TRUE(has(message_of([&] { validate(w); }), "restitution must be in [0, 1], got 1.5"));
  w = DefaultWorldDef();
  w.torque_gain = -1.0;
  EXPECT_TRUE(has(message_of([&] { validate(w); }), "torque_gain"));
  w = DefaultWorldDef();
  w.friction = kNaN;
  EXPECT_TRUE(has(message_of([&] { validate(w); }), "friction must be finite"));

  ArenaDef a = DefaultArenaDef();
  a.enabled = true;
  a.xmax = -20.0;
  const std::string m = message_of([&] { validate(a); });
  EXPECT_TRUE(has(m, "x [-10, -20]")) << m;
  a = DefaultArenaDef();
  a.enabled = true;
  a.wall_thickness = 0.0;
  EXPECT_TRUE(has(message_of([&] { validate(a); }), "wall_thickness"));
  a.enabled = false;  // a disabled arena is not checked
  EXPECT_NO_THROW(validate(a));
}

}  // namespace
}  // namespace flockbox
