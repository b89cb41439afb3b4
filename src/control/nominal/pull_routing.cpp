// routed_pulls' geometry (band_restoring): the way from p to a neighbour the agent cannot see straight.
// Waypoints w lie on `rings` circles up to max_radius at `directions` bearings; the way is through the w with
// both legs p→w and w→target clear and the least |w − p| + |target − w| (a two-leg visibility path: out of a
// cup through its mouth, round a trunk or a wall's end within max_radius). A kept waypoint is reused while
// both legs stay clear and it is farther than `reach`, so the chosen side does not flip between equal ways.
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

bool two_legs_clear(const LineOfSight& sight, const Vec2& p, const Vec2& w, const Vec2& target) {
  return sight.clear(p, w) && sight.clear(w, target);
}

bool search(const LineOfSight& sight, const Vec2& p, const Vec2& target, const RoutingOptions& o, Vec2& best) {
  double best_cost = std::numeric_limits<double>::infinity();
  for (int k = 0; k < o.directions; ++k) {
    const double a = 2.0 * std::numbers::pi * k / o.directions;
    const Vec2 u(std::cos(a), std::sin(a));
    for (int ring = 1; ring <= o.rings; ++ring) {
      const Vec2 w = p + (o.max_radius * ring / o.rings) * u;
      const double cost = (w - p).norm() + (target - w).norm();
      if (!(cost < best_cost)) continue;
      if (!sight.clear(p, w)) break;  // a farther waypoint on this bearing is behind the same obstacle
      if (!sight.clear(w, target)) continue;
      best_cost = cost;
      best = w;
    }
  }
  return std::isfinite(best_cost);
}

}  // namespace

bool routed_direction(const LineOfSight& sight, const Vec2& p, const Vec2& target, int id, const RoutingOptions& o,
                      std::vector<RouteMemo>& memo, Vec2& dir) {
  auto it = std::find_if(memo.begin(), memo.end(), [id](const RouteMemo& m) { return m.id == id; });
  const bool kept = it != memo.end() && (it->waypoint - p).norm() > o.reach && two_legs_clear(sight, p, it->waypoint, target);
  if (!kept) {
    Vec2 w;
    if (!search(sight, p, target, o, w)) {
      if (it != memo.end()) memo.erase(it);
      return false;
    }
    if (it == memo.end()) it = memo.insert(memo.end(), RouteMemo{id, w});
    else it->waypoint = w;
  }
  const Vec2 to = it->waypoint - p;
  if (!(to.norm() > 0.0)) return false;
  dir = to / to.norm();
  return true;
}

void forget_route(int id, std::vector<RouteMemo>& memo) {
  std::erase_if(memo, [id](const RouteMemo& m) { return m.id == id; });
}

}  // namespace flockbox
