// trail_following (rotate, followers; message, every agent). Followers take the leader's way.
// The leader drops a breadcrumb (its position) every crumb_spacing m it travels and keeps the last
// `capacity`; the trail is relayed hop by hop as a message field (2 doubles per crumb and a sequence number):
// every agent rebroadcasts the freshest trail it has received (the largest newest-crumb number). A follower
// that sensed an obstacle within `range` in the last `hold` s heads for the crumb k that minimises
// ‖p − b_k‖ + (trail length from b_k to the head − lag) among the crumbs it sees (a clear line of sight,
// LineOfSight) and at least `lag` m of trail behind the head: a roadmap rule, so it passes the gaps the
// leader passed and orders itself behind the leader instead of around it. By the triangle inequality the
// cost never rises along the trail, so the choice is the farthest-along visible crumb. The command so far
// (flow, spacing, band_restoring: its pulls point straight at the neighbours, through any wall between) keeps
// its speed, at least gain × cost and at most flow_speed, and is turned toward that crumb; the spacing
// repulsion (pairs closer than d*) is added. Without a trail, a visible crumb or a nearby obstacle the command
// stands. Nothing changes in the open.
#include <algorithm>
#include <cmath>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

// The leader appends its position once it is crumb_spacing from the last crumb (oldest first, capped).
void drop_crumb(const TrailOptions& t, const Vec2& p, Trail& trail) {
  if (trail.count > 0 && (p - trail.crumbs[static_cast<std::size_t>(trail.count - 1)]).norm() < t.crumb_spacing) return;
  if (trail.count == t.capacity) {
    std::copy(trail.crumbs.begin() + 1, trail.crumbs.begin() + trail.count, trail.crumbs.begin());
    --trail.count;
  }
  trail.crumbs[static_cast<std::size_t>(trail.count++)] = p;
  ++trail.newest;
}

// A follower keeps the freshest of its own trail and its neighbours' previous broadcasts.
void relay(const LocalView& view, std::span<const Trail> previous, Trail& trail) {
  for (const NeighborMessage& nb : view.neighbors) {
    const Trail& other = previous[static_cast<std::size_t>(nb.id)];
    if (other.newest > trail.newest) trail = other;
  }
}

// Pairs closer than d*: the spacing term's repulsion only (planar, through ∇²J_i), so followers on one trail
// keep apart.
Vec2 repulsion(const BehaviourContext& x) {
  const LocalView& view = x.view;
  Vec2 rate = Vec2::Zero();
  for (const NeighborMessage& nb : view.neighbors) {
    const Vec2 g = nb.grad - view.self.grad;
    const double mu = g.norm();
    if (mu > 0.0 && mu < x.band.d_star) rate += (nb.is_leader ? x.opt.leader_weight : 1.0) * (mu - x.band.d_star) * (g / mu);
  }
  Vec2 q;
  if (view.neighbors.empty() || !planar_velocity(view.self, Vec2(x.opt.spacing_gain * rate / double(view.neighbors.size())), q))
    return Vec2::Zero();
  return q;
}

// The roadmap rule: the visible crumb at least lag behind the head with the least distance plus trail left;
// false when none is visible.
bool pick_crumb(const BehaviourContext& x, const Trail& trail, Vec2& target, double& cost) {
  const TrailOptions& t = x.opt.trail;
  double left = 0.0;  // trail length from crumb k to the head
  for (int k = trail.count - 1; k >= 0; --k) {
    const Vec2& b = trail.crumbs[static_cast<std::size_t>(k)];
    if (k < trail.count - 1) left += (trail.crumbs[static_cast<std::size_t>(k + 1)] - b).norm();
    if (left < t.lag) continue;
    if (!x.sight->clear(x.position, b)) continue;  // engaged only with a sensor (apply)
    target = b;
    cost = (b - x.position).norm() + (left - t.lag);
    return true;  // the farthest-along eligible visible crumb has the least cost (triangle inequality)
  }
  return false;
}

void apply(BehaviourContext& x, NominalCommand& c) {
  const TrailOptions& t = x.opt.trail;
  Trail& trail = x.state.trail;
  if (x.view.self.is_leader) {
    drop_crumb(t, x.position, trail);
    x.flow.trail = &trail;
    return;
  }
  relay(x.view, x.flow.trails_previous, trail);
  x.flow.trail = &trail;
  // Engaged near an obstacle that hides the head of the trail (the leader's latest crumb).
  const Vec2& head = trail.crumbs[static_cast<std::size_t>(std::max(0, trail.count - 1))];
  const bool near = !x.obstacles.empty() && x.obstacles.front().distance < t.range && trail.count > 0 &&
                    x.sight && !x.sight->clear(x.position, head);
  x.state.trail_hold = near ? t.hold : std::max(0.0, x.state.trail_hold - x.band.dt);
  if (!(x.state.trail_hold > 0.0) || trail.count < 2 || x.view.neighbors.empty()) return;
  Vec2 target;
  double cost = 0.0;
  if (!pick_crumb(x, trail, target, cost)) return;
  const Vec2 to = target - x.position;
  const double dist = to.norm();
  const double theta = x.view.self.theta;
  const double speed = planar_of(theta, c.v, c.omega, x.opt.lookahead).norm();
  Vec2 U = repulsion(x);
  if (dist > 0.0) U += std::min(x.band.flow_speed, std::max(speed, t.gain * cost)) * (to / dist);
  set_planar(c, theta, U, x.opt.lookahead);
  ++x.counters.trail_steps;
}

bool enabled(const LivenessOptions& o) { return o.trail_following; }

}  // namespace

const Behaviour& trail_following_behaviour() {
  static const Behaviour b{"trail_following", Combine::kRotate, enabled, apply};
  return b;
}

}  // namespace flockbox
