#pragma once
// Initial conditions the paper's theorems assume (Theorem thm:connectivity): bodies do not overlap,
// the initial graph is connected and the leader has a neighbour. Listed states are checked;
// random states are drawn from the scenario seed to meet them by construction.
#include <nlohmann/json.hpp>

#include "scenario/scenario.hpp"

namespace flockbox {

/// Fills s.initial (random_init) and checks overlap, connectivity, the leader's neighbour and, when
/// a filter is on, that every initial edge lies inside the band d_r < mu < r. Throws ScenarioError.
void resolve_initial_conditions(Scenario& s);

/// Adds obstacles from the "world.clutter" (seeded generators) and "world.map" (occupancy PNGs) specs as
/// read from the input (null: none), and writes each spec with its report into s.json["world"].
void add_generated_obstacles(Scenario& s, const nlohmann::json& clutter_spec, const nlohmann::json& map_spec);

/// Signed distance (m) from point p to an obstacle's surface (negative inside).
double distance_to_obstacle(const ObstacleDef& o, const Vec2& p);

}  // namespace flockbox
