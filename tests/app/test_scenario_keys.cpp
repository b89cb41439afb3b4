#include "app/scenario_keys.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <map>

#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"

using namespace flockbox;

namespace {
std::map<std::string, ScenarioKey> by_name() {
  std::map<std::string, ScenarioKey> m;
  for (const auto& k : scenario_keys()) m[k.key] = k;
  return m;
}
}  // namespace

TEST(ScenarioKeys, TypesDefaultsAndRulesComeFromTheKeyTables) {
  const auto keys = by_name();
  ASSERT_GT(keys.size(), 100u);
  ASSERT_TRUE(keys.count("dt"));
  EXPECT_EQ(keys.at("dt").type, "number");
  EXPECT_EQ(keys.at("dt").def, "0.01");
  EXPECT_EQ(keys.at("dt").unit, "s");
  EXPECT_NE(keys.at("dt").rule.find("[1e-06, 0.1]"), std::string::npos) << keys.at("dt").rule;
  EXPECT_EQ(keys.at("steps").type, "integer");
  EXPECT_EQ(keys.at("safety.filter").def, "\"off\"");
  EXPECT_NE(keys.at("safety.filter").rule.find("\"flockbox\""), std::string::npos);
  EXPECT_EQ(keys.at("followers.d_star").def, "required");
  EXPECT_EQ(keys.at("agents.random.region").def, "required");
  EXPECT_EQ(keys.at("safety.flockbox.margin").def, "auto");
  EXPECT_EQ(keys.at("actuation.exact_turn_rate").def, "auto");
  EXPECT_EQ(keys.at("actuation.friction").def, "0.3");
  EXPECT_EQ(keys.at("world.arena.wall_thickness").def, "0.2");
  EXPECT_EQ(keys.at("safety.liveness.right_of_way").def, "false");
  EXPECT_TRUE(keys.count("agents.random.upper_clearance")) << "the robust certificate's start assumption is a key";
  EXPECT_NE(keys.at("followers.K_f").applies.find("orientation_free"), std::string::npos);
  EXPECT_FALSE(keys.count("world")) << "a section with keys under it is not itself listed";
  EXPECT_FALSE(keys.count("safety.liveness.exact_turn_rate")) << "moved to actuation";
}

// docs/scenario-schema.md carries `flockbox keys --markdown` between its markers: every key printed is
// documented, with the same default as the code.
TEST(ScenarioKeys, TheDocsTableIsTheKeyTables) {
  std::ifstream in(fbtest::source_dir() / "docs/scenario-schema.md");
  ASSERT_TRUE(in) << "docs/scenario-schema.md";
  const std::string doc((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string begin = "<!-- keys:begin", end = "<!-- keys:end -->";
  const auto b = doc.find(begin), e = doc.find(end);
  ASSERT_NE(b, std::string::npos);
  ASSERT_NE(e, std::string::npos);
  const auto first = doc.find('\n', b) + 1;
  const std::string table = doc.substr(first, e - first);
  const std::string want = format_scenario_keys_markdown(scenario_keys());
  EXPECT_EQ(table, want) << "regenerate: ./build/flockbox keys --markdown, pasted between the markers";
}

// The table agrees with the loader: every key that always applies accepts its listed default, and a
// misspelt key is not listed.
TEST(ScenarioKeys, EveryListedDefaultLoads) {
  const auto base = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  for (const auto& k : scenario_keys()) {
    if (!k.applies.empty() || k.def == "required" || k.def == "none" || k.def == "auto") continue;
    if (!nlohmann::json::accept(k.def)) continue;  // a default described in words ("fit"): nothing to set
    SCOPED_TRACE(k.key + " = " + k.def);
    nlohmann::json doc = base;
    doc.erase("field");  // default.json gives the field by eigenvalues, which excludes field.H
    set_dotted(doc, k.key, nlohmann::json::parse(k.def));
    if (k.key == "agents.count") doc["agents"]["count"] = base["agents"]["count"];  // tied to the listed start
    EXPECT_NO_THROW(load_scenario(doc, "keys-test"));
  }
  const std::string table = format_scenario_keys(scenario_keys(), "safety.");
  EXPECT_NE(table.find("safety.d_r"), std::string::npos);
  EXPECT_EQ(table.find("agents.count"), std::string::npos);
}
