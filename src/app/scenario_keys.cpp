#include "app/scenario_keys.hpp"

#include <algorithm>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "scenario/json_reader.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

using nlohmann::json;

// The smallest valid document that opens every optional section (so its defaults get resolved)
// and sets only what is required: five agents one metre apart, d*.
json base_probe() {
  return json::parse(R"({
    "agents": {"initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0], [4, 0, 0], [5, 0, 0]]},
    "followers": {"d_star": 1.0},
    "field": {}, "leader": {}, "graph": {}, "safety": {}, "actuation": {}, "sensing": {}, "metrics": {},
    "world": {}, "render": {}, "comm": {}
  })");
}

struct Variant {
  std::string applies;
  json patch;  ///< merged into the base probe (null removes)
};

// One probe per branch of the loader that reads keys the base probe does not.
std::vector<Variant> variants() {
  return {
      {"field.type = \"log_cosh\"", {{"field", {{"type", "log_cosh"}}}}},
      {"field.eigenvalues given instead of field.H", {{"field", {{"eigenvalues", {1.0, 2.0}}}}}},
      {"followers.law = \"orientation_free\"", {{"followers", {{"law", "orientation_free"}, {"d_star", 1.0}}}}},
      {"agents.random instead of agents.initial",
       {{"agents", {{"initial", nullptr}, {"random", {{"region", {0.0, 0.0, 4.0, 4.0}}}}}}}},
      {"world.arena given", {{"world", {{"arena", {{"xmin", -20.0}, {"ymin", -20.0}, {"xmax", 20.0}, {"ymax", 20.0}}}}}}},
      {"world.obstacles given", {{"world", {{"obstacles", json::array()}}}}},
      {"sensing.noise_seed given (absent: the noise follows the run's seed)", {{"sensing", {{"noise_seed", 7}}}}},
      {"comm.burst_loss given (a Gilbert-Elliott channel per directed link)", {{"comm", {{"burst_loss", json::object()}}}}},
      {"safety.robust given (flockbox filter; a bound given replaces the declared sensing.* one)",
       {{"safety", {{"robust", {{"noise_bound", 0.0}, {"bias_bound", 0.0}, {"noise_std", 0.0}}}}}}},
  };
}

std::string type_of(const json& v) {
  if (v.is_boolean()) return "boolean";
  if (v.is_number_integer()) return "integer";
  if (v.is_number()) return "number";
  if (v.is_string()) return "string";
  if (v.is_array()) return "array";
  if (v.is_object()) return "object";
  return "any";
}

json::json_pointer pointer(const std::string& dotted) {
  std::string p;
  std::stringstream in(dotted);
  for (std::string part; std::getline(in, part, '.');) p += "/" + part;
  return json::json_pointer(p);
}

// Leaves of a resolved document as dotted paths (objects are walked, arrays and scalars are leaves;
// generator reports are outputs, not keys).
void leaves(const json& j, const std::string& prefix, std::vector<std::pair<std::string, json>>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (it.key() == "report") continue;
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object() && !it->empty()) leaves(*it, path, out);
    else out.emplace_back(path, *it);
  }
}

// The loader's message for `doc`, or "" when it loads.
std::string load_error(const json& doc) {
  try {
    (void)load_scenario(doc, "keys");
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

// The rule in "...key '<path>' = <value>: <rule>", or "" when the message is about another key.
std::string rule_for(const std::string& message, const std::string& path, const json& value) {
  const std::string head = "key '" + path + "' = " + short_json(value) + ": ";
  const auto at = message.find(head);
  if (at == std::string::npos) return "";
  std::string rule = message.substr(at + head.size());
  // "rule r > d* > d_r > 0 broken: d_r = 1e+09 >= d* = 1": the rule, not the probe's numbers.
  if (rule.rfind("rule ", 0) == 0 && rule.find(" broken") != std::string::npos) rule.resize(rule.find(" broken"));
  return rule;
}

std::vector<json> bad_values(const json& def) {
  if (def.is_boolean()) return {json("x")};
  if (def.is_number_integer()) return {json(-1000000000), json(-1), json(0), json(1000000000), json(0.5)};
  if (def.is_number()) return {json(-1e9), json(-1.0), json(0.0), json(1e9)};
  if (def.is_string()) return {json("?"), json(""), json("a/b")};
  if (def.is_array()) return {json("x"), json::array()};
  return {};
}

}  // namespace

std::vector<ScenarioKey> scenario_keys() {
  std::vector<ScenarioKey> keys;
  std::map<std::string, std::size_t> index;
  struct Probe {
    json doc;
    std::string applies;
  };
  std::vector<Probe> probes{{base_probe(), ""}};
  for (const auto& v : variants()) {
    json doc = base_probe();
    doc.merge_patch(v.patch);
    probes.push_back({doc, v.applies});
  }
  for (const Probe& probe : probes) {
    const Scenario s = load_scenario(probe.doc, "keys");
    std::vector<std::pair<std::string, json>> found;
    leaves(s.json, "", found);
    for (const auto& [path, value] : found) {
      if (index.count(path)) continue;
      ScenarioKey k;
      k.key = path;
      k.type = type_of(value);
      k.applies = probe.applies;
      const auto ptr = pointer(path);
      json def = value;
      if (probe.doc.contains(ptr)) {
        // Set by the probe: the default is what the loader resolves without it, if it can.
        json without = probe.doc;
        without[ptr.parent_pointer()].erase(ptr.back());
        const std::string err = load_error(without);
        if (!err.empty()) {
          k.def = "required";
        } else {
          const Scenario d = load_scenario(without, "keys");
          k.def = d.json.contains(ptr) ? short_json(d.json[ptr]) : "none";
        }
      } else {
        k.def = short_json(def);
      }
      std::vector<std::string> rules;
      for (const json& bad : bad_values(value)) {
        json doc = probe.doc;
        doc[ptr] = bad;
        const std::string r = rule_for(load_error(doc), path, bad);
        if (!r.empty() && std::find(rules.begin(), rules.end(), r) == rules.end()) rules.push_back(r);
      }
      for (const auto& r : rules) k.rule += (k.rule.empty() ? "" : "; ") + r;
      index[path] = keys.size();
      keys.push_back(k);
    }
  }
  // An empty section that the probes open (e.g. "world") is not a key when keys exist under it.
  std::erase_if(keys, [&](const ScenarioKey& k) {
    return k.type == "object" && std::any_of(keys.begin(), keys.end(), [&](const ScenarioKey& o) {
             return o.key.rfind(k.key + ".", 0) == 0;
           });
  });
  std::sort(keys.begin(), keys.end(), [](const ScenarioKey& a, const ScenarioKey& b) { return a.key < b.key; });
  return keys;
}

std::string format_scenario_keys(const std::vector<ScenarioKey>& keys, const std::string& filter) {
  std::size_t w = 3, wt = 4, wd = 7;
  for (const auto& k : keys) {
    w = std::max(w, k.key.size());
    wt = std::max(wt, k.type.size());
    wd = std::max(wd, std::min<std::size_t>(k.def.size(), 24));
  }
  auto pad = [](std::string s, std::size_t n) {
    if (s.size() < n) s.resize(n, ' ');
    return s;
  };
  std::ostringstream o;
  o << pad("key", w) << "  " << pad("type", wt) << "  " << pad("default", wd) << "  rule (from the loader)\n";
  for (const auto& k : keys) {
    if (!filter.empty() && k.key.find(filter) == std::string::npos) continue;
    std::string rule = k.rule;
    if (!k.applies.empty()) rule += std::string(rule.empty() ? "" : "; ") + "read when " + k.applies;
    o << pad(k.key, w) << "  " << pad(k.type, wt) << "  " << pad(k.def, wd) << "  " << rule << "\n";
  }
  o << "world.clutter and world.map take the generator keys of docs/obstacles.md, render those of docs/rendering.md.\n"
    << "Units and meaning: docs/scenario-schema.md. Override any key with --set key=value.\n";
  return o.str();
}

}  // namespace flockbox
