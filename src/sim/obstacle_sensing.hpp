#pragma once
// Per-agent obstacle sensing for the safety stage (docs/obstacles.md): World::sense_obstacles
// (Box2D AABB query + b2Distance within the sensing range), nearest first. No global obstacle list
// reaches a filter: each agent gets what it senses, as SensedObstacle (safety/obstacle_rows.hpp).
#include <vector>

#include "safety/obstacle_rows.hpp"
#include "world/world.hpp"

namespace flockbox {

class ObstacleSensing {
 public:
  /// Obstacles (and arena walls) with surface distance ≤ range from `agent`, nearest first (ties by
  /// obstacle index). `out` is cleared first.
  void sense(const World& world, int agent, double range, std::vector<SensedObstacle>& out);

 private:
  std::vector<ObstacleProximity> raw_;
};

}  // namespace flockbox
