#pragma once
// Why a mission failed, when the reason is not the controller's (docs/mission.md): the source cannot be
// reached by one disc of the agents' radius (unreachable: excluded from eval's success rate, counted on its
// own), or the flock is held by its own band (blocked_by_band). Written to summary.json → mission.
#include "scenario/reachability.hpp"
#include "sim/mission.hpp"

namespace flockbox {

class Simulation;

struct MissionDiagnosis {
  bool unreachable = false;      ///< no path for one disc from the leader's start to the source (occupancy grid)
  bool reachability_decided = false;  ///< false: the grid was too large to search
  /// A deadlock (mission rule) while the leader alone reaches the source and, at the end, one of the leader's
  /// edges is taut (μ within taut_fraction·(r − d_r) of r): the initial-edge band, not the leader's
  /// navigation, holds the flock back. A heuristic diagnosis, not a proof that no motion gets through.
  bool blocked_by_band = false;
};

inline constexpr double kTautFraction = 0.1;

/// `reach`: source_reachability() of the run's scenario, computed once per run.
MissionDiagnosis diagnose_mission(const Simulation& sim, const MissionResult& m, const Reachability& reach);

/// summary.json's "mission": the mission and its diagnosis.
struct JudgedMission : MissionResult, MissionDiagnosis {};

/// The judge stage: the mission of the finished main run, from the reference run's time (leader alone,
/// sim/reference_run.hpp) and the source's reachability.
JudgedMission judge_mission(const Simulation& sim, double leader_alone_time, const Reachability& reach);

}  // namespace flockbox
