// boundary_following (replace, leader): escape local minima at obstacles (control/leader_navigation.hpp).
// After stall_time without progress while an obstacle lies across the goal direction, the leader follows the
// sensed boundary and leaves once it is beyond the hit point and the goal direction is free; while it follows,
// obstacle_detour is skipped. Nothing changes without obstacles.
#include <algorithm>

#include "control/leader_navigation.hpp"
#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

void apply(BehaviourContext& x, NominalCommand& c) {
  const OwnMeasurement& s = x.view.self;
  if (!s.is_leader) return;
  // The goal direction of the leader's own law: the Newton offset, or ∇J (eq:SS).
  Vec2 d = s.grad, q;
  if (x.opt.leader_newton && planar_velocity(s, Vec2(-s.grad), q)) d = q;
  const long hits = x.state.nav.hits;
  Vec2 U;
  if (d.norm() > 0.0 &&
      navigate(d / d.norm(), s.grad, x.position, x.obstacles, std::min(x.opt.navigation.follow_speed, x.band.flow_speed),
               x.band.dt, x.opt.navigation, x.state.nav, U)) {
    set_planar(c, s.theta, U, x.opt.lookahead);
    x.following = true;
    ++x.counters.follow_steps;
  }
  x.counters.boundary_hits += x.state.nav.hits - hits;
}

bool enabled(const LivenessOptions& o) { return o.boundary_following; }

}  // namespace

const Behaviour& boundary_following_behaviour() {
  static const Behaviour b{"boundary_following", Combine::kReplace, enabled, apply};
  return b;
}

}  // namespace flockbox
