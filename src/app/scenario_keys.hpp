#pragma once
// `flockbox keys`: every scenario key with its type, default and rule, asked of the loader itself
// (load_scenario) instead of a second hand-written list: a few probe documents (one per branch,
// e.g. each flocking law) are loaded, their resolved documents name the keys and defaults, and
// out-of-range values make the loader state each key's rule in its own words.
#include <string>
#include <vector>

namespace flockbox {

struct ScenarioKey {
  std::string key;      ///< dotted path, e.g. "safety.d_r"
  std::string type;     ///< number, integer, string, boolean, array, object
  std::string def;      ///< default as JSON, "required", or "none" (absent unless given)
  std::string rule;     ///< the loader's rules for this key ("; "-joined), may be empty
  std::string applies;  ///< when the key is read, e.g. "followers.law = \"orientation_free\""; empty: always
};

/// The keys in document order (sections as the loader resolves them).
std::vector<ScenarioKey> scenario_keys();

/// A plain-text table; `filter` keeps keys containing it (empty: all).
std::string format_scenario_keys(const std::vector<ScenarioKey>& keys, const std::string& filter = "");

}  // namespace flockbox
