#pragma once
// flockbox-mode extensions of the nominal laws (docs/safety.md §Liveness). They only change u_nom:
// the flockbox filter certifies any nominal, so none of them can break the band; they make the
// filtered motion live. Each is a named option (LivenessOptions), on by default in flockbox mode.
//
// Each addition is one behaviour, one file under control/nominal/, run in the order of
// control/nominal/behaviour_list.cpp; its file states its law and how it combines with the command before it.
#include <array>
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

/// trail_following: the leader's breadcrumbs and the followers' roadmap rule (control/nominal/trail_following.cpp).
struct TrailOptions {
  double crumb_spacing = 0.4;  ///< m the leader travels between crumbs, > 0
  int capacity = 24;           ///< crumbs kept and relayed, 2..Trail::kMaxCrumbs (2 doubles each per message)
  double lag = 0.5;            ///< m of trail behind the head a follower never targets, >= 0
  double range = 1.0;          ///< m (surface to surface): a sensed obstacle this close engages the rule, > 0
  double hold = 2.0;           ///< s the rule stays engaged after the last such obstacle, > 0
  double gain = 1.0;           ///< 1/s: speed per metre of remaining way (capped at the flow speed), > 0
};

/// routed_pulls: band_restoring's upper-band pull toward a neighbour the agent cannot see goes along the
/// shortest clear two-leg way (control/nominal/pull_routing.cpp).
struct RoutingOptions {
  double max_radius = 3.0;  ///< m: the farthest waypoint tried, > 0
  int rings = 4;            ///< waypoint distances tried, evenly up to max_radius, 1..16
  int directions = 24;      ///< waypoint bearings tried, 4..72
  double reach = 0.2;       ///< m: a waypoint this close is passed and a new way is sought, > 0
};

/// The waypoint an agent keeps toward one neighbour while the straight way is blocked.
struct RouteMemo {
  int id = -1;                        ///< the neighbour
  Vec2 waypoint = Vec2::Zero();       ///< m, absolute (odometry frame)
};

/// The leader's recent path as relayed (oldest first); newest = the sequence number of the last crumb.
struct Trail {
  static constexpr int kMaxCrumbs = 32;
  long newest = -1;
  int count = 0;
  std::array<Vec2, kMaxCrumbs> crumbs{};  ///< (count) m
};

/// Whether one agent can go straight from `from` to `to` without meeting an obstacle (a sensor the simulation
/// provides: the controllers never see the world).
class LineOfSight {
 public:
  virtual ~LineOfSight() = default;
  virtual bool clear(const Vec2& from, const Vec2& to) const = 0;
};

/// squeeze: flock_spacing's pair target near obstacles, d* → d_r + δ + fraction (d* − d_r − δ).
struct SqueezeOptions {
  double fraction = 0.3;  ///< (0, 1]: 1 keeps d*
  double range = 1.0;     ///< m (surface to surface): a sensed obstacle this close squeezes, > 0
};

/// leader_backtrack: a held leader backs along its own recent path (control/nominal/leader_backtrack.cpp).
struct BacktrackOptions {
  double spacing = 0.3;     ///< m the leader travels between the points it keeps of its own path, > 0
  int capacity = 64;        ///< points kept (own memory, no message), 2..256
  double stretch = 0.1;     ///< a kept edge is stretched at μ ≥ r − δ − stretch (r − d_r), (0, 0.5)
  double release = 0.3;     ///< backing may end once every kept edge has μ ≤ r − δ − release (r − d_r), [stretch, 1)
  double hold_time = 2.0;   ///< s held (asking to move, slower than held_speed, an edge stretched) before backing, > 0
  double held_speed = 0.05; ///< m/s: measured speed at or below it counts as held, > 0
  double speed = 0.4;       ///< m/s: backing speed (capped at the flow speed), > 0
  double distance = 1.0;    ///< m of own path retraced at least per episode, >= 0
  double max_time = 8.0;    ///< s: an episode ends after this long, > 0
  double reach = 0.15;      ///< m: a path point this close is passed, > 0
};

/// The leader's own recent path and its backing episode (leader_backtrack).
struct BacktrackState {
  std::vector<Vec2> path;  ///< m, odometry, oldest first (at most capacity)
  double held = 0.0;       ///< s held so far
  bool backing = false;    ///< an episode is under way
  double time = 0.0;       ///< s into the episode
  double retraced = 0.0;   ///< m travelled in the episode
  Vec2 last = Vec2::Zero();  ///< m, the position at the episode's previous step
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
  bool trail_following = false;
  bool squeeze = false;
  bool routed_pulls = false;
  bool leader_backtrack = false;
  BacktrackOptions backtrack;
  SqueezeOptions squeezing;
  RoutingOptions routing;
  TrailOptions trail;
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
  Trail trail;               ///< trail_following: the leader's own trail, or the freshest received
  double trail_hold = 0.0;   ///< s the roadmap rule stays engaged
  std::vector<RouteMemo> routes;  ///< routed_pulls: kept waypoints, one per blocked neighbour
  BacktrackState backtrack;       ///< leader_backtrack (the leader)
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
  long trail_steps = 0;    ///< follower steps on the leader's trail (trail_following)
  long routed_pulls = 0;   ///< pulls sent around an obstacle (routed_pulls)
  long backtracks = 0;     ///< backing episodes started (leader_backtrack)
  long backtrack_steps = 0;  ///< leader steps backing along its path (leader_backtrack)
};

/// Validates the options; throws std::invalid_argument naming the field and the value.
void validate(const LivenessOptions& o);

/// The relays one agent computes this step. What it received are fields of its neighbours' messages
/// (NeighborMessage::flow, hops), so the radio's delay and loss apply to them as to the rest of the message;
/// what it computes here goes into its next broadcast.
struct FlowMessages {
  static constexpr int kNoHops = NeighborMessage::kNoHops;
  Vec2 broadcast = Vec2::Zero();  ///< out: this agent's flow for its next broadcast
  int hops = kNoHops;             ///< out: 0 for the leader, 1 + the least received, kNoHops if none
  /// (n) trails broadcast the previous step (empty: none). Not yet through the radio: trail_following is off
  /// by default and a trail is up to 32 crumbs per message.
  std::span<const Trail> trails_previous;
  const Trail* trail = nullptr;  ///< out: this agent's trail broadcast (null: none)
};

/// Extends one agent's nominal command (local data only: its view, its own memory and the flow messages).
NominalCommand liveness_nominal(const LocalView& view, const NominalCommand& base, const LivenessOptions& opt,
                                const LivenessBand& band, LivenessAgentState& state, LivenessCounters& counters,
                                FlowMessages& flow, std::span<const SensedObstacle> obstacles = {},
                                const Vec2& position = Vec2::Zero(), const LineOfSight* sight = nullptr);

/// One flock's extension: options, band, per-agent memory and counters (the simulation's one hook).
class LivenessExtension {
 public:
  /// Throws std::invalid_argument (validate) for bad options or n < 0.
  LivenessExtension(const LivenessOptions& options, const LivenessBand& band, int n);
  /// `obstacles` (what the agent senses, nearest first) and its `position` serve obstacle_detour only.
  /// `sight` serves trail_following (null: the rule never engages, it cannot tell that the trail's head is hidden).
  NominalCommand apply(int agent, const LocalView& view, const NominalCommand& base,
                       std::span<const SensedObstacle> obstacles = {}, const Vec2& position = Vec2::Zero(),
                       const LineOfSight* sight = nullptr);
  /// apply() for different agents may run on different threads: each touches only its agent's memory,
  /// flow and hop slots and counters. Ends a step: this step's flow and hop broadcasts become what the
  /// next step receives, and the agents' counters are summed in agent order.
  void end_step();
  /// The counters summed over the steps ended so far.
  const LivenessCounters& counters() const { return counters_; }
  const LivenessOptions& options() const { return opt_; }
  /// What agent j puts in this step's broadcast: the relays it computed in the step before (kNoHops and a zero
  /// flow before its first step).
  const Vec2& flow_broadcast(int j) const { return flow_prev_[static_cast<std::size_t>(j)]; }
  int hops_broadcast(int j) const { return hops_prev_[static_cast<std::size_t>(j)]; }

 private:
  LivenessOptions opt_;
  LivenessBand band_;
  std::vector<LivenessAgentState> states_;
  std::vector<Vec2> flow_prev_, flow_next_;  // (n) flow broadcasts, previous step / this step
  std::vector<int> hops_prev_, hops_next_;   // (n) hop-count broadcasts, previous step / this step
  std::vector<Trail> trails_prev_, trails_next_;  // (n) trail broadcasts, previous step / this step
  std::vector<LivenessCounters> agent_counters_;  // (n) this step's counters per agent
  LivenessCounters counters_;
};

/// w(s) = 3s² − 2s³ on [0, 1], 0 below, 1 above.
double smoothstep01(double s);

}  // namespace flockbox
