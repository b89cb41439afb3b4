#pragma once
// The mission, defined once: the leader reaches the source, the followers arrive with it as a flock,
// no two bodies touch, and no initial edge breaks (docs/mission.md says why each part is defined so).
// Evaluated after a run from RunStats, the world's contacts and the last step's data; written to
// summary.json under "mission" (sim/run_summary.hpp) and read by `flockbox eval`.
#include "scenario/scenario.hpp"

namespace flockbox {

class Simulation;

/// Tolerances of the mission parts.
struct MissionDef {
  double flock_tolerance = 0.25;  ///< law_flocked: a follower's flocking error ≤ this · d* (dimensionless)
  /// flocked: every follower within gather_factor·(1 + √n)·d* of the leader in gradient space (dimensionless;
  /// (1 + √n)·d* is a hexagonal lattice of n agents at spacing d* with the leader on its rim, plus one spacing).
  double gather_factor = 1.0;
};
MissionDef DefaultMissionDef();

struct MissionResult {
  bool reached = false;         ///< leader within source_tolerance at some time and at the end
  bool flocked = false;         ///< at the end: graph connected, every follower has a neighbour and is gathered
  bool law_flocked = false;     ///< at the end: every follower's own law error ≤ tol·d*, graph connected (diagnostic)
  bool collision_free = false;  ///< no Box2D agent–agent contact and no step with μ ≤ d_r
  bool connected = false;       ///< no initial edge left the band (either edge), graph never disconnected
  bool success = false;         ///< all four
  bool deadlock = false;        ///< not at the source at the end and the leader stalled (docs/mission.md)
  double time_to_source = -1.0;     ///< s, first time within tolerance; −1: never
  double leader_alone_time = -1.0;  ///< s, the same leader start with no followers and no filter; −1: never
  double time_ratio = -1.0;         ///< time_to_source / leader_alone_time; −1 when either is missing
  double final_flock_error = 0.0;   ///< max over followers at the end (signal/m)
  int followers_not_flocked = 0;    ///< at the end: not gathered or without a neighbour
  int followers_law_not_flocked = 0;///< at the end: law error above tolerance or without a neighbour
  double gather_radius = 0.0;       ///< (1 + √n)·d*·gather_factor (signal/m)
  double final_spread = 0.0;        ///< max over followers of ‖∇J_i − ∇J_leader‖ at the end (signal/m)
  double leader_progress_end = 0.0; ///< m, decrease of the leader's distance over the final window
};

/// The mission of a finished run. `leader_alone_time` from the reference run (sim/reference_run.hpp).
MissionResult evaluate_mission(const Simulation& sim, double leader_alone_time, const MissionDef& def = DefaultMissionDef());

}  // namespace flockbox
