#pragma once
#include "safety/filter_types.hpp"
#include "safety/safety_stage.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {
/// The safety layer's parameters for a scenario. `lipschitz` and `curvature_lower` are the field's
/// curvature bounds A and B (−A·I ≤ ∇²J ≤ −B·I); only the quadratic field has an affine gradient.
SafetyParams safety_params_of(const Scenario& s, double lipschitz, double curvature_lower);
/// The safety stage of a scenario: filter name, parameters, QP backend, n and the obstacle rows.
SafetyStageDef safety_stage_def_of(const Scenario& s, double lipschitz, double curvature_lower);
}  // namespace flockbox
