#pragma once
// trail_following's sensor (control/liveness_nominal.hpp LineOfSight) over the Box2D world: a way is clear
// when three rays, along the centre line and both flanks at half_width, meet no obstacle or wall. A ray
// alone would see through gaps narrower than the agent.
#include "control/liveness_nominal.hpp"
#include "world/world.hpp"

namespace flockbox {

class WorldLineOfSight final : public LineOfSight {
 public:
  /// half_width: m, the agent radius plus the kept obstacle margin.
  WorldLineOfSight(const World& world, double half_width) : world_(world), half_width_(half_width) {}
  bool clear(const Vec2& from, const Vec2& to) const override {
    const Vec2 d = to - from;
    const double len = d.norm();
    if (!(len > 0.0)) return true;
    const Vec2 side = perp_ccw(d / len) * half_width_;
    return world_.line_of_sight(from, to) && world_.line_of_sight(from + side, to + side) &&
           world_.line_of_sight(from - side, to - side);
  }

 private:
  const World& world_;
  double half_width_;
};

}  // namespace flockbox
