#pragma once
#include "safety/filter_types.hpp"
#include "safety/safety_stage.hpp"
#include "scenario/scenario.hpp"
#include "sim/comm_channel.hpp"

namespace flockbox {
/// The safety layer's parameters for a scenario. `lipschitz` and `curvature_lower` are the field's
/// curvature bounds A and B (−A·I ≤ ∇²J ≤ −B·I); only the quadratic field has an affine gradient.
SafetyParams safety_params_of(const Scenario& s, double lipschitz, double curvature_lower);
/// The safety stage of a scenario: filter name, parameters, QP backend, n and the obstacle rows.
SafetyStageDef safety_stage_def_of(const Scenario& s, double lipschitz, double curvature_lower);
/// The flockbox filter's robust margins from the declared models (or safety.robust's bounds):
/// E = ε + β + kσ, one-sided rows when the radio is not ideal (docs/safety.md §Robust margins).
void apply_robust_margins(const Scenario& s, SafetyParams& p);
/// Force mode's exact turn rate (actuation.exact_turn_rate); auto: on with the flockbox filter.
bool exact_turn_rate_of(const Scenario& s);
}  // namespace flockbox
