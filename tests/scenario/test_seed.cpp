#include "scenario/seed.hpp"

#include <gtest/gtest.h>

#include <string>

#include "scenario/scenario_error.hpp"
#include "scenario/scenario_family.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

using nlohmann::json;
constexpr std::uint64_t kMax = 18446744073709551615ull;

TEST(Seed, JsonValuesFollowTheOneRule) {
  EXPECT_EQ(seed_from_json(json::parse("0")), 0u);
  EXPECT_EQ(seed_from_json(json::parse("7")), 7u);
  EXPECT_EQ(seed_from_json(json::parse("18446744073709551615")), kMax);
  for (const char* bad : {"-1", "18446744073709551616", "1e30", "1.5", "3.0", "\"7\"", "null", "true", "[1]"})
    EXPECT_FALSE(seed_from_json(json::parse(bad))) << bad;
}

TEST(Seed, TextFollowsTheOneRule) {
  EXPECT_EQ(seed_from_text("0"), 0u);
  EXPECT_EQ(seed_from_text("18446744073709551615"), kMax);
  for (const char* bad : {"", "-1", "+1", " 1", "1 ", "18446744073709551616", "99999999999999999999999", "1.5",
                          "1e3", "0x10", "abc"})
    EXPECT_FALSE(seed_from_text(bad)) << bad;
  try {
    parse_seed_text("-1", "key '--seed'");
    FAIL() << "no error for -1";
  } catch (const ScenarioError& e) {
    EXPECT_STREQ(e.what(), (std::string("key '--seed' = \"-1\": ") + kSeedRule).c_str());
  }
}

// The scenario's seed key and an eval seed list use the same rule, with the value in the message.
TEST(Seed, ScenarioKeyAndSeedListsRefuseWhatTheRuleRefuses) {
  const json base = json::parse(R"({"name": "s", "steps": 5,
    "agents": {"count": 2, "radius": 0.05, "initial": [[1, 0, 0], [2, 0, 0]]},
    "followers": {"law": "orientation_based", "d_star": 1.0},
    "graph": {"type": "dynamic", "r": 10.0}, "safety": {"d_r": 0.5}})");
  for (const char* bad : {"-1", "18446744073709551616", "1.5"}) {
    json doc = base;
    doc["seed"] = json::parse(bad);
    try {
      load_scenario(doc, "s.json");
      ADD_FAILURE() << "seed " << bad << " accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(kSeedRule), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("'seed'"), std::string::npos) << e.what();
    }
  }
  json doc = base;
  doc["seed"] = kMax;
  EXPECT_EQ(load_scenario(doc, "s.json").seed, kMax);

  const auto top = parse_seed_list("18446744073709551614-18446744073709551615", "--seeds");
  EXPECT_EQ(top, (std::vector<std::uint64_t>{kMax - 1, kMax}));  // the last seed, and the loop stops there
  for (const char* bad : {"-1", "18446744073709551616", "1.5", "1--3"}) {
    try {
      parse_seed_list(bad, "--seeds");
      ADD_FAILURE() << "seed list " << bad << " accepted";
    } catch (const ScenarioError& e) {
      EXPECT_NE(std::string(e.what()).find(kSeedRule), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace flockbox
