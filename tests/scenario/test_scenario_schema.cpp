#include "scenario/scenario_schema.hpp"

#include <gtest/gtest.h>

#include <set>
#include <sstream>

#include "scenario/scenario_loader.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

// Every optional section opened (empty), so the loader resolves all their defaults.
json every_section() {
  return json::parse(R"({
    "agents": {"count": 3, "initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0]]},
    "followers": {"d_star": 1.0}, "graph": {},
    "field": {}, "leader": {}, "safety": {}, "actuation": {}, "world": {}, "sensing": {}, "comm": {},
    "metrics": {}, "render": {}
  })");
}

json::json_pointer pointer(const std::string& dotted) {
  std::string p;
  std::stringstream in(dotted);
  for (std::string part; std::getline(in, part, '.');) p += "/" + part;
  return json::json_pointer(p);
}

void leaves(const json& j, const std::string& prefix, std::vector<std::string>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string path = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object() && !it->empty()) leaves(*it, path, out);
    else out.push_back(path);
  }
}

}  // namespace

TEST(ScenarioSchema, EveryKeyIsListedOnceWithTypeAndMeaning) {
  std::set<std::string> seen;
  for (const KeyDoc& d : scenario_key_docs()) {
    SCOPED_TRACE(d.key);
    EXPECT_TRUE(seen.insert(d.key).second) << "listed twice";
    EXPECT_FALSE(d.type.empty());
    EXPECT_FALSE(d.meaning.empty());
    EXPECT_FALSE(d.def.empty());
  }
  EXPECT_GT(seen.size(), 100u);
}

// The tables' defaults are the ones the loader resolves: a default written in one place.
TEST(ScenarioSchema, ListedDefaultsAreWhatTheLoaderResolves) {
  const Scenario s = load_scenario(every_section(), "schema-test");
  int compared = 0;
  for (const KeyDoc& d : scenario_key_docs()) {
    if (!d.applies.empty() || d.def == "required" || d.def == "auto" || d.def == "none") continue;
    if (!json::accept(d.def)) continue;  // described in words ("fit")
    const auto ptr = pointer(d.key);
    if (d.key == "agents.count" || d.key == "followers.d_star") continue;  // given by the test document
    SCOPED_TRACE(d.key);
    if (!s.json.contains(ptr)) {
      ADD_FAILURE() << "not in the resolved document";
      continue;
    }
    EXPECT_EQ(short_json(s.json[ptr]), d.def);
    ++compared;
  }
  EXPECT_GT(compared, 80);
}

// Nothing the loader resolves is missing from the tables (generator reports are outputs, not keys).
TEST(ScenarioSchema, EveryResolvedKeyHasARow) {
  std::set<std::string> listed;
  for (const KeyDoc& d : scenario_key_docs()) listed.insert(d.key);
  json doc = every_section();
  doc["field"] = {{"type", "log_cosh"}, {"eigenvalues", {1.0, 2.0}}};
  doc["agents"] = {{"count", 3}, {"random", {{"region", {0.0, 0.0, 4.0, 4.0}}}}};
  doc["world"] = {{"arena", {{"xmin", -20}, {"ymin", -20}, {"xmax", 20}, {"ymax", 20}}}};
  doc["sensing"] = {{"noise_seed", 5}};
  doc["safety"] = {{"flockbox", {{"robust", {{"noise_bound", 0.0}}}, {"braking", 1.0}, {"margin", 0.01}}}};
  const Scenario s = load_scenario(doc, "schema-test");
  std::vector<std::string> found;
  leaves(s.json, "", found);
  for (const std::string& k : found) EXPECT_TRUE(listed.count(k)) << k << " is resolved but has no row";
}

TEST(ScenarioSchema, OldSpellingsLoadAsTheNewKeyWithOneWarning) {
  ASSERT_FALSE(key_renames().empty());
  for (const KeyRename& rn : key_renames()) {
    SCOPED_TRACE(rn.old_key);
    json old_doc = every_section(), new_doc = every_section();
    set_dotted(old_doc, rn.old_key, json::parse(rn.example));
    set_dotted(new_doc, rn.new_key, json::parse(rn.example));
    const Scenario a = load_scenario(old_doc, "old.json");
    const Scenario b = load_scenario(new_doc, "new.json");
    EXPECT_EQ(a.json, b.json) << "read as the new key";
    ASSERT_EQ(a.deprecations.size(), 1u);
    EXPECT_NE(a.deprecations[0].find(rn.new_key), std::string::npos) << a.deprecations[0];
    EXPECT_TRUE(b.deprecations.empty());
    const auto w = scenario_warnings(a);
    EXPECT_NE(std::find(w.begin(), w.end(), a.deprecations[0]), w.end()) << "printed with the warnings";
    json both = old_doc;
    set_dotted(both, rn.new_key, json::parse(rn.example));
    EXPECT_THROW(load_scenario(both, "both.json"), ScenarioError);
  }
}

TEST(ScenarioSchema, ZeroBrakingAndMarginStillMeanAutoWithAWarning) {
  json doc = every_section();
  doc["safety"] = {{"braking", 0.0}, {"margin", 0.0}};
  const Scenario s = load_scenario(doc, "old.json");
  EXPECT_FALSE(s.safety.flockbox.braking.has_value());
  EXPECT_FALSE(s.safety.flockbox.margin.has_value());
  EXPECT_EQ(s.deprecations.size(), 2u);
}
