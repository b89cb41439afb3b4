#pragma once
// flockbox-mode extensions of the nominal laws (docs/safety.md §Liveness). They only change u_nom:
// the flockbox filter certifies any nominal, so none of them can break the band; they make the
// filtered motion live. Each is a named option (LivenessOptions), on by default in flockbox mode.
//
//   band_restoring   edge near the upper band, follower i: desired ∇J-velocity k_r w_up(μ) π_j x_ij
//                    (x_ij = ∇J_j − ∇J_i, π_j = leader_priority for the leader's edge, else 1); edge near
//                    the lower band, any agent: k_r w_lo(μ) (r − d_r) (−x_ij/μ). Planar velocity
//                    q = (∇²J_i)⁻¹ Σ (Δ∇J_i = ∇²J_i Δp_i), mapped like the orientation-free law:
//                    v += ⟨o, q⟩, ω += −⟨o⊥, q⟩/lookahead. w_up, w_lo are smoothsteps that are 0 outside
//                    the outer `zone` fraction of the band (upper end) and beyond zone_lower·d_r from
//                    d_r + δ (lower end), so in the interior the paper's law (and its ė = −K_f e) is untouched.
//   leader_pacing    the leader caps its nominal speed so that each edge's gradient distance grows at most
//                    at k_p (μ_pace − μ) (μ_pace = r − δ − pace_margin (r − d_r)), using the neighbour's
//                    broadcast (∇²J_j, θ_j, v_j) for its own ∇J-velocity: it waits for the followers.
//   deadlock_escape  nominal speed ≥ want_speed while the measured speed stays ≤ stuck_speed for
//                    detect_time: a deadlock (counted); for escape_time the agent adds a right-hand turn
//                    bias escape_turn (rad/s, clockwise) and a right-hand sidestep to its nominal
//                    (Wang–Ames–Egerstedt perturbation; consistent rule: all agents turn right).
//                    Resolved (counted) when the speed then stays above stuck_speed for resolve_time or the
//                    nominal no longer asks to move.
//   flock_spacing    followers: the paper's mean-offset error term is replaced by a shared flow plus a
//                    pairwise spacing term in gradient space, desired ∇J-velocity
//                    ġ_i = f_i + k_s (1/N_i) Σ_j w_j (μ_ij − d*) x_ij/μ_ij, mapped to (v, ω) like band_restoring.
//                    The flow f is one added message (2 doubles per agent and step): the leader broadcasts
//                    f_L = ∇²J_L o_L v_L,nom (its eq:SS velocity in ∇J-space, speed capped at flow_speed), each
//                    follower broadcasts f_i = Σ_k w_k f_k / Σ_k w_k over its neighbours' previous broadcasts
//                    (w = leader_weight for the leader, else 1): a consensus with the leader as a stubborn agent,
//                    so f_i → f_L over the connected graph. A common ∇J-velocity keeps every x_ij = ∇J_j − ∇J_i
//                    fixed in any field, so the flock transported by f neither blocks the leader nor stretches its
//                    edges. Spacing: a pair wants μ = d*, so a dense flock relaxes to a lattice instead of pushing
//                    into the lower band (the paper's law has no equilibrium there, Lemma lemma:equil).
//                    The pull (μ > d*) acts on initial edges and on parents: a second message relays the hop
//                    count to the leader (h_L = 0, h_i = 1 + min over neighbours' previous broadcasts), and a
//                    neighbour with a smaller count than agent i's pulls it, so the flock gathers toward the
//                    leader along the hop tree; pulls are one-way, so they never press a crowd together.
//                    The source ∇J = 0, the leader's goal, counts as the leader's final place: a follower with
//                    ‖∇J_i‖ < d* adds k_s w_L (d* − ‖∇J_i‖) ∇J_i/‖∇J_i‖ (to the mean), so it never sits on the spot
//                    the leader has to reach.
//   leader_newton    the leader seeks along the Newton offset Δ = −(∇²J_L)⁻¹ ∇J_L (its own measurements: exactly
//                    the vector to the source in a quadratic field) instead of ∇J_L: v = min(k_N ‖Δ‖, flow_speed)
//                    ⟨o, Δ⟩/‖Δ‖, ω = k_Nω ⟨o⊥ccw, Δ⟩ / max(‖Δ‖, newton_radius). eq:SS's speed k_v ⟨o, ∇J⟩ vanishes
//                    with the gradient, so on an anisotropic field it crawls along the weak axis; the Newton
//                    offset converges at the rate k_N along every axis.
//   obstacle_detour  any agent within detour_range (m, surface to surface) of a sensed obstacle whose planned
//                    motion U = v o − ω ℓ o⊥ (the look-ahead point's velocity, ℓ = lookahead) points into it
//                    (⟨U, n⟩ < 0, n the outward normal at the closest point) shrinks that inward part by the
//                    share w = smoothstep((detour_range − d)/detour_range) and turns the rest along the tangent on
//                    the side U already leans to (right when head-on), keeping |U|: the agent slides around the
//                    obstacle at its speed instead of stopping at the filter's obstacle rows. The side chosen for
//                    an obstacle is kept while the agent is passing it (a nearly head-on U would otherwise flip
//                    sides from step to step and make the turn chatter).
//   boundary_following  the leader escapes local minima at obstacles (control/leader_navigation.hpp): after
//                    stall_time without progress while an obstacle lies across its goal direction it follows
//                    the sensed boundary, and leaves once it is beyond the hit point and the goal direction
//                    is free; while following it skips obstacle_detour. Nothing changes without obstacles.
//   right_of_way     a follower that is the leader's neighbour and inside its corridor (ahead of it along its
//                    heading o_L, 0 < ⟨p_i − p_L, o_L⟩ < corridor_length, |lateral| < corridor_width) adds the
//                    planar velocity corridor_gain (corridor_width − |lateral|) toward its nearer side: the
//                    flock makes way for the leader instead of holding the gap ahead of it.
#include <span>
#include <vector>

#include "control/leader_navigation.hpp"
#include "control/local_view.hpp"

namespace flockbox {

/// right_of_way: the corridor ahead of the leader that followers leave.
struct CorridorOptions {
  double length = 1.5;  ///< m ahead of the leader, > 0
  double width = 0.6;   ///< m, half width, > 0
  double gain = 2.0;    ///< 1/s, >= 0: the sidestep velocity per metre inside
};

struct LivenessOptions {
  bool band_restoring = true;
  bool leader_pacing = true;
  bool deadlock_escape = true;
  bool flock_spacing = true;
  bool obstacle_detour = true;
  bool leader_newton = true;
  bool boundary_following = true;
  bool right_of_way = false;  // off by default: measured no gain (docs/safety.md)
  NavigationOptions navigation = DefaultNavigationOptionsDef();
  CorridorOptions corridor;
  double newton_gain = 1.0;        ///< k_N (1/s)
  double newton_turn_gain = 2.0;   ///< k_Nω (rad/s)
  double newton_radius = 0.05;     ///< m: below it the turn rate scales down with ‖Δ‖
  double detour_range = 0.6;    ///< m, surface distance at which the detour starts
  /// The filter keeps only the initial edges at the upper band (protect_initial_only): then the upper-zone pull
  /// of band_restoring and the spacing attraction (μ > d*) act on those edges only, so new edges never pull
  /// the flock together into a jam; repulsion (μ < d*) and the lower-zone push act on every edge.
  bool initial_edges_only = true;
  // flock_spacing
  double spacing_gain = 1.0;    ///< k_s (1/s)
  double leader_weight = 4.0;   ///< w for the leader's message in the flow and spacing sums (≥ 1)
  // band_restoring
  double zone = 0.25;            ///< upper end: the terms act in the outer zone·(r − d_r) of the band, (0, 0.5)
  double zone_lower = 0.25;      ///< lower end: within zone_lower·d_r of d_r + δ (0, 1]: away from the flock's spacing
  double restore_gain = 4.0;     ///< k_r (1/s)
  double leader_priority = 2.0;  ///< π for a follower's edge to the leader (≥ 1)
  double lookahead = 0.2;        ///< m: planar velocity q → ω = −⟨o⊥, q⟩/lookahead
  // leader_pacing
  double pace_gain = 2.0;        ///< k_p (1/s)
  double pace_margin = 0.05;     ///< μ_pace = r − δ − pace_margin (r − d_r)
  // deadlock_escape
  double want_speed = 0.05;      ///< m/s
  double stuck_speed = 0.02;     ///< m/s
  double detect_time = 1.0;      ///< s
  double escape_time = 1.5;      ///< s
  double escape_turn = 1.0;      ///< rad/s (clockwise)
  double resolve_time = 0.5;     ///< s
};
LivenessOptions DefaultLivenessOptionsDef();

/// The band the filter keeps (for the zones) and the step.
struct LivenessBand {
  double r = 1.0, d_r = 0.2, delta = 0.0;  ///< gradient units
  double dt = 0.01;                         ///< s
  double d_star = 0.5;                      ///< the followers' desired spacing d* (gradient units)
  double flow_speed = 1.0;                  ///< m/s, cap on the leader's speed in the flow (the filter's formation-cap speed)
};

struct LivenessAgentState {
  double blocked = 0.0;  ///< s with want and stuck
  double escape = 0.0;   ///< s of escape left
  double moving = 0.0;   ///< s moving since the last detection
  bool pending = false;  ///< detected, not yet resolved
  bool seen = false;     ///< the first call recorded `initial`
  int detour_id = -1;    ///< obstacle_detour: the obstacle being passed (−1: none)
  double detour_side = 0.0;  ///< +1: passing it on the right of its normal (n turned clockwise), −1: on the left
  std::vector<int> initial;  ///< sorted ids of the neighbours at the first call (the initial edges)
  NavigationState nav;       ///< boundary_following (the leader)
};

struct LivenessCounters {
  long deadlocks_detected = 0;
  long deadlocks_resolved = 0;
  long escape_steps = 0;   ///< agent-steps with the escape bias on
  long restore_steps = 0;  ///< agent-steps with a band_restoring term ≠ 0
  long paced_steps = 0;    ///< leader steps with the pacing cap binding
  long spacing_steps = 0;  ///< follower steps run by flock_spacing
  long detour_steps = 0;   ///< agent-steps with an obstacle detour
  long follow_steps = 0;   ///< leader steps following a boundary
  long boundary_hits = 0;  ///< boundary-following episodes started
  long yield_steps = 0;    ///< follower steps making way (right_of_way)
};

/// Validates the options; throws std::invalid_argument naming the field and the value.
void validate(const LivenessOptions& o);

/// The flow messages of one step: what each agent received (its neighbours' previous broadcasts, combined)
/// and what it broadcasts now.
struct FlowMessages {
  std::span<const Vec2> previous;  ///< (n) every agent's broadcast of the previous step (read by id)
  Vec2 broadcast = Vec2::Zero();   ///< out: this agent's broadcast for the next step
  std::span<const int> hops_previous;  ///< (n) hop counts to the leader broadcast the previous step (empty: none)
  int hops = kNoHops;                  ///< out: 0 for the leader, 1 + the least received, kNoHops if none
  static constexpr int kNoHops = 1 << 20;
};

/// Extends one agent's nominal command (local data only: its view, its own memory and the flow messages).
NominalCommand liveness_nominal(const LocalView& view, const NominalCommand& base, const LivenessOptions& opt,
                                const LivenessBand& band, LivenessAgentState& state, LivenessCounters& counters,
                                FlowMessages& flow, std::span<const SensedObstacle> obstacles = {},
                                const Vec2& position = Vec2::Zero());

/// One flock's extension: options, band, per-agent memory and counters (the simulation's one hook).
class LivenessExtension {
 public:
  /// Throws std::invalid_argument (validate) for bad options or n < 0.
  LivenessExtension(const LivenessOptions& options, const LivenessBand& band, int n);
  /// `obstacles` (what the agent senses, nearest first) and its `position` serve obstacle_detour only.
  NominalCommand apply(int agent, const LocalView& view, const NominalCommand& base,
                       std::span<const SensedObstacle> obstacles = {}, const Vec2& position = Vec2::Zero());
  /// apply() for different agents may run on different threads: each touches only its agent's memory,
  /// flow and hop slots and counters. Ends a step: this step's flow and hop broadcasts become what the
  /// next step receives, and the agents' counters are summed in agent order.
  void end_step();
  /// The counters summed over the steps ended so far.
  const LivenessCounters& counters() const { return counters_; }
  const LivenessOptions& options() const { return opt_; }

 private:
  LivenessOptions opt_;
  LivenessBand band_;
  std::vector<LivenessAgentState> states_;
  std::vector<Vec2> flow_prev_, flow_next_;  // (n) flow broadcasts, previous step / this step
  std::vector<int> hops_prev_, hops_next_;   // (n) hop-count broadcasts, previous step / this step
  std::vector<LivenessCounters> agent_counters_;  // (n) this step's counters per agent
  LivenessCounters counters_;
};

/// w(s) = 3s² − 2s³ on [0, 1], 0 below, 1 above.
double smoothstep01(double s);

}  // namespace flockbox
