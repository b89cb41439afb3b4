#pragma once
// The scenario rules that span keys (docs/scenario-schema.md, "Checks at load"): each is checked once,
// after every section is read, and fails through the root reader naming the key, the value and the rule.
#include "scenario/json_reader.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {

/// r > d* > d_r > 0 (dynamic graph or a filter) and a filter needs the dynamic graph.
void check_band_rule(const Scenario& s, JsonReader& root);
/// a_min < 0 < a_max, omega_min < 0 < omega_max, braking in (0, min(-a_min, a_max)].
void check_input_box(const Scenario& s, JsonReader& root);
/// With safety.obstacles: obstacle_margin >= 0 and sensing_range > obstacle_margin.
void check_obstacle_rows(const Scenario& s, JsonReader& root);
/// safety.navigation: follow_distance < hit_range and the rest of NavigationOptions' own rule.
void check_navigation(const Scenario& s, JsonReader& root);
/// safety.backtrack: stretch in (0, 0.5), release in [stretch, 1) (leader_backtrack's validate, at load).
void check_backtrack(const Scenario& s, JsonReader& root);
/// Starts within Box2D's per-step cap (agents.random.max_speed * dt), an arena with max > min, and a
/// burst-loss chain that can leave its bad state.
void check_start_arena_radio(const Scenario& s, JsonReader& root);

/// The flockbox filter's robust margins leave room in the band: r - d_r - 2 delta - 6E > 0 (names the user's key).
void check_robust_room(const Scenario& s, JsonReader& root);

/// With safety.require_collision_free: the radius rule d_r >= 2 radius A (A: the field's curvature bound).
void check_radius_rule(const Scenario& s, JsonReader& root);

/// sensing.gate needs Gaussian noise (an assumed sigma > 0): the gate's reference is certified in sigma.
void check_gate(const Scenario& s, JsonReader& root);

/// sensing.run_risk set: safety.flockbox.robust.gaussian_k := sqrt(2 ln(N / risk)), N the run's readings
/// (eq. T2), also in the resolved document. A given gaussian_k (in `doc`) that differs is an error.
void resolve_run_risk(Scenario& s, const nlohmann::json& doc, JsonReader& root);

/// Every rule above, in that order.
void check_cross_key_rules(const Scenario& s, JsonReader& root);

}  // namespace flockbox
