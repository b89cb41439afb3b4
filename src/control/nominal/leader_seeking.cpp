// leader_newton (replace, leader): seek along the Newton offset Δ = −(∇²J_L)⁻¹ ∇J_L (the leader's own
// measurements: exactly the vector to the source in a quadratic field) instead of ∇J_L (eq:SS):
// v = min(k_N ‖Δ‖, flow_speed) ⟨o, Δ⟩/‖Δ‖, ω = k_Nω ⟨o⊥ccw, Δ⟩ / max(‖Δ‖, newton_radius). eq:SS's speed
// k_v ⟨o, ∇J⟩ vanishes with the gradient, so on an anisotropic field it crawls along the weak axis; the
// Newton offset converges at the rate k_N along every axis.
#include <algorithm>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

void apply(BehaviourContext& x, NominalCommand& c) {
  const OwnMeasurement& s = x.view.self;
  Vec2 q;
  if (!planar_velocity(s, Vec2(-s.grad), q)) return;
  const Vec2 o = heading(s.theta);
  // Speed min(k_N ‖Δ‖, flow_speed) times the heading's alignment with Δ: a leader facing away slows and turns.
  const double dist = q.norm();
  c.v = dist > 0.0 ? std::min(x.opt.newton_gain * dist, x.band.flow_speed) * o.dot(q) / dist : 0.0;
  c.omega = x.opt.newton_turn_gain * perp_ccw(o).dot(q) / std::max(q.norm(), x.opt.newton_radius);
}

bool enabled(const LivenessOptions& o) { return o.leader_newton; }

}  // namespace

const Behaviour& leader_seeking_behaviour() {
  static const Behaviour b{"leader_newton", Combine::kReplace, enabled, [](BehaviourContext& x, NominalCommand& c) {
                             if (x.view.self.is_leader) apply(x, c);
                           }};
  return b;
}

}  // namespace flockbox
