#pragma once
#include <memory>

#include "field/signal_field.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {
/// Builds the field a scenario names.
std::unique_ptr<SignalField> make_field(const FieldSpec& spec);
}  // namespace flockbox
