#pragma once
#include "safety/filter_types.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {
/// The safety layer's parameters for a scenario; `lipschitz` is the field's curvature bound A.
SafetyParams safety_params_of(const Scenario& s, double lipschitz);
}  // namespace flockbox
