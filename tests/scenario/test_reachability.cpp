// One agent-sized disc from start to goal on the rasterised obstacles (scenario/reachability.hpp): open
// ground, a closed ring of discs around the goal (unreachable), the same ring with one gap wider or
// narrower than the disc, and the arena's walls. Seeded rings.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/random.hpp"
#include "scenario/reachability.hpp"

namespace flockbox {
namespace {

// Discs of radius rho on a circle of radius R around the origin, the surface gap between neighbours `gap`,
// except one pair whose gap is `door`.
std::vector<ObstacleDef> ring(double R, double rho, double gap, double door, double phase) {
  std::vector<ObstacleDef> out;
  const double step = 2.0 * std::asin(std::min(1.0, (2.0 * rho + gap) / (2.0 * R)));
  const double door_step = 2.0 * std::asin(std::min(1.0, (2.0 * rho + door) / (2.0 * R)));
  // The disc at `phase`, then N evenly spaced at most `step` apart from phase + door_step round to phase.
  const int N = static_cast<int>(std::ceil((2.0 * std::numbers::pi - door_step) / step));
  const double spacing = (2.0 * std::numbers::pi - door_step) / N;
  out.push_back(CircleObstacle(Vec2(R * std::cos(phase), R * std::sin(phase)), rho));
  for (int k = 0; k < N; ++k) {
    const double a = phase + door_step + k * spacing;
    out.push_back(CircleObstacle(Vec2(R * std::cos(a), R * std::sin(a)), rho));
  }
  return out;
}

TEST(Reachability, OpenGroundIsReachable) {
  const Reachability r = disc_reachable({}, ArenaDef{}, 0.1, Vec2(5.0, 3.0), Vec2::Zero(), 0.1);
  EXPECT_TRUE(r.decided);
  EXPECT_TRUE(r.reachable);
}

TEST(Reachability, AClosedRingIsUnreachableAndADoorOpensIt) {
  Rng rng(7);
  for (int k = 0; k < 10; ++k) {
    const double R = rng.uniform(1.5, 3.0), rho = rng.uniform(0.2, 0.4), phase = rng.uniform(0.0, 6.0);
    const Vec2 start(R + 3.0, rng.uniform(-1.0, 1.0));
    // Gaps of 0.15 m: a disc of radius 0.1 (0.2 m wide) cannot pass between two trunks.
    const auto closed = ring(R, rho, 0.15, 0.15, phase);
    const Reachability c = disc_reachable(closed, ArenaDef{}, 0.1, start, Vec2::Zero(), 0.1);
    ASSERT_TRUE(c.decided);
    EXPECT_FALSE(c.reachable) << "ring " << k;
    const auto open = ring(R, rho, 0.15, 0.3, phase);  // one gap 0.3 m: the 0.2 m disc fits
    const Reachability o = disc_reachable(open, ArenaDef{}, 0.1, start, Vec2::Zero(), 0.1);
    EXPECT_TRUE(o.reachable) << "ring " << k;
  }
}

TEST(Reachability, ArenaWallsBoundTheSearch) {
  ArenaDef arena;
  arena.enabled = true;
  arena.xmin = -2.0;
  arena.xmax = 6.0;
  arena.ymin = -2.0;
  arena.ymax = 2.0;
  // A wall across the arena from y = −2 to 2: closed; shortened by 0.3 m at the top: open.
  const std::vector<ObstacleDef> full{BoxObstacle(Vec2(2.0, 0.0), Vec2(0.1, 2.0))};
  const std::vector<ObstacleDef> part{BoxObstacle(Vec2(2.0, -0.15), Vec2(0.1, 1.85))};
  EXPECT_FALSE(disc_reachable(full, arena, 0.1, Vec2(5.0, 0.0), Vec2::Zero(), 0.1).reachable);
  EXPECT_TRUE(disc_reachable(part, arena, 0.1, Vec2(5.0, 0.0), Vec2::Zero(), 0.1).reachable);
}

TEST(Reachability, TooLargeAGridIsNotDecided) {
  ReachabilityDef def;
  def.max_cells = 100;
  const Reachability r = disc_reachable({}, ArenaDef{}, 0.1, Vec2(5.0, 3.0), Vec2::Zero(), 0.1, def);
  EXPECT_FALSE(r.decided);
}

}  // namespace
}  // namespace flockbox
