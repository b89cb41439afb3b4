#include "control/liveness_nominal.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace flockbox {

LivenessOptions DefaultLivenessOptionsDef() { return LivenessOptions{}; }

void validate(const LivenessOptions& o) {
  std::ostringstream os;
  auto need = [&](bool ok, const char* name, double value, const char* rule) {
    if (!ok) os << name << "=" << value << " " << rule << "; ";
  };
  need(o.zone > 0.0 && o.zone < 0.5, "zone", o.zone, "must be in (0, 0.5)");
  need(o.zone_lower > 0.0 && o.zone_lower <= 1.0, "zone_lower", o.zone_lower, "must be in (0, 1]");
  need(o.restore_gain >= 0.0 && std::isfinite(o.restore_gain), "restore_gain", o.restore_gain, "must be >= 0");
  need(o.leader_priority >= 1.0 && std::isfinite(o.leader_priority), "leader_priority", o.leader_priority, "must be >= 1");
  need(o.lookahead > 0.0 && std::isfinite(o.lookahead), "lookahead", o.lookahead, "must be > 0");
  need(o.pace_gain > 0.0 && std::isfinite(o.pace_gain), "pace_gain", o.pace_gain, "must be > 0");
  need(o.pace_margin >= 0.0 && o.pace_margin < 0.5, "pace_margin", o.pace_margin, "must be in [0, 0.5)");
  need(o.want_speed > o.stuck_speed, "want_speed", o.want_speed, "must be > stuck_speed");
  need(o.stuck_speed > 0.0, "stuck_speed", o.stuck_speed, "must be > 0");
  need(o.detect_time > 0.0, "detect_time", o.detect_time, "must be > 0");
  need(o.escape_time > 0.0, "escape_time", o.escape_time, "must be > 0");
  need(o.escape_turn >= 0.0 && std::isfinite(o.escape_turn), "escape_turn", o.escape_turn, "must be >= 0");
  need(o.spacing_gain >= 0.0 && std::isfinite(o.spacing_gain), "spacing_gain", o.spacing_gain, "must be >= 0");
  need(o.leader_weight >= 1.0 && std::isfinite(o.leader_weight), "leader_weight", o.leader_weight, "must be >= 1");
  need(o.newton_gain > 0.0 && std::isfinite(o.newton_gain), "newton_gain", o.newton_gain, "must be > 0");
  need(o.newton_turn_gain >= 0.0 && std::isfinite(o.newton_turn_gain), "newton_turn_gain", o.newton_turn_gain, "must be >= 0");
  need(o.newton_radius > 0.0 && std::isfinite(o.newton_radius), "newton_radius", o.newton_radius, "must be > 0");
  need(o.detour_range > 0.0 && std::isfinite(o.detour_range), "detour_range", o.detour_range, "must be > 0");
  need(o.resolve_time > 0.0, "resolve_time", o.resolve_time, "must be > 0");
  need(o.corridor.length > 0.0 && std::isfinite(o.corridor.length), "corridor_length", o.corridor.length, "must be > 0");
  need(o.corridor.width > 0.0 && std::isfinite(o.corridor.width), "corridor_width", o.corridor.width, "must be > 0");
  need(o.corridor.gain >= 0.0 && std::isfinite(o.corridor.gain), "corridor_gain", o.corridor.gain, "must be >= 0");
  if (!os.str().empty()) throw std::invalid_argument("liveness: " + os.str());
  validate(o.navigation);
}

double smoothstep01(double s) {
  if (!(s > 0.0)) return 0.0;
  if (s >= 1.0) return 1.0;
  return s * s * (3.0 - 2.0 * s);
}

namespace {

// Whether the upper-band pulls act on this edge (initial_edges_only: the edges of the first call).
bool pulls(const LivenessOptions& opt, const LivenessAgentState& state, int id) {
  return !opt.initial_edges_only || std::binary_search(state.initial.begin(), state.initial.end(), id);
}

// Desired ∇J-velocity of agent i from its edges near the band ends (zero in the band's interior).
Vec2 band_restoring_rate(const LocalView& view, const LivenessOptions& opt, const LivenessBand& band,
                         const LivenessAgentState& state) {
  const double W = band.r - band.d_r;
  const double width = opt.zone * W;
  const double width_lo = std::min(opt.zone_lower * band.d_r, 0.5 * W);
  const double up_on = band.r - band.delta - width;
  const double lo_on = band.d_r + band.delta + width_lo;
  const bool follower = !view.self.is_leader;
  Vec2 rate = Vec2::Zero();
  for (const NeighborMessage& nb : view.neighbors) {
    const Vec2 x = nb.grad - view.self.grad;
    const double mu = x.norm();
    if (follower && pulls(opt, state, nb.id)) {
      const double pri = nb.is_leader ? opt.leader_priority : 1.0;
      rate += opt.restore_gain * smoothstep01((mu - up_on) / width) * pri * x;
    }
    // With flock_spacing the followers make way for the leader, so the leader is not pushed off its course.
    if (mu > 0.0 && (follower || !opt.flock_spacing)) rate -= opt.restore_gain * smoothstep01((lo_on - mu) / width_lo) * W * (x / mu);
  }
  return rate;
}

// flock_spacing: the follower's received flow f_i and its spacing term (header comment).
Vec2 received_flow(const LocalView& view, const LivenessOptions& opt, std::span<const Vec2> previous) {
  Vec2 f = Vec2::Zero();
  double wsum = 0.0;
  for (const NeighborMessage& nb : view.neighbors) {
    const double w = nb.is_leader ? opt.leader_weight : 1.0;
    f += w * previous[static_cast<std::size_t>(nb.id)];
    wsum += w;
  }
  return wsum > 0.0 ? Vec2(f / wsum) : Vec2::Zero();
}

Vec2 spacing_rate(const LocalView& view, const LivenessOptions& opt, const LivenessBand& band,
                  const LivenessAgentState& state, const FlowMessages& flow) {
  Vec2 spacing = Vec2::Zero();
  for (const NeighborMessage& nb : view.neighbors) {
    const double w = nb.is_leader ? opt.leader_weight : 1.0;
    const Vec2 x = nb.grad - view.self.grad;
    const double mu = x.norm();
    const bool parent = !flow.hops_previous.empty() && flow.hops_previous[static_cast<std::size_t>(nb.id)] < flow.hops;
    if (mu > 0.0 && (mu < band.d_star || parent || pulls(opt, state, nb.id))) spacing += w * (mu - band.d_star) * (x / mu);
  }
  // The source (∇J = 0) is the leader's goal: a follower keeps d* from it as from the leader there.
  const double g = view.self.grad.norm();
  if (g > 0.0 && g < band.d_star) spacing += opt.leader_weight * (band.d_star - g) * (view.self.grad / g);
  return opt.spacing_gain * spacing / static_cast<double>(view.neighbors.size());
}

// Planar velocity q with ∇²J_i q = rate, or nothing when the Hessian is singular.
bool planar_velocity(const OwnMeasurement& s, const Vec2& rate, Vec2& q) {
  const double det = s.hess.determinant();
  if (!(std::abs(det) > 1e-14 * s.hess.squaredNorm())) return false;
  q = s.hess.inverse() * rate;
  return q.allFinite();
}

// The look-ahead point (lookahead ahead of the centre) moving at planar velocity q ↔ the unicycle command:
// v = ⟨o, q⟩, ω = −⟨o⊥, q⟩/ℓ, and back q = v o − ω ℓ o⊥.
struct Unicycle {
  double v, omega;
};
Unicycle unicycle_of(double theta, const Vec2& q, double lookahead) {
  return {heading(theta).dot(q), -heading_perp_cw(theta).dot(q) / lookahead};
}
Vec2 planar_of(double theta, double v, double omega, double lookahead) {
  return v * heading(theta) - omega * lookahead * heading_perp_cw(theta);
}

// obstacle_detour: the planned planar velocity U with its inward parts turned along the obstacles' tangents.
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

// right_of_way: planar velocity out of the leader's corridor (zero outside it, or without the leader in view).
Vec2 corridor_clearing(const LocalView& view, const LivenessOptions& opt) {
  for (const NeighborMessage& nb : view.neighbors) {
    if (!nb.is_leader) continue;
    const Vec2 o = heading(nb.theta), side = perp_ccw(o);
    const Vec2 s = -nb.rel_pos;  // p_i − p_L
    const double along = s.dot(o), lat = s.dot(side);
    if (!(along > 0.0 && along < opt.corridor.length && std::abs(lat) < opt.corridor.width)) return Vec2::Zero();
    return opt.corridor.gain * (opt.corridor.width - std::abs(lat)) * (lat >= 0.0 ? side : Vec2(-side));
  }
  return Vec2::Zero();
}

// The leader's speed cap: every edge's μ grows at most at k_p (μ_pace − μ) (neighbour's motion included).
double leader_pace_cap(const LocalView& view, double v, const LivenessOptions& opt, const LivenessBand& band,
                       const LivenessAgentState& state) {
  const Vec2 u = v < 0.0 ? Vec2(-heading(view.self.theta)) : heading(view.self.theta);
  const Vec2 gl = view.self.hess * u;  // ∇J_L-velocity per unit speed
  const double mu_pace = band.r - band.delta - opt.pace_margin * (band.r - band.d_r);
  double cap = std::numeric_limits<double>::infinity();
  for (const NeighborMessage& nb : view.neighbors) {
    if (!pulls(opt, state, nb.id)) continue;  // an edge the filter does not keep may break
    const Vec2 x = nb.grad - view.self.grad;
    const double mu = x.norm();
    if (!(mu > 0.0)) continue;
    const Vec2 xh = x / mu;
    const double stretch = -xh.dot(gl);  // dμ/dt per unit leader speed
    if (!(stretch > 0.0)) continue;
    const double other = xh.dot(nb.hess * heading(nb.theta) * nb.v);  // dμ/dt from the neighbour's motion
    cap = std::min(cap, std::max(0.0, (opt.pace_gain * (mu_pace - mu) - other) / stretch));
  }
  return cap;
}

}  // namespace

NominalCommand liveness_nominal(const LocalView& view, const NominalCommand& base, const LivenessOptions& opt,
                                const LivenessBand& band, LivenessAgentState& state, LivenessCounters& counters,
                                FlowMessages& flow, std::span<const SensedObstacle> obstacles, const Vec2& position) {
  NominalCommand c = base;
  flow.broadcast = Vec2::Zero();
  if (!state.seen) {  // the first call is the initial graph, whatever the law returned
    state.seen = true;
    for (const NeighborMessage& nb : view.neighbors) state.initial.push_back(nb.id);
    std::sort(state.initial.begin(), state.initial.end());
  }
  if (base.invalid_input) return c;
  const OwnMeasurement& s = view.self;
  Vec2 q;  // Δ∇J_i = ∇²J_i Δp_i
  if (opt.leader_newton && s.is_leader && planar_velocity(s, Vec2(-s.grad), q)) {  // q = Δ = −(∇²J)⁻¹∇J
    const Vec2 o = heading(s.theta);
    // Speed min(k_N ‖Δ‖, flow_speed) times the heading's alignment with Δ: a leader facing away slows and turns.
    const double dist = q.norm();
    c.v = dist > 0.0 ? std::min(opt.newton_gain * dist, band.flow_speed) * o.dot(q) / dist : 0.0;
    c.omega = opt.newton_turn_gain * perp_ccw(o).dot(q) / std::max(q.norm(), opt.newton_radius);
  }
  bool following = false;
  if (opt.boundary_following && s.is_leader) {
    // The goal direction of the leader's own law: the Newton offset, or ∇J (eq:SS).
    Vec2 d = s.grad;
    if (opt.leader_newton && planar_velocity(s, Vec2(-s.grad), q)) d = q;
    const long hits = state.nav.hits;
    Vec2 U;
    if (d.norm() > 0.0 &&
        navigate(d / d.norm(), s.grad, position, obstacles, std::min(opt.navigation.follow_speed, band.flow_speed),
                 band.dt, opt.navigation, state.nav, U)) {
      const Unicycle u = unicycle_of(s.theta, U, opt.lookahead);
      c.v = u.v;
      c.omega = u.omega;
      following = true;
      ++counters.follow_steps;
    }
    counters.boundary_hits += state.nav.hits - hits;
  }
  if (s.is_leader) {
    flow.hops = 0;
  } else if (!flow.hops_previous.empty()) {
    for (const NeighborMessage& nb : view.neighbors)
      flow.hops = std::min(flow.hops, flow.hops_previous[static_cast<std::size_t>(nb.id)] + 1);
    flow.hops = std::min(flow.hops, FlowMessages::kNoHops);
  }
  if (opt.flock_spacing && s.is_leader) {
    const double v = std::clamp(c.v, -band.flow_speed, band.flow_speed);
    flow.broadcast = s.hess * heading(s.theta) * v;
  }
  if (opt.flock_spacing && !s.is_leader && !view.neighbors.empty()) {
    flow.broadcast = received_flow(view, opt, flow.previous);
    if (planar_velocity(s, flow.broadcast + spacing_rate(view, opt, band, state, flow), q)) {
      const Unicycle u = unicycle_of(s.theta, q, opt.lookahead);
      c.v = u.v;
      c.omega = u.omega;
      ++counters.spacing_steps;
    }
  }
  if (opt.band_restoring && !view.neighbors.empty()) {
    const Vec2 rate = band_restoring_rate(view, opt, band, state);
    if (rate.squaredNorm() > 0.0 && planar_velocity(s, rate, q)) {
      const Unicycle u = unicycle_of(s.theta, q, opt.lookahead);
      c.v += u.v;
      c.omega += u.omega;
      ++counters.restore_steps;
    }
  }
  if (opt.right_of_way && !s.is_leader) {
    const Vec2 clear = corridor_clearing(view, opt);
    if (clear.squaredNorm() > 0.0) {
      const Unicycle u = unicycle_of(s.theta, clear, opt.lookahead);
      c.v += u.v;
      c.omega += u.omega;
      ++counters.yield_steps;
    }
  }
  if (opt.leader_pacing && s.is_leader && c.v != 0.0) {
    const double cap = leader_pace_cap(view, c.v, opt, band, state);
    if (std::abs(c.v) > cap) {
      c.v = std::copysign(cap, c.v);
      ++counters.paced_steps;
    }
  }
  if (opt.obstacle_detour && !obstacles.empty() && !following) {
    const Vec2 U = planar_of(s.theta, c.v, c.omega, opt.lookahead);
    const Vec2 D = detoured(U, obstacles, position, opt.detour_range, state);
    if (D != U) {
      const Unicycle u = unicycle_of(s.theta, D, opt.lookahead);
      c.v = u.v;
      c.omega = u.omega;
      ++counters.detour_steps;
    }
  }
  if (opt.deadlock_escape) {
    const bool want = std::abs(c.v) >= opt.want_speed;
    const bool stuck = std::abs(s.v) <= opt.stuck_speed;
    if (state.pending) {
      state.moving = stuck ? 0.0 : state.moving + band.dt;
      if (state.moving >= opt.resolve_time || !want) {
        state.pending = false;
        ++counters.deadlocks_resolved;
      }
    }
    state.blocked = (want && stuck && state.escape <= 0.0) ? state.blocked + band.dt : 0.0;
    if (state.blocked >= opt.detect_time) {
      ++counters.deadlocks_detected;
      state.pending = true;
      state.moving = 0.0;
      state.blocked = 0.0;
      state.escape = opt.escape_time;
    }
    if (state.escape > 0.0) {
      state.escape -= band.dt;
      c.omega -= opt.escape_turn;  // every agent turns right: a consistent perturbation
      ++counters.escape_steps;
    }
  }
  return c;
}

LivenessExtension::LivenessExtension(const LivenessOptions& options, const LivenessBand& band, int n)
    : opt_(options), band_(band) {
  validate(opt_);
  if (n < 0) throw std::invalid_argument("LivenessExtension: n = " + std::to_string(n) + " < 0");
  states_.resize(static_cast<std::size_t>(n));
  flow_prev_.assign(static_cast<std::size_t>(n), Vec2::Zero());
  flow_next_.assign(static_cast<std::size_t>(n), Vec2::Zero());
  hops_prev_.assign(static_cast<std::size_t>(n), FlowMessages::kNoHops);
  hops_next_.assign(static_cast<std::size_t>(n), FlowMessages::kNoHops);
  agent_counters_.assign(static_cast<std::size_t>(n), LivenessCounters{});
}

void LivenessExtension::end_step() {
  flow_prev_.swap(flow_next_);
  hops_prev_.swap(hops_next_);
  for (LivenessCounters& c : agent_counters_) {
    counters_.deadlocks_detected += c.deadlocks_detected;
    counters_.deadlocks_resolved += c.deadlocks_resolved;
    counters_.escape_steps += c.escape_steps;
    counters_.restore_steps += c.restore_steps;
    counters_.paced_steps += c.paced_steps;
    counters_.spacing_steps += c.spacing_steps;
    counters_.detour_steps += c.detour_steps;
    counters_.follow_steps += c.follow_steps;
    counters_.boundary_hits += c.boundary_hits;
    counters_.yield_steps += c.yield_steps;
    c = LivenessCounters{};
  }
}

NominalCommand LivenessExtension::apply(int agent, const LocalView& view, const NominalCommand& base,
                                       std::span<const SensedObstacle> obstacles, const Vec2& position) {
  const std::size_t i = static_cast<std::size_t>(agent);
  FlowMessages flow{flow_prev_, Vec2::Zero(), hops_prev_};
  const NominalCommand c =
      liveness_nominal(view, base, opt_, band_, states_.at(i), agent_counters_.at(i), flow, obstacles, position);
  flow_next_.at(i) = flow.broadcast;
  hops_next_.at(i) = flow.hops;
  return c;
}

}  // namespace flockbox
