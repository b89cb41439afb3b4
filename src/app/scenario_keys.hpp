#pragma once
// `flockbox keys`: every scenario key with its type, default, unit, rule and meaning, printed from the
// key tables the loader reads through (scenario/scenario_schema.hpp), so the list cannot drift from it.
#include <string>
#include <vector>

#include "scenario/key_table.hpp"

namespace flockbox {

using ScenarioKey = KeyDoc;

/// The keys in document order (sections as the loader reads them).
std::vector<ScenarioKey> scenario_keys();

/// A plain-text table; `filter` keeps keys containing it (empty: all).
std::string format_scenario_keys(const std::vector<ScenarioKey>& keys, const std::string& filter = "");

/// The Markdown table docs/scenario-schema.md carries between its "keys" markers (a test compares them).
std::string format_scenario_keys_markdown(const std::vector<ScenarioKey>& keys, const std::string& filter = "");

}  // namespace flockbox
