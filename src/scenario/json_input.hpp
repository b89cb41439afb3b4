#pragma once
// Bounded JSON input for scenario files, sweep specs and --set values. The limits are checked while
// parsing, before any deep or large value is built: nlohmann's DOM parser alone accepts any depth
// (200 000 nested objects overflow the stack later) and lets a duplicate key silently win.
// Every rejection is one line: "<source>: key 'a.b[2]' = <value>: <rule>". Limits: docs/scenario-schema.md.
#include <cstddef>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace flockbox {

struct JsonInputLimits {
  std::uintmax_t max_file_bytes = 4u << 20;  ///< 4 MiB: the largest shipped scenario is a few kB
  int max_depth = 16;                        ///< nested objects/arrays (a sweep spec with corridor walls needs 9)
  std::size_t max_array_length = 100000;     ///< elements in one array (agents.count ≤ 100 000)
  std::size_t max_string_bytes = 65536;      ///< one string (names, paths, descriptions)
};
JsonInputLimits DefaultJsonInputLimits();

/// The text of a regular file of at most `limits.max_file_bytes`; `what` names it in messages
/// ("scenario file", "sweep spec"). Throws ScenarioError.
std::string read_json_file_text(const std::string& path, const std::string& what,
                                const JsonInputLimits& limits = DefaultJsonInputLimits());

/// Parses `text` under the limits; duplicate keys, numbers outside double range, depth, length and
/// syntax errors throw ScenarioError naming `source` and the key path.
nlohmann::json parse_json_bounded(const std::string& text, const std::string& source,
                                  const JsonInputLimits& limits = DefaultJsonInputLimits());
/// The same, keeping key order (sweep axes are in file order).
nlohmann::ordered_json parse_ordered_json_bounded(const std::string& text, const std::string& source,
                                                  const JsonInputLimits& limits = DefaultJsonInputLimits());

}  // namespace flockbox
