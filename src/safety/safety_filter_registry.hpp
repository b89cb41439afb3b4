#pragma once
// Safety filters by name (the registration list is safety_filters.def). Adding a filter: its own
// sources (a SafetyFilter and a factory) plus one line in safety_filters.def.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "safety/safety_filter.hpp"

namespace flockbox {

/// What the layers above ask of a filter, so that none of them compares filter names (safety_filters.def).
struct SafetyFilterTraits {
  bool filters;           ///< false: the nominal law reaches the actuators unchanged (off); the implicit speeds are solved
  bool certified;         ///< the band certificate of docs/safety.md, robust margins and the R5 room (flockbox)
  bool liveness_nominal;  ///< runs flockbox mode's nominal behaviour list (safety.liveness)
  bool exact_turn_rate;   ///< the default of the scenario key exact_turn_rate
  bool reports_gamma;     ///< reports the paper's per-edge γ*_ij (paper)
  const char* label;      ///< for titles and plot labels ("" when off)
};

/// The registered names, in registration order ("off" first).
const std::vector<std::string>& safety_filter_names();
bool is_safety_filter(std::string_view name);
/// The traits of `name`; throws std::invalid_argument as make_safety_filter for an unknown name.
const SafetyFilterTraits& safety_filter_traits(std::string_view name);
/// Builds the filter `name`. Throws std::invalid_argument naming the value and the registered names
/// for an unknown name; the filter's own constructor throws std::invalid_argument on bad parameters.
std::unique_ptr<SafetyFilter> make_safety_filter(std::string_view name, const SafetyFilterDef& def);

}  // namespace flockbox
