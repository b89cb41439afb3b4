#pragma once
// The scenario's key tables (docs/scenario-schema.md): one KeyTable per JSON section, each bound to the
// members of the struct that section fills (Scenario for the run, agents, laws, graph and metrics; the
// components' own Def structs for the rest). A key is added by adding its row here and using its member.
#include <vector>

#include "scenario/key_table.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {

// One table per section, named by its dotted path. Tables read from the same object share it
// (the agents and leader gains are members of Scenario; the actuation keys split between WorldDef and Scenario).
const KeyTable<Scenario>& root_keys();              ///< "" (name, seed, dt, steps, ...)
const KeyTable<FieldSpec>& field_keys();            ///< "field"
const KeyTable<Scenario>& agents_keys();            ///< "agents"
const KeyTable<RandomInitSpec>& random_start_keys();///< "agents.random"
const KeyTable<Scenario>& leader_keys();            ///< "leader"
const KeyTable<Scenario>& followers_keys();         ///< "followers"
const KeyTable<Scenario>& graph_keys();             ///< "graph"
const KeyTable<SafetySpec>& safety_keys();          ///< "safety"
const KeyTable<LivenessOptions>& liveness_keys();  ///< "safety.liveness" (the nominal additions' switches)
const KeyTable<SafetySpec::Flockbox>& flockbox_keys();  ///< "safety.flockbox" (the flockbox filter's options)
const KeyTable<SafetySpec::Flockbox::Robust>& robust_keys();  ///< "safety.flockbox.robust"
const KeyTable<NavigationOptions>& navigation_keys();   ///< "safety.navigation" (boundary following)
const KeyTable<CorridorOptions>& corridor_keys();   ///< "safety.navigation" (right_of_way's corridor)
const KeyTable<TrailOptions>& trail_keys();         ///< "safety.trail" (trail_following)
const KeyTable<SqueezeOptions>& squeeze_keys();     ///< "safety.squeeze" (squeeze)
const KeyTable<RoutingOptions>& routing_keys();     ///< "safety.routing" (routed_pulls)
const KeyTable<BacktrackOptions>& backtrack_keys(); ///< "safety.backtrack" (leader_backtrack)
const KeyTable<WorldDef>& actuation_world_keys();   ///< "actuation" (the Box2D world's)
const KeyTable<Scenario>& actuation_keys();         ///< "actuation" (the nominal law's and auto ones)
const KeyTable<Scenario>& world_keys();             ///< "world" (obstacles, clutter, map)
const KeyTable<ArenaDef>& arena_keys();             ///< "world.arena"
const KeyTable<GradientNoiseDef>& sensing_keys();   ///< "sensing"
const KeyTable<Scenario>& sensing_seed_keys();      ///< "sensing" (noise_seed)
const KeyTable<CommDef>& comm_keys();               ///< "comm"
const KeyTable<CommDef>& burst_loss_keys();         ///< "comm.burst_loss"
const KeyTable<Scenario>& metrics_keys();           ///< "metrics"
const KeyTable<RenderSpec>& render_keys();          ///< "render"

/// Every key of every table, in document order, with the defaults of default-constructed Defs.
std::vector<KeyDoc> scenario_key_docs();

/// An old spelling that still loads for one release: `old_key` is read as `new_key` with a one-line warning.
struct KeyRename {
  const char* old_key;
  const char* new_key;
  const char* why;      ///< why it moved (in the warning)
  const char* example;  ///< a valid value, as JSON (tests load both spellings with it)
};
const std::vector<KeyRename>& key_renames();

}  // namespace flockbox
