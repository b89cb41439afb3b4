#include "app/scenario_keys.hpp"

#include <algorithm>
#include <sstream>

#include "scenario/scenario_schema.hpp"

namespace flockbox {
namespace {

std::string pad(std::string s, std::size_t n) {
  if (s.size() < n) s.resize(n, ' ');
  return s;
}

bool kept(const ScenarioKey& k, const std::string& filter) {
  return filter.empty() || k.key.find(filter) != std::string::npos;
}

// The rule column: range or choices, then when the key is read.
std::string rule_of(const ScenarioKey& k) {
  std::string rule = k.rule;
  if (!k.applies.empty()) rule += std::string(rule.empty() ? "" : "; ") + "read when " + k.applies;
  return rule;
}

// Markdown cells: a '|' would end the cell.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

std::vector<ScenarioKey> scenario_keys() { return scenario_key_docs(); }

std::string format_scenario_keys(const std::vector<ScenarioKey>& keys, const std::string& filter) {
  std::size_t w = 3, wt = 4, wd = 7, wu = 4;
  for (const auto& k : keys) {
    w = std::max(w, k.key.size());
    wt = std::max(wt, k.type.size());
    wd = std::max(wd, std::min<std::size_t>(k.def.size(), 24));
    wu = std::max(wu, k.unit.size());
  }
  std::ostringstream o;
  o << pad("key", w) << "  " << pad("type", wt) << "  " << pad("default", wd) << "  " << pad("unit", wu)
    << "  rule; meaning\n";
  for (const auto& k : keys) {
    if (!kept(k, filter)) continue;
    const std::string rule = rule_of(k);
    o << pad(k.key, w) << "  " << pad(k.type, wt) << "  " << pad(k.def, wd) << "  " << pad(k.unit, wu) << "  "
      << rule << (rule.empty() ? "" : "; ") << k.meaning << "\n";
  }
  o << "world.clutter and world.map take the generator keys of docs/obstacles.md.\n"
    << "More on each key: docs/scenario-schema.md. Override any key with --set key=value.\n";
  return o.str();
}

std::string format_scenario_keys_markdown(const std::vector<ScenarioKey>& keys, const std::string& filter) {
  std::ostringstream o;
  o << "| key | type | default | unit | rule | meaning |\n| --- | --- | --- | --- | --- | --- |\n";
  for (const auto& k : keys) {
    if (!kept(k, filter)) continue;
    o << "| `" << k.key << "` | " << cell(k.type) << " | `" << cell(k.def) << "` | " << cell(k.unit) << " | "
      << cell(rule_of(k)) << " | " << cell(k.meaning) << " |\n";
  }
  return o.str();
}

}  // namespace flockbox
