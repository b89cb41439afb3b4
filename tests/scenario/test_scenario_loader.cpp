#include "scenario/scenario_loader.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "safety/safety_filter_registry.hpp"
#include "test_paths.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

json minimal() {
  return json::parse(R"({
    "name": "t", "steps": 10,
    "agents": {"count": 3, "radius": 0.05, "initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0]]},
    "followers": {"law": "orientation_based", "d_star": 1.0},
    "graph": {"type": "dynamic", "r": 10.0},
    "safety": {"filter": "off", "d_r": 0.5}
  })");
}

// The loader's message for `doc`, or "" if it loads.
std::string error_of(const json& doc) {
  try {
    (void)load_scenario(doc, "case.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expect_error(const json& doc, std::initializer_list<const char*> parts) {
  const std::string msg = error_of(doc);
  ASSERT_FALSE(msg.empty()) << "expected a ScenarioError";
  EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
  EXPECT_NE(msg.find("case.json"), std::string::npos) << msg;
  for (const char* p : parts) EXPECT_NE(msg.find(p), std::string::npos) << "missing '" << p << "' in: " << msg;
}

}  // namespace

TEST(ScenarioLoader, MinimalLoadsWithDefaults) {
  const Scenario s = load_scenario(minimal(), "case.json");
  EXPECT_EQ(s.n, 3);
  EXPECT_EQ(s.leader, 0);
  EXPECT_DOUBLE_EQ(s.dt, 0.01);
  EXPECT_EQ(s.initial.size(), 3u);
  // Defaults are written back into the resolved document.
  EXPECT_TRUE(s.json.contains("dt"));
  EXPECT_EQ(s.json["safety"]["filter"], "off");
}

TEST(ScenarioLoader, UnknownKeysAreErrorsNamingTheKey) {
  json d = minimal();
  d["safety"]["d_rr"] = 1;
  expect_error(d, {"safety.d_rr", "unknown key"});
  d = minimal();
  d["colour"] = "red";
  expect_error(d, {"colour"});
}

TEST(ScenarioLoader, RangeRulesNameKeyValueAndRule) {
  json d = minimal();
  d["safety"]["d_r"] = 12.0;
  expect_error(d, {"d_r", "12", "r > d* > d_r > 0"});
  d = minimal();
  d["graph"]["r"] = 0.8;
  expect_error(d, {"graph.r", "0.8", "r > d* > d_r > 0"});
  d = minimal();
  d["agents"]["radius"] = -1;
  expect_error(d, {"agents.radius", "-1", "> 0"});
  d = minimal();
  d["agents"]["count"] = 1;
  expect_error(d, {"agents.count", "n >= 2"});
  d = minimal();
  d["agents"]["leader"] = 5;
  expect_error(d, {"agents.leader", "5"});
  d = minimal();
  d["followers"]["k_fv"] = 0;
  expect_error(d, {"followers.k_fv", "> 0"});
  d = minimal();
  d["dt"] = "fast";
  expect_error(d, {"dt", "number"});
  d = minimal();
  d["safety"]["filter"] = "magic";
  expect_error(d, {"safety.filter", "magic", "one of"});
  // The list of valid names is the safety filter registry's.
  const std::string msg = error_of(d);
  for (const std::string& n : safety_filter_names()) EXPECT_NE(msg.find("\"" + n + "\""), std::string::npos) << n << ": " << msg;
  for (const std::string& n : safety_filter_names()) {
    d["safety"]["filter"] = n;
    EXPECT_EQ(error_of(d), "") << n;
  }
  // Obstacle rows need a sensing range beyond the margin.
  d = minimal();
  d["safety"]["obstacles"] = true;
  d["safety"]["sensing_range"] = 0.04;
  expect_error(d, {"safety.sensing_range", "0.04", "obstacle_margin"});
  d["safety"]["sensing_range"] = 1.0;
  d["safety"]["obstacle_margin"] = -0.1;
  expect_error(d, {"safety.obstacle_margin", "-0.1", ">= 0"});
}

TEST(ScenarioLoader, RejectsOverlapDisconnectionAndLonelyLeader) {
  json d = minimal();
  d["agents"]["initial"] = json::parse("[[0, 0, 0], [0.05, 0, 0], [1, 0, 0]]");
  expect_error(d, {"overlap", "agents 0 and 1"});
  d = minimal();
  d["agents"]["initial"] = json::parse("[[0, 0, 0], [1, 0, 0], [40, 0, 0]]");
  expect_error(d, {"components", "connected"});
  d = minimal();
  d["graph"]["r"] = 3.0;
  d["agents"]["initial"] = json::parse("[[0, 0, 0], [5, 0, 0], [6, 0, 0]]");
  d["agents"]["leader"] = 0;
  expect_error(d, {"components"});
}

TEST(ScenarioLoader, FilteredStartMustBeInsideTheBand) {
  json d = minimal();
  d["safety"]["filter"] = "flockbox";
  d["agents"]["initial"] = json::parse("[[0, 0, 0], [0.2, 0, 0], [1.2, 0, 0]]");  // mu_01 = 0.4 < d_r
  expect_error(d, {"d_r", "inside"});
}

TEST(ScenarioLoader, RadiusRuleWarnsOrFails) {
  json d = minimal();
  d["agents"]["radius"] = 0.2;  // needs d_r >= 2 * 0.2 * 2 = 0.8 > 0.5
  d["agents"]["initial"] = json::parse("[[0, 0, 0], [1, 0, 0], [2, 0, 0]]");
  const Scenario s = load_scenario(d, "case.json");
  const auto w = scenario_warnings(s);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("0.8"), std::string::npos) << w[0];
  d["safety"]["require_collision_free"] = true;
  expect_error(d, {"require_collision_free", "0.8"});
}

TEST(ScenarioLoader, RandomStartsAreSeededConnectedAndValid) {
  json d = minimal();
  d["agents"].erase("initial");
  d["agents"]["count"] = 20;
  d["agents"]["random"] = json::parse(R"({"region": [-5, -5, 5, 5], "min_gap": 0.1})");
  d["safety"]["filter"] = "flockbox";
  for (int seed = 0; seed < 20; ++seed) {
    d["seed"] = seed;
    const Scenario a = load_scenario(d, "case.json");  // throws if not connected / overlapping / outside band
    const Scenario b = load_scenario(d, "case.json");
    ASSERT_EQ(a.initial.size(), 20u);
    for (int i = 0; i < 20; ++i) EXPECT_EQ(a.initial[i].p, b.initial[i].p);
  }
  d["seed"] = 1;
  const Scenario s1 = load_scenario(d, "case.json");
  d["seed"] = 2;
  const Scenario s2 = load_scenario(d, "case.json");
  EXPECT_NE(s1.initial[3].p, s2.initial[3].p);
}

TEST(ScenarioLoader, SyntaxErrorsAndOverrides) {
  const auto dir = fbtest::scratch_dir("loader");
  std::ofstream(dir / "bad.json") << "{\"name\": \"x\",, }";
  try {
    (void)read_scenario_json((dir / "bad.json").string());
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("syntax error"), std::string::npos) << e.what();
  }
  json d = minimal();
  apply_overrides(d, {"safety.filter=paper", "graph.r=8", "seed=4"});
  EXPECT_EQ(d["safety"]["filter"], "paper");
  EXPECT_EQ(d["graph"]["r"], 8);
  EXPECT_THROW(apply_overrides(d, {"noequals"}), ScenarioError);
}

TEST(ScenarioLoader, ShippedScenariosLoad) {
  int count = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(fbtest::source_dir() / "assets" / "scenarios")) {
    if (e.path().extension() != ".json") continue;
    SCOPED_TRACE(e.path().string());
    EXPECT_NO_THROW((void)load_scenario(read_scenario_json(e.path().string()), e.path().string()));
    ++count;
  }
  EXPECT_GE(count, 1);
}
