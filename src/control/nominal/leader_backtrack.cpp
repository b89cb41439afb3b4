// leader_backtrack (replace, leader). The leader leads the flock out of traps the way it came. It keeps its
// own recent path (a point every `spacing` m it travels, the last `capacity`; own memory, no message). It is
// *held* while its command so far asks to move (planar speed ≥ want_speed), its measured speed is at most
// held_speed and a kept edge is stretched (μ ≥ r − δ − stretch (r − d_r)): its band to a stuck follower holds
// it. Held for hold_time s, it starts an episode (counted): it heads for the newest point of its path farther
// than `reach` (points passed are dropped) at `speed` (capped at the flow speed), replacing the command. The
// episode ends once at least `distance` m of path are retraced and every kept edge has relaxed to
// μ ≤ r − δ − release (r − d_r), or after max_time s, or when the path is used up; then the leader's own law
// runs again. While backing it drops no points, so a second episode retraces older path. Placed before
// flock_spacing, the flow the leader broadcasts is the backing velocity: the whole flock backs with it
// (a U-trap is left through its mouth). obstacle_detour still applies (boundary_following's "following" mark
// is cleared while backing). Nothing changes while the leader is not held (the open field).
#include <algorithm>
#include <cmath>

#include "control/nominal/behaviour.hpp"

namespace flockbox {
namespace {

// The largest μ over the kept edges (0 without any).
double max_kept_mu(const BehaviourContext& x) {
  double m = 0.0;
  for (const NeighborMessage& nb : x.view.neighbors)
    if (pulls(x.opt, x.state, nb.id)) m = std::max(m, (nb.grad - x.view.self.grad).norm());
  return m;
}

void record(const BacktrackOptions& k, const Vec2& p, BacktrackState& st) {
  if (!st.path.empty() && (p - st.path.back()).norm() < k.spacing) return;
  const auto keep = static_cast<std::size_t>(k.capacity - 1);  // room for the new point
  if (st.path.size() > keep) st.path.erase(st.path.begin(), st.path.end() - static_cast<std::ptrdiff_t>(keep));
  st.path.push_back(p);
}

// The newest point farther than reach (the points passed are dropped); false when the path is used up.
bool next_point(const BacktrackOptions& k, const Vec2& p, BacktrackState& st, Vec2& target) {
  while (!st.path.empty() && (st.path.back() - p).norm() <= k.reach) st.path.pop_back();
  if (st.path.empty()) return false;
  target = st.path.back();
  return true;
}

void apply(BehaviourContext& x, NominalCommand& c) {
  if (!x.view.self.is_leader) return;
  const BacktrackOptions& k = x.opt.backtrack;
  BacktrackState& st = x.state.backtrack;
  const double W = x.band.r - x.band.d_r;
  const double mu = max_kept_mu(x);
  if (st.backing) {
    st.time += x.band.dt;
    st.retraced += (x.position - st.last).norm();  // odometry travelled in the episode
    st.last = x.position;
    const bool relaxed = mu <= x.band.r - x.band.delta - k.release * W && st.retraced >= k.distance;
    Vec2 target;
    if (relaxed || st.time >= k.max_time || !next_point(k, x.position, st, target)) {
      st.backing = false;
      st.held = 0.0;
    } else {
      const Vec2 to = target - x.position;
      set_planar(c, x.view.self.theta, Vec2(std::min(k.speed, x.band.flow_speed) * to / to.norm()), x.opt.lookahead);
      x.following = false;
      ++x.counters.backtrack_steps;
      return;
    }
  }
  record(k, x.position, st);
  const double want = planar_of(x.view.self.theta, c.v, c.omega, x.opt.lookahead).norm();
  const bool held = want >= x.opt.want_speed && std::abs(x.view.self.v) <= k.held_speed &&
                    mu >= x.band.r - x.band.delta - k.stretch * W;
  st.held = held ? st.held + x.band.dt : 0.0;
  if (st.held >= k.hold_time && st.path.size() >= 2) {
    st.backing = true;
    st.time = 0.0;
    st.retraced = 0.0;
    st.last = x.position;
    st.held = 0.0;
    ++x.counters.backtracks;
  }
}

bool enabled(const LivenessOptions& o) { return o.leader_backtrack; }

}  // namespace

const Behaviour& leader_backtrack_behaviour() {
  static const Behaviour b{"leader_backtrack", Combine::kReplace, enabled, apply};
  return b;
}

}  // namespace flockbox
