#pragma once
// Options with every switchable nominal behaviour off but one (the behaviour tests run it alone).
#include "control/liveness_nominal.hpp"

namespace flockbox {

inline LivenessOptions only_behaviour(bool LivenessOptions::*on) {
  LivenessOptions o;
  for (bool LivenessOptions::*b :
       {&LivenessOptions::band_restoring, &LivenessOptions::leader_pacing, &LivenessOptions::deadlock_escape,
        &LivenessOptions::flock_spacing, &LivenessOptions::obstacle_detour, &LivenessOptions::leader_newton,
        &LivenessOptions::boundary_following, &LivenessOptions::right_of_way, &LivenessOptions::trail_following,
        &LivenessOptions::squeeze, &LivenessOptions::routed_pulls, &LivenessOptions::leader_backtrack})
    o.*b = false;
  o.*on = true;
  return o;
}

}  // namespace flockbox
