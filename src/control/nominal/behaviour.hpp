#pragma once
// The nominal side of flockbox mode as a declared, ordered list of behaviours (docs/safety.md §Liveness,
// "The behaviour list"). Each behaviour is one file: when it applies, what it does to the command so far and
// how it combines with it. The filter certifies any nominal, so no behaviour can break the band; they only
// make the filtered motion live. A new behaviour is one file plus one line in behaviour_list.cpp.
#include <span>

#include "control/liveness_nominal.hpp"
#include "control/local_view.hpp"

namespace flockbox {

/// How a behaviour acts on the command the earlier behaviours produced.
enum class Combine {
  kReplace,  ///< sets (v, ω) from its own law (the earlier command is dropped)
  kAdd,      ///< adds a (v, ω) term
  kCap,      ///< caps |v|
  kRotate,   ///< turns the look-ahead point's velocity, keeping its speed
  kPerturb,  ///< adds a temporary bias (escape)
  kMessage,  ///< only fills this step's broadcasts; the command is untouched
};
const char* combine_name(Combine c);

/// Everything one agent's behaviours may read or write in one step (local data only).
struct BehaviourContext {
  const LocalView& view;
  const LivenessOptions& opt;
  const LivenessBand& band;
  LivenessAgentState& state;
  LivenessCounters& counters;
  FlowMessages& flow;
  std::span<const SensedObstacle> obstacles;  ///< (k) what the agent senses, nearest first
  Vec2 position;                              ///< m, the agent's centre (odometry)
  const LineOfSight* sight = nullptr;         ///< trail_following's sensor (null: the rule never engages)
  bool following = false;                     ///< set by boundary_following: the leader follows a boundary
};

struct Behaviour {
  const char* name;  ///< as in docs/safety.md and the ablation table
  Combine combine;
  bool (*enabled)(const LivenessOptions&);
  /// Acts on c, the command of the behaviours before it (and on the context's messages and memory).
  void (*apply)(BehaviourContext&, NominalCommand& c);
};

/// The behaviours in the order they run (behaviour_list.cpp).
std::span<const Behaviour* const> nominal_behaviours();

// The behaviours, one per file.
const Behaviour& leader_seeking_behaviour();
const Behaviour& boundary_following_behaviour();
const Behaviour& leader_backtrack_behaviour();
const Behaviour& hop_relay_behaviour();
const Behaviour& flow_and_spacing_behaviour();
const Behaviour& trail_following_behaviour();
const Behaviour& band_restoring_behaviour();
const Behaviour& right_of_way_behaviour();
const Behaviour& leader_pacing_behaviour();
const Behaviour& obstacle_detour_behaviour();
const Behaviour& deadlock_escape_behaviour();

// Shared kinematics (behaviour_math.cpp).
/// Whether the upper-band pulls act on the edge to `id` (initial_edges_only: the edges of the first call).
bool pulls(const LivenessOptions& opt, const LivenessAgentState& state, int id);
/// Planar velocity q with ∇²J_i q = rate, or false when the Hessian is singular.
bool planar_velocity(const OwnMeasurement& s, const Vec2& rate, Vec2& q);
/// The look-ahead point (ℓ ahead of the centre) at planar velocity q ↔ the unicycle command:
/// v = ⟨o, q⟩, ω = −⟨o⊥, q⟩/ℓ, and back q = v o − ω ℓ o⊥. set_planar replaces c's (v, ω) with q's,
/// add_planar adds q's (the two ways a behaviour's planar velocity enters the command).
void set_planar(NominalCommand& c, double theta, const Vec2& q, double lookahead);
void add_planar(NominalCommand& c, double theta, const Vec2& q, double lookahead);
Vec2 planar_of(double theta, double v, double omega, double lookahead);

// routed_pulls (pull_routing.cpp).
/// The unit direction from p toward the kept or the best two-leg waypoint to `target` (neighbour `id`), both
/// legs clear by `sight`; false when no waypoint within max_radius gives a clear way.
bool routed_direction(const LineOfSight& sight, const Vec2& p, const Vec2& target, int id, const RoutingOptions& o,
                      std::vector<RouteMemo>& memo, Vec2& dir);
/// Drops the waypoint kept toward neighbour `id` (the straight way is clear again).
void forget_route(int id, std::vector<RouteMemo>& memo);

}  // namespace flockbox
