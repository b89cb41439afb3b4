// band_restoring (add). Edge near the upper band, follower i: desired ∇J-velocity k_r w_up(μ) π_j x_ij
// (x_ij = ∇J_j − ∇J_i, π_j = leader_priority for the leader's edge, else 1); edge near the lower band:
// k_r w_lo(μ) (r − d_r) (−x_ij/μ). The sum is mapped to (v, ω) through the look-ahead point and added.
// w_up, w_lo are smoothsteps that are 0 outside the outer `zone` fraction of the band (upper end) and beyond
// zone_lower·d_r from d_r + δ (lower end), so in the interior the paper's law (ė = −K_f e) is untouched.
// routed_pulls: an upper-band pull toward a neighbour behind an obstacle (no clear line of sight) keeps its
// planar speed ‖(∇²J_i)⁻¹ term‖ but goes along the two-leg way of pull_routing.cpp instead of into the obstacle.
#include <algorithm>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

// The upper-band pull toward nb as a planar velocity along the way around the obstacle between, or false
// when the straight way is clear (or no way is found): then the pull stays in the ∇J-rate sum.
bool routed_pull(BehaviourContext& x, const NeighborMessage& nb, const Vec2& term, Vec2& q) {
  if (!x.opt.routed_pulls || !x.sight) return false;
  const Vec2 target = x.position + nb.rel_pos;
  Vec2 dir, straight;
  if (x.sight->clear(x.position, target)) {
    forget_route(nb.id, x.state.routes);
    return false;
  }
  if (!planar_velocity(x.view.self, term, straight) ||
      !routed_direction(*x.sight, x.position, target, nb.id, x.opt.routing, x.state.routes, dir))
    return false;
  q = straight.norm() * dir;
  ++x.counters.routed_pulls;
  return true;
}

// The ∇J-rate sum of the terms, and (routed) the planar velocity of the pulls sent around obstacles.
Vec2 band_restoring_rate(BehaviourContext& x, Vec2& routed) {
  const LivenessOptions& opt = x.opt;
  const LivenessBand& band = x.band;
  const double W = band.r - band.d_r;
  const double width = opt.zone * W;
  const double width_lo = std::min(opt.zone_lower * band.d_r, 0.5 * W);
  const double up_on = band.r - band.delta - width;
  const double lo_on = band.d_r + band.delta + width_lo;
  const bool follower = !x.view.self.is_leader;
  Vec2 rate = Vec2::Zero();
  for (const NeighborMessage& nb : x.view.neighbors) {
    const Vec2 g = nb.grad - x.view.self.grad;
    const double mu = g.norm();
    if (follower && pulls(opt, x.state, nb.id)) {
      const double pri = nb.is_leader ? opt.leader_priority : 1.0;
      const double w = smoothstep01((mu - up_on) / width);
      Vec2 q;
      if (w > 0.0 && routed_pull(x, nb, Vec2(opt.restore_gain * w * pri * g), q)) routed += q;
      else rate += opt.restore_gain * w * pri * g;
    }
    // With flock_spacing the followers make way for the leader, so the leader is not pushed off its course.
    if (mu > 0.0 && (follower || !opt.flock_spacing))
      rate -= opt.restore_gain * smoothstep01((lo_on - mu) / width_lo) * W * (g / mu);
  }
  return rate;
}

void apply(BehaviourContext& x, NominalCommand& c) {
  if (x.view.neighbors.empty()) return;
  Vec2 routed = Vec2::Zero();
  const Vec2 rate = band_restoring_rate(x, routed);
  Vec2 q = Vec2::Zero();
  const bool straight = rate.squaredNorm() > 0.0 && planar_velocity(x.view.self, rate, q);
  if (straight || routed.squaredNorm() > 0.0) {
    add_planar(c, x.view.self.theta, Vec2(q + routed), x.opt.lookahead);
    ++x.counters.restore_steps;
  }
}

bool enabled(const LivenessOptions& o) { return o.band_restoring; }

}  // namespace

const Behaviour& band_restoring_behaviour() {
  static const Behaviour b{"band_restoring", Combine::kAdd, enabled, apply};
  return b;
}

}  // namespace flockbox
