#include "control/nominal/behaviour.hpp"

namespace flockbox {

// The order is part of the law: replacing behaviours first, then added terms, the trail's rotation, the
// leader's cap, the detour's rotation and last the escape perturbation (docs/safety.md §Liveness, "The behaviour list").
std::span<const Behaviour* const> nominal_behaviours() {
  static const Behaviour* const list[] = {
      &leader_seeking_behaviour(),      // leader: Newton offset (replace)
      &boundary_following_behaviour(),  // leader: slide along a blocking boundary (replace)
      &leader_backtrack_behaviour(),    // leader held by its band: back along its own path (replace)
      &hop_relay_behaviour(),           // every agent: hop count to the leader (message)
      &flow_and_spacing_behaviour(),    // followers: flow + spacing (replace); leader: flow broadcast
      &band_restoring_behaviour(),      // edges near the band ends (add)
      &right_of_way_behaviour(),        // followers in the leader's corridor (add)
      &trail_following_behaviour(),     // followers near obstacles: toward the leader's trail (rotate); crumbs (message)
      &leader_pacing_behaviour(),       // leader: wait for the followers (cap)
      &obstacle_detour_behaviour(),     // any agent near an obstacle (rotate)
      &deadlock_escape_behaviour(),     // stuck agents (perturb)
  };
  return list;
}

}  // namespace flockbox
