// right_of_way (add, followers). A follower that is the leader's neighbour and inside its corridor (ahead of
// it along o_L, 0 < ⟨p_i − p_L, o_L⟩ < corridor_length, |lateral| < corridor_width) adds the planar velocity
// corridor_gain (corridor_width − |lateral|) toward its nearer side: it makes way for the leader.
#include <cmath>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

Vec2 corridor_clearing(const LocalView& view, const CorridorOptions& k) {
  for (const NeighborMessage& nb : view.neighbors) {
    if (!nb.is_leader) continue;
    const Vec2 o = heading(nb.theta), side = perp_ccw(o);
    const Vec2 s = -nb.rel_pos;  // p_i − p_L
    const double along = s.dot(o), lat = s.dot(side);
    if (!(along > 0.0 && along < k.length && std::abs(lat) < k.width)) return Vec2::Zero();
    return k.gain * (k.width - std::abs(lat)) * (lat >= 0.0 ? side : Vec2(-side));
  }
  return Vec2::Zero();
}

void apply(BehaviourContext& x, NominalCommand& c) {
  if (x.view.self.is_leader) return;
  const Vec2 clear = corridor_clearing(x.view, x.opt.corridor);
  if (clear.squaredNorm() > 0.0) {
    add_planar(c, x.view.self.theta, clear, x.opt.lookahead);
    ++x.counters.yield_steps;
  }
}

bool enabled(const LivenessOptions& o) { return o.right_of_way; }

}  // namespace

const Behaviour& right_of_way_behaviour() {
  static const Behaviour b{"right_of_way", Combine::kAdd, enabled, apply};
  return b;
}

}  // namespace flockbox
