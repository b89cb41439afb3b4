#include "sim/obstacle_sensing.hpp"

#include <algorithm>

namespace flockbox {

void ObstacleSensing::sense(const World& world, int agent, double range, std::vector<SensedObstacle>& out) {
  world.sense_obstacles(agent, range, raw_);
  out.clear();
  for (const ObstacleProximity& o : raw_) out.push_back(SensedObstacle{o.obstacle, o.closest_point, o.distance});
  // Nearest first; World returns them sorted by index, so ties keep the index order.
  std::stable_sort(out.begin(), out.end(),
                   [](const SensedObstacle& a, const SensedObstacle& b) { return a.distance < b.distance; });
}

}  // namespace flockbox
