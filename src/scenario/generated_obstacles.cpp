#include "scenario/initial_conditions.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {

void add_generated_obstacles(Scenario& s, const nlohmann::json& clutter_spec) {
  if (!clutter_spec.is_null())
    throw ScenarioError(s.source_file + ": key 'world.clutter': clutter generators are not wired in yet");
  if (s.json.contains("world") && s.json["world"].contains("map"))
    throw ScenarioError(s.source_file + ": key 'world.map': occupancy maps are not wired in yet");
}

}  // namespace flockbox
