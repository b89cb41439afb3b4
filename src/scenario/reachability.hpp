#pragma once
// Can one disc of the agents' radius get from a start to the source at all? Found on an occupancy grid
// rasterised from the scenario's obstacles (clutter, maps, listed obstacles, arena): a cell is free when the
// disc centred there overlaps no obstacle (touching is allowed), and free cells connect 4-way. A run whose
// source is unreachable is no test of a controller (docs/mission.md, mission.unreachable).
#include <span>

#include "core/math_types.hpp"
#include "world/world_defs.hpp"

namespace flockbox {

struct Scenario;

struct ReachabilityDef {
  double cell = 0.0;            ///< m, grid cell; 0 = radius / 2
  long max_cells = 4'000'000;   ///< larger grids are not searched (decided = false)
};

struct Reachability {
  bool decided = false;    ///< false: grid too large, or start/goal not representable
  bool reachable = true;   ///< meaningful when decided
  long free_cells = 0;
  double cell = 0.0;       ///< m
};

/// Whether a disc of `radius` can move from `start` to within `tolerance` of `goal`. Outside the arena (when
/// enabled) nothing is free; without an arena the grid is the obstacles' bounding box plus a free ring.
Reachability disc_reachable(std::span<const ObstacleDef> obstacles, const ArenaDef& arena, double radius,
                            const Vec2& start, const Vec2& goal, double tolerance,
                            const ReachabilityDef& def = ReachabilityDef{});

/// The source's reachability from the leader's start (a disc of the agents' radius, within
/// source_tolerance): computed once per run, read by the warnings and by the mission diagnosis.
Reachability source_reachability(const Scenario& s);

}  // namespace flockbox
