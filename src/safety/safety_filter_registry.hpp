#pragma once
// Safety filters by name (the registration list is safety_filters.def). Adding a filter: its own
// sources (a SafetyFilter and a factory) plus one line in safety_filters.def.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "safety/safety_filter.hpp"

namespace flockbox {

/// The registered names, in registration order ("off" first).
const std::vector<std::string>& safety_filter_names();
bool is_safety_filter(std::string_view name);
/// Builds the filter `name`. Throws std::invalid_argument naming the value and the registered names
/// for an unknown name; the filter's own constructor throws std::invalid_argument on bad parameters.
std::unique_ptr<SafetyFilter> make_safety_filter(std::string_view name, const SafetyFilterDef& def);

}  // namespace flockbox
