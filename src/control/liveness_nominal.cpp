#include "control/liveness_nominal.hpp"

#include "control/nominal/behaviour.hpp"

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
  need(o.squeezing.fraction > 0.0 && o.squeezing.fraction <= 1.0, "squeeze.fraction", o.squeezing.fraction, "must be in (0, 1]");
  need(o.squeezing.range > 0.0 && std::isfinite(o.squeezing.range), "squeeze.range", o.squeezing.range, "must be > 0");
  const RoutingOptions& ro = o.routing;
  need(ro.max_radius > 0.0 && std::isfinite(ro.max_radius), "routing.max_radius", ro.max_radius, "must be > 0");
  need(ro.rings >= 1 && ro.rings <= 16, "routing.rings", ro.rings, "must be in [1, 16]");
  need(ro.directions >= 4 && ro.directions <= 72, "routing.directions", ro.directions, "must be in [4, 72]");
  need(ro.reach > 0.0 && std::isfinite(ro.reach), "routing.reach", ro.reach, "must be > 0");
  const TrailOptions& t = o.trail;
  need(t.crumb_spacing > 0.0 && std::isfinite(t.crumb_spacing), "trail.crumb_spacing", t.crumb_spacing, "must be > 0");
  need(t.capacity >= 2 && t.capacity <= Trail::kMaxCrumbs, "trail.capacity", t.capacity, "must be in [2, 32]");
  need(t.lag >= 0.0 && std::isfinite(t.lag), "trail.lag", t.lag, "must be >= 0");
  need(t.range > 0.0 && std::isfinite(t.range), "trail.range", t.range, "must be > 0");
  need(t.hold > 0.0 && std::isfinite(t.hold), "trail.hold", t.hold, "must be > 0");
  need(t.gain > 0.0 && std::isfinite(t.gain), "trail.gain", t.gain, "must be > 0");
  const BacktrackOptions& k = o.backtrack;
  need(k.spacing > 0.0 && std::isfinite(k.spacing), "backtrack.spacing", k.spacing, "must be > 0");
  need(k.capacity >= 2 && k.capacity <= 256, "backtrack.capacity", k.capacity, "must be in [2, 256]");
  need(k.stretch > 0.0 && k.stretch < 0.5, "backtrack.stretch", k.stretch, "must be in (0, 0.5)");
  need(k.release >= k.stretch && k.release < 1.0, "backtrack.release", k.release, "must be in [stretch, 1)");
  need(k.hold_time > 0.0 && std::isfinite(k.hold_time), "backtrack.hold_time", k.hold_time, "must be > 0");
  need(k.held_speed > 0.0 && std::isfinite(k.held_speed), "backtrack.held_speed", k.held_speed, "must be > 0");
  need(k.speed > 0.0 && std::isfinite(k.speed), "backtrack.speed", k.speed, "must be > 0");
  need(k.distance >= 0.0 && std::isfinite(k.distance), "backtrack.distance", k.distance, "must be >= 0");
  need(k.max_time > 0.0 && std::isfinite(k.max_time), "backtrack.max_time", k.max_time, "must be > 0");
  need(k.reach > 0.0 && std::isfinite(k.reach), "backtrack.reach", k.reach, "must be > 0");
  if (!os.str().empty()) throw std::invalid_argument("liveness: " + os.str());
  validate(o.navigation);
}

double smoothstep01(double s) {
  if (!(s > 0.0)) return 0.0;
  if (s >= 1.0) return 1.0;
  return s * s * (3.0 - 2.0 * s);
}

NominalCommand liveness_nominal(const LocalView& view, const NominalCommand& base, const LivenessOptions& opt,
                                const LivenessBand& band, LivenessAgentState& state, LivenessCounters& counters,
                                FlowMessages& flow, std::span<const SensedObstacle> obstacles, const Vec2& position,
                                const LineOfSight* sight) {
  NominalCommand c = base;
  flow.broadcast = Vec2::Zero();
  if (!state.seen) {  // the first call is the initial graph, whatever the law returned
    state.seen = true;
    for (const NeighborMessage& nb : view.neighbors) state.initial.push_back(nb.id);
    std::sort(state.initial.begin(), state.initial.end());
  }
  if (base.invalid_input) return c;
  BehaviourContext context{view, opt, band, state, counters, flow, obstacles, position, sight};
  for (const Behaviour* b : nominal_behaviours())
    if (b->enabled(opt)) b->apply(context, c);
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
  trails_prev_.assign(static_cast<std::size_t>(n), Trail{});
  trails_next_.assign(static_cast<std::size_t>(n), Trail{});
  agent_counters_.assign(static_cast<std::size_t>(n), LivenessCounters{});
}

void LivenessExtension::end_step() {
  flow_prev_.swap(flow_next_);
  hops_prev_.swap(hops_next_);
  if (opt_.trail_following) trails_prev_.swap(trails_next_);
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
    counters_.trail_steps += c.trail_steps;
    counters_.routed_pulls += c.routed_pulls;
    counters_.backtracks += c.backtracks;
    counters_.backtrack_steps += c.backtrack_steps;
    c = LivenessCounters{};
  }
}

NominalCommand LivenessExtension::apply(int agent, const LocalView& view, const NominalCommand& base,
                                       std::span<const SensedObstacle> obstacles, const Vec2& position,
                                       const LineOfSight* sight) {
  const std::size_t i = static_cast<std::size_t>(agent);
  FlowMessages flow;
  flow.trails_previous = trails_prev_;
  const NominalCommand c =
      liveness_nominal(view, base, opt_, band_, states_.at(i), agent_counters_.at(i), flow, obstacles, position, sight);
  flow_next_.at(i) = flow.broadcast;
  hops_next_.at(i) = flow.hops;
  if (flow.trail) trails_next_.at(i) = *flow.trail;
  return c;
}

}  // namespace flockbox
