#pragma once
// The one seed rule of every input (scenario files, --seed, --set seed=, sweep and eval seed lists):
// a seed is an integer in [0, 2^64 - 1]. Negative, too large or fractional values are errors, never
// wrapped or capped.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace flockbox {

/// The rule, as error messages quote it.
inline constexpr const char* kSeedRule = "a seed must be an integer in [0, 18446744073709551615] (2^64 - 1)";

/// The seed a JSON value holds, or nothing when it breaks the rule (3.0, -1, 2^64, "7", null).
std::optional<std::uint64_t> seed_from_json(const nlohmann::json& v);
/// The seed a decimal text holds (digits only, no sign, no spaces), or nothing.
std::optional<std::uint64_t> seed_from_text(std::string_view text);
/// seed_from_text or a ScenarioError "<what> = "<text>": <rule>".
std::uint64_t parse_seed_text(std::string_view text, const std::string& what);

}  // namespace flockbox
