// obstacle_detour (rotate, any agent). Within detour_range (m, surface to surface) of a sensed obstacle whose
// planned motion U = v o − ω ℓ o⊥ (the look-ahead point's velocity) points into it (⟨U, n⟩ < 0, n the outward
// normal at the closest point), the inward part shrinks by the share w = smoothstep((detour_range − d) /
// detour_range) and the rest turns along the tangent on the side U already leans to (right when head-on),
// keeping |U|: the agent slides around the obstacle instead of stopping at the filter's obstacle rows. The
// side chosen for an obstacle is kept while the agent passes it (a head-on U would otherwise chatter).
// Skipped while boundary_following runs.
#include <algorithm>
#include <cmath>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

Vec2 detoured(const Vec2& U, std::span<const SensedObstacle> obstacles, const Vec2& p, double range,
              LivenessAgentState& state) {
  Vec2 out = U;
  bool passing = false;
  for (const SensedObstacle& ob : obstacles) {
    if (!(ob.distance < range)) continue;
    const Vec2 away = p - ob.closest_point;
    const double d = away.norm();
    if (!(d > 0.0)) continue;
    const Vec2 n = away / d;
    const double in = out.dot(n);
    if (!(in < 0.0)) continue;
    const Vec2 right(n.y(), -n.x());  // n turned clockwise
    double side = out.dot(right) >= 0.0 ? 1.0 : -1.0;
    if (ob.id == state.detour_id) side = state.detour_side;  // keep the side while passing it
    if (!passing) {
      passing = true;
      state.detour_id = ob.id;
      state.detour_side = side;
    }
    const Vec2 t = side * right;
    const double w = smoothstep01((range - ob.distance) / range);
    const double in_new = (1.0 - w) * in;  // the inward part shrinks by w; the speed is kept
    out = in_new * n + std::sqrt(std::max(0.0, out.squaredNorm() - in_new * in_new)) * t;
  }
  if (!passing) state.detour_id = -1;
  return out;
}

void apply(BehaviourContext& x, NominalCommand& c) {
  if (x.obstacles.empty() || x.following) return;
  const double theta = x.view.self.theta;
  const Vec2 U = planar_of(theta, c.v, c.omega, x.opt.lookahead);
  const Vec2 D = detoured(U, x.obstacles, x.position, x.opt.detour_range, x.state);
  if (D != U) {
    set_planar(c, theta, D, x.opt.lookahead);
    ++x.counters.detour_steps;
  }
}

bool enabled(const LivenessOptions& o) { return o.obstacle_detour; }

}  // namespace

const Behaviour& obstacle_detour_behaviour() {
  static const Behaviour b{"obstacle_detour", Combine::kRotate, enabled, apply};
  return b;
}

}  // namespace flockbox
