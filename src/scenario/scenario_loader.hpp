#pragma once
// Scenario files (JSON, assets/scenarios/; schema in docs/scenario-schema.md). Validation happens
// here, at load: unknown keys, types and ranges are rejected with one line naming the file, the
// key, the value and the rule. Checks that need the field or the graph (initial connectivity,
// radius rule) run in validate_initial_conditions().
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenario/scenario.hpp"
#include "scenario/scenario_error.hpp"

namespace flockbox {

struct Reachability;

/// Scenario and sweep names name folders (renders/<name>) and reach ffmpeg's command line: 1 to 64
/// characters from [A-Za-z0-9_.-], not starting with '.' or '-'.
bool is_safe_name(const std::string& name);
inline constexpr const char* kNameRule =
    "must be 1 to 64 characters from [A-Za-z0-9_.-], not starting with '.' or '-' (it names the run folder)";

/// Parses a JSON file (bounded: scenario/json_input.hpp); a syntax error becomes a ScenarioError with line and column.
nlohmann::json read_scenario_json(const std::string& path);

/// Applies `key.sub=value` overrides (value parsed as JSON, else taken as a string).
void apply_overrides(nlohmann::json& doc, const std::vector<std::string>& assignments);
void set_dotted(nlohmann::json& doc, const std::string& dotted_key, const nlohmann::json& value);

/// Validates and resolves a scenario document (defaults filled in, random initial states drawn).
/// `source` names the file in messages.
Scenario load_scenario(const nlohmann::json& doc, const std::string& source);

/// Warnings the loader found (e.g. the radius rule does not hold); not errors. `reach`: the run's
/// source_reachability() when the caller has it (computed here only when needed otherwise).
std::vector<std::string> scenario_warnings(const Scenario& s, const Reachability* reach = nullptr);

/// Throws ScenarioError when `doc` is not a valid scenario (for sweeps: checked before any run).
void validate_scenario(const nlohmann::json& doc, const std::string& source = "<scenario>");

}  // namespace flockbox
