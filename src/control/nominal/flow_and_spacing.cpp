// flock_spacing (replace, followers; message, leader). The paper's mean-offset error term is replaced by a
// shared flow plus a pairwise spacing term in gradient space, desired ∇J-velocity
//   ġ_i = f_i + k_s (1/N_i) Σ_j w_j (μ_ij − d*) x_ij/μ_ij,
// mapped to (v, ω) through the look-ahead point. The flow f is one added message (2 doubles per agent and
// step): the leader broadcasts f_L = ∇²J_L o_L v_L,nom (its velocity in ∇J-space, speed capped at
// flow_speed), each follower broadcasts f_i = Σ_k w_k f_k / Σ_k w_k over its neighbours' previous broadcasts
// (w = leader_weight for the leader, else 1): a consensus with the leader as a stubborn agent. A common
// ∇J-velocity keeps every x_ij = ∇J_j − ∇J_i fixed in any field. Spacing: a pair wants μ = d*, so a dense
// flock relaxes to a lattice instead of pushing into the lower band (the paper's law has no equilibrium
// there, Lemma lemma:equil). The pull (μ > d*) acts on initial edges and on parents (a smaller hop count);
// pulls are one-way, so they never press a crowd together. The source ∇J = 0 counts as the leader's final
// place: a follower with ‖∇J_i‖ < d* is pushed to d* from it. With `squeeze` (safety.squeeze), a follower
// that senses an obstacle within range uses d_r + δ + fraction (d* − d_r − δ) for d*: at a passage the flock
// packs toward the lower band (the filter still keeps d_r) so that it may pass as a column.
#include <algorithm>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

// The weighted mean of the flows the neighbours' messages carry (neighbours heard from: age < kNever).
Vec2 received_flow(const LocalView& view, const LivenessOptions& opt) {
  Vec2 f = Vec2::Zero();
  double wsum = 0.0;
  for (const NeighborMessage& nb : view.neighbors) {
    if (nb.age == NeighborMessage::kNever) continue;
    const double w = nb.is_leader ? opt.leader_weight : 1.0;
    f += w * nb.flow;
    wsum += w;
  }
  return wsum > 0.0 ? Vec2(f / wsum) : Vec2::Zero();
}

Vec2 spacing_rate(const BehaviourContext& x) {
  const LocalView& view = x.view;
  double d_star = x.band.d_star;
  // squeeze: near an obstacle the pair target shrinks toward the lower band, so the flock passes as a column.
  if (x.opt.squeeze && !x.obstacles.empty() && x.obstacles.front().distance < x.opt.squeezing.range) {
    const double lo = x.band.d_r + x.band.delta;
    d_star = lo + x.opt.squeezing.fraction * (d_star - lo);
  }
  Vec2 spacing = Vec2::Zero();
  for (const NeighborMessage& nb : view.neighbors) {
    const double w = nb.is_leader ? x.opt.leader_weight : 1.0;
    const Vec2 g = nb.grad - view.self.grad;
    const double mu = g.norm();
    const bool parent = nb.hops < x.flow.hops;
    if (mu > 0.0 && (mu < d_star || parent || pulls(x.opt, x.state, nb.id))) spacing += w * (mu - d_star) * (g / mu);
  }
  const double gn = view.self.grad.norm();
  if (gn > 0.0 && gn < d_star) spacing += x.opt.leader_weight * (d_star - gn) * (view.self.grad / gn);
  return x.opt.spacing_gain * spacing / static_cast<double>(view.neighbors.size());
}

void apply(BehaviourContext& x, NominalCommand& c) {
  const OwnMeasurement& s = x.view.self;
  if (s.is_leader) {
    const double v = std::clamp(c.v, -x.band.flow_speed, x.band.flow_speed);
    x.flow.broadcast = s.hess * heading(s.theta) * v;
    return;
  }
  if (x.view.neighbors.empty()) return;
  x.flow.broadcast = received_flow(x.view, x.opt);
  Vec2 q;
  if (planar_velocity(s, x.flow.broadcast + spacing_rate(x), q)) {
    set_planar(c, s.theta, q, x.opt.lookahead);
    ++x.counters.spacing_steps;
  }
}

bool enabled(const LivenessOptions& o) { return o.flock_spacing; }

}  // namespace

const Behaviour& flow_and_spacing_behaviour() {
  static const Behaviour b{"flock_spacing", Combine::kReplace, enabled, apply};
  return b;
}

}  // namespace flockbox
