// leader_pacing (cap, leader). The leader caps its nominal speed so that each kept edge's gradient distance
// grows at most at k_p (μ_pace − μ) (μ_pace = r − δ − pace_margin (r − d_r)), using the neighbour's broadcast
// (∇²J_j, θ_j, v_j) for its own ∇J-velocity: it waits for the followers.
#include <algorithm>
#include <cmath>
#include <limits>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

double leader_pace_cap(const BehaviourContext& x, double v) {
  const LocalView& view = x.view;
  const Vec2 u = v < 0.0 ? Vec2(-heading(view.self.theta)) : heading(view.self.theta);
  const Vec2 gl = view.self.hess * u;  // ∇J_L-velocity per unit speed
  const double mu_pace = x.band.r - x.band.delta - x.opt.pace_margin * (x.band.r - x.band.d_r);
  double cap = std::numeric_limits<double>::infinity();
  for (const NeighborMessage& nb : view.neighbors) {
    if (!pulls(x.opt, x.state, nb.id)) continue;  // an edge the filter does not keep may break
    const Vec2 g = nb.grad - view.self.grad;
    const double mu = g.norm();
    if (!(mu > 0.0)) continue;
    const Vec2 gh = g / mu;
    const double stretch = -gh.dot(gl);  // dμ/dt per unit leader speed
    if (!(stretch > 0.0)) continue;
    const double other = gh.dot(nb.hess * heading(nb.theta) * nb.v);  // dμ/dt from the neighbour's motion
    cap = std::min(cap, std::max(0.0, (x.opt.pace_gain * (mu_pace - mu) - other) / stretch));
  }
  return cap;
}

void apply(BehaviourContext& x, NominalCommand& c) {
  if (!x.view.self.is_leader || c.v == 0.0) return;
  const double cap = leader_pace_cap(x, c.v);
  if (std::abs(c.v) > cap) {
    c.v = std::copysign(cap, c.v);
    ++x.counters.paced_steps;
  }
}

bool enabled(const LivenessOptions& o) { return o.leader_pacing; }

}  // namespace

const Behaviour& leader_pacing_behaviour() {
  static const Behaviour b{"leader_pacing", Combine::kCap, enabled, apply};
  return b;
}

}  // namespace flockbox
