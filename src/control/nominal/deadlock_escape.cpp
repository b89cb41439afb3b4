// deadlock_escape (perturb, any agent). Nominal speed ≥ want_speed while the measured speed stays ≤
// stuck_speed for detect_time: a deadlock (counted); for escape_time the agent adds a right-hand turn bias
// escape_turn (rad/s, clockwise) to its nominal (Wang–Ames–Egerstedt perturbation; a consistent rule: every
// agent turns right). Resolved (counted) when the speed then stays above stuck_speed for resolve_time or the
// nominal no longer asks to move.
#include <cmath>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

void apply(BehaviourContext& x, NominalCommand& c) {
  const LivenessOptions& opt = x.opt;
  LivenessAgentState& state = x.state;
  const double dt = x.band.dt;
  const bool want = std::abs(c.v) >= opt.want_speed;
  const bool stuck = std::abs(x.view.self.v) <= opt.stuck_speed;
  if (state.pending) {
    state.moving = stuck ? 0.0 : state.moving + dt;
    if (state.moving >= opt.resolve_time || !want) {
      state.pending = false;
      ++x.counters.deadlocks_resolved;
    }
  }
  state.blocked = (want && stuck && state.escape <= 0.0) ? state.blocked + dt : 0.0;
  if (state.blocked >= opt.detect_time) {
    ++x.counters.deadlocks_detected;
    state.pending = true;
    state.moving = 0.0;
    state.blocked = 0.0;
    state.escape = opt.escape_time;
  }
  if (state.escape > 0.0) {
    state.escape -= dt;
    c.omega -= opt.escape_turn;  // every agent turns right: a consistent perturbation
    ++x.counters.escape_steps;
  }
}

bool enabled(const LivenessOptions& o) { return o.deadlock_escape; }

}  // namespace

const Behaviour& deadlock_escape_behaviour() {
  static const Behaviour b{"deadlock_escape", Combine::kPerturb, enabled, apply};
  return b;
}

}  // namespace flockbox
