#include "app/scenario_keys.hpp"

#include <gtest/gtest.h>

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

TEST(ScenarioKeys, TypesDefaultsAndRulesComeFromTheLoader) {
  const auto keys = by_name();
  ASSERT_GT(keys.size(), 60u);
  ASSERT_TRUE(keys.count("dt"));
  EXPECT_EQ(keys.at("dt").type, "number");
  EXPECT_EQ(keys.at("dt").def, "0.01");
  EXPECT_NE(keys.at("dt").rule.find("[1e-06, 0.1]"), std::string::npos) << keys.at("dt").rule;
  EXPECT_EQ(keys.at("steps").type, "integer");
  EXPECT_EQ(keys.at("safety.filter").def, "\"off\"");
  EXPECT_NE(keys.at("safety.filter").rule.find("\"flockbox\""), std::string::npos);
  EXPECT_EQ(keys.at("followers.d_star").def, "required");
  EXPECT_EQ(keys.at("agents.random.region").def, "required");
  EXPECT_NE(keys.at("followers.K_f").applies.find("orientation_free"), std::string::npos);
  EXPECT_NE(keys.at("safety.d_r").rule.find("rule r > d* > d_r > 0"), std::string::npos) << keys.at("safety.d_r").rule;
  EXPECT_EQ(keys.at("safety.d_r").rule.find("1e+09"), std::string::npos) << "the probe's numbers stay out";
  EXPECT_FALSE(keys.count("world")) << "a section with keys under it is not itself listed";
}

// The table agrees with the loader: every key that always applies accepts its listed default, and a
// misspelt key is not listed.
TEST(ScenarioKeys, EveryListedDefaultLoads) {
  const auto base = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  for (const auto& k : scenario_keys()) {
    if (!k.applies.empty() || k.def == "required" || k.def == "none") continue;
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
