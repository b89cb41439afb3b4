// pull_routing (control/nominal/pull_routing.cpp): the two-leg way toward a neighbour behind a wall, the kept
// waypoint, and no way when the agent is walled in; with the fake wall sensor of wall_sight.hpp.
#include <gtest/gtest.h>

#include <vector>

#include "control/nominal/behaviour.hpp"
#include "wall_sight.hpp"

namespace flockbox {
namespace {

TEST(PullRouting, GoesRoundTheNearerEndOfAWallAndKeepsItsWaypoint) {
  const WallSight wall(Vec2(1.0, -1.0), Vec2(1.0, 2.0));  // its lower end is the nearer one
  const Vec2 p(0.0, 0.0), target(2.0, 0.0);
  ASSERT_FALSE(wall.clear(p, target));
  RoutingOptions o;
  std::vector<RouteMemo> memo;
  Vec2 dir;
  ASSERT_TRUE(routed_direction(wall, p, target, 7, o, memo, dir));
  ASSERT_EQ(memo.size(), 1u);
  const Vec2 w = memo[0].waypoint;
  EXPECT_EQ(memo[0].id, 7);
  EXPECT_TRUE(wall.clear(p, w));
  EXPECT_TRUE(wall.clear(w, target));
  EXPECT_LT(w.y(), -1.0) << "round the lower end";
  EXPECT_NEAR(dir.norm(), 1.0, 1e-12);
  EXPECT_NEAR(dir.dot((w - p).normalized()), 1.0, 1e-12);
  // A step toward it: the same waypoint, not a fresh search.
  const Vec2 p2 = p + 0.1 * dir;
  ASSERT_TRUE(routed_direction(wall, p2, target, 7, o, memo, dir));
  ASSERT_EQ(memo.size(), 1u);
  EXPECT_EQ(memo[0].waypoint, w);
  forget_route(7, memo);
  EXPECT_TRUE(memo.empty());
}

TEST(PullRouting, LeavesACupThroughItsMouth) {
  // A U: base y = 1 for x in [−1, 1], arms x = ±1 down to y = −0.5; the neighbour is outside, right of the cup.
  const WallSight cup({{Vec2(-1, 1), Vec2(1, 1)}, {Vec2(-1, 1), Vec2(-1, -0.5)}, {Vec2(1, 1), Vec2(1, -0.5)}});
  const Vec2 p(0.7, 0.65), target(2.5, 0.5);  // off the grid's rays through the corners
  std::vector<RouteMemo> memo;
  Vec2 dir;
  ASSERT_TRUE(routed_direction(cup, p, target, 3, RoutingOptions{}, memo, dir));
  EXPECT_LT(dir.y(), 0.0) << "out through the mouth first, away from the neighbour";
  EXPECT_TRUE(cup.clear(p, memo[0].waypoint));
  EXPECT_TRUE(cup.clear(memo[0].waypoint, target));
}

TEST(PullRouting, NoWayWhenWalledInAndTheKeptWaypointIsDropped) {
  const Vec2 p(0.0, 0.0), target(5.0, 0.0);
  std::vector<RouteMemo> memo{{4, Vec2(0.5, 0.5)}};
  const WallSight box({{Vec2(-1, -1), Vec2(1, -1)}, {Vec2(1, -1), Vec2(1, 1)}, {Vec2(1, 1), Vec2(-1, 1)}, {Vec2(-1, 1), Vec2(-1, -1)}});
  Vec2 dir;
  EXPECT_FALSE(routed_direction(box, p, target, 4, RoutingOptions{}, memo, dir));
  EXPECT_TRUE(memo.empty());
}

TEST(PullRouting, PrefersTheShorterOfTwoWays) {
  // Seeded walls of random length across the straight way: the chosen waypoint's way is never longer than
  // the way round the other end of the wall by more than the waypoint grid allows (ways 1 m apart are told apart).
  for (int k = 0; k < 20; ++k) {
    const double lo = -0.3 - 0.1 * k, hi = 2.3 - 0.1 * k;  // the nearer end flips from below to above
    const WallSight wall(Vec2(1.0, lo), Vec2(1.0, hi));
    std::vector<RouteMemo> memo;
    Vec2 dir;
    ASSERT_TRUE(routed_direction(wall, Vec2(0, 0), Vec2(2, 0), 1, RoutingOptions{}, memo, dir)) << k;
    if (-lo < hi - 1.0) EXPECT_LT(memo[0].waypoint.y(), lo) << k;
    if (hi < -lo - 1.0) EXPECT_GT(memo[0].waypoint.y(), hi) << k;
  }
}

}  // namespace
}  // namespace flockbox
