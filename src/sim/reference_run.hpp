#pragma once
// The reference run, a stage of its own: the run's scenario with the followers removed, what the mission's
// time ratio compares the flock's time against (docs/mission.md).
#include "scenario/scenario.hpp"

namespace flockbox {

/// First time (s) the leader alone reaches the source: the scenario with only the leader (same
/// initial state, same world and obstacles, the same filter, obstacle handling and leader law), the same dt
/// and horizon. −1 when it does not.
double leader_alone_time_to_source(const Scenario& scenario);

}  // namespace flockbox
