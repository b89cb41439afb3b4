#include "world/bare_box2d_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "core/random.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

std::vector<AgentBodyDef> crowd(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<AgentBodyDef> agents;
  for (int i = 0; i < n; ++i) {
    AgentBodyDef a = DefaultAgentBodyDef();
    a.position = {rng.uniform(-4, 4), rng.uniform(-4, 4)};
    a.theta = rng.uniform(-3.14, 3.14);
    a.radius = rng.uniform(0.05, 0.15);
    a.v0 = rng.uniform(0.2, 1.0);
    agents.push_back(a);
  }
  return agents;
}

ArenaDef box_arena() {
  ArenaDef arena = DefaultArenaDef();
  arena.enabled = true;
  arena.xmin = arena.ymin = -5;
  arena.xmax = arena.ymax = 5;
  return arena;
}

TEST(BareBox2dScene, StraightLineAtInitialSpeed) {
  AgentBodyDef a = DefaultAgentBodyDef();
  a.position = {1.0, -1.0};
  a.theta = 2.0;
  a.v0 = 0.6;
  BareBox2dScene s(DefaultWorldDef(), std::vector<AgentBodyDef>{a}, {}, DefaultArenaDef());
  ASSERT_EQ(s.agent_count(), 1);
  for (int k = 0; k < 100; ++k) s.step(0.01);
  EXPECT_LT((s.agent_position(0) - (a.position + 0.6 * 1.0 * heading(2.0))).norm(), 1e-4);
  EXPECT_NEAR(s.agent_theta(0), 2.0, 1e-6);
  EXPECT_THROW(s.agent_position(1), std::out_of_range);
  EXPECT_THROW(s.step(-0.01), std::invalid_argument);
}

// Same bodies as World: velocity-mode World with v0 commanded every step is bit-identical,
// collisions with obstacles, walls and each other included.
TEST(BareBox2dScene, MatchesWorldBitForBit) {
  const std::vector<AgentBodyDef> agents = crowd(60, 11);
  const std::vector<ObstacleDef> obstacles{CircleObstacle({0, 0}, 0.6), BoxObstacle({2.5, 2.5}, {0.5, 0.3}, 0.4),
                                           PolygonObstacle({{-3, -3}, {-2, -3.2}, {-2.2, -2}})};
  BareBox2dScene bare(DefaultWorldDef(), agents, obstacles, box_arena());
  World world(DefaultWorldDef(), agents, obstacles, box_arena());
  for (int k = 0; k < 300; ++k) {
    for (int i = 0; i < world.agent_count(); ++i)
      world.command_velocity(i, agents[static_cast<std::size_t>(i)].v0, 0.0);
    world.step(0.01);
    bare.step(0.01);
  }
  ASSERT_GT(world.contacts().agent_agent_begins + world.contacts().agent_obstacle_begins, 0);
  for (int i = 0; i < world.agent_count(); ++i) {
    EXPECT_EQ(bare.agent_position(i).x(), world.agent(i).position.x()) << "agent " << i;
    EXPECT_EQ(bare.agent_position(i).y(), world.agent(i).position.y()) << "agent " << i;
  }
}

TEST(BareBox2dScene, ValidatesLikeWorld) {
  AgentBodyDef a = DefaultAgentBodyDef();
  a.radius = -1.0;
  EXPECT_THROW(BareBox2dScene(DefaultWorldDef(), std::vector<AgentBodyDef>{a}, {}, DefaultArenaDef()),
               std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
