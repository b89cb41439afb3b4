#include "scenario/cross_key_rules.hpp"

#include <gtest/gtest.h>

#include "scenario/scenario_loader.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

json minimal() {
  return json::parse(R"({
    "agents": {"count": 3, "initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0]]},
    "followers": {"d_star": 1.0}, "graph": {"r": 10.0}, "safety": {"filter": "flockbox", "d_r": 0.5}
  })");
}

std::string error_with(const std::string& key, const json& value) {
  json doc = minimal();
  set_dotted(doc, key, value);
  try {
    (void)load_scenario(doc, "rules.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

void expect_has(const std::string& message, const std::string& part) {
  EXPECT_NE(message.find(part), std::string::npos) << message;
}

}  // namespace

TEST(CrossKeyRules, TheBandRuleNamesTheKeyAndBothValues) {
  expect_has(error_with("graph.r", 0.8), "key 'graph.r' = 0.8: rule r > d* > d_r > 0 broken: r = 0.8 <= d* = 1");
  expect_has(error_with("safety.d_r", 1.5), "key 'safety.d_r' = 1.5: rule r > d* > d_r > 0 broken: d_r = 1.5 >= d* = 1");
  expect_has(error_with("safety.d_r", -1), "rule r > d* > d_r > 0 broken: d_r must be > 0");
  expect_has(error_with("graph.type", "complete"), "key 'safety.filter' = \"flockbox\": the CBF filter needs graph.type");
}

TEST(CrossKeyRules, TheInputBoxMustAdmitBraking) {
  expect_has(error_with("safety.a_min", 0.5), "key 'safety.a_min' = 0.5: need a_min < 0 < a_max");
  expect_has(error_with("safety.omega_max", -1), "need omega_min < 0 < omega_max");
  expect_has(error_with("safety.flockbox.braking", 3.0),
             "key 'safety.flockbox.braking' = 3.0: must be in (0, min(-a_min, a_max)] = (0, 2]");
  EXPECT_EQ(error_with("safety.flockbox.braking", 2.0), "");
}

TEST(CrossKeyRules, ObstacleRowsNeedRoomBetweenMarginAndRange) {
  json doc = minimal();
  doc["safety"]["obstacles"] = true;
  doc["safety"]["obstacle_margin"] = 3.0;
  try {
    (void)load_scenario(doc, "rules.json");
    FAIL() << "loaded";
  } catch (const ScenarioError& e) {
    expect_has(e.what(), "key 'safety.sensing_range' = 2.0: must be > safety.obstacle_margin");
  }
  doc["safety"]["obstacles"] = false;  // the rows are off: the margin is not used
  EXPECT_NO_THROW(load_scenario(doc, "rules.json"));
}

TEST(CrossKeyRules, NavigationStartsArenasAndRadios) {
  expect_has(error_with("safety.navigation.follow_distance", 0.9), "follow_distance");
  json doc = minimal();
  doc["world"] = {{"arena", {{"xmin", 5}, {"ymin", -5}, {"xmax", -5}, {"ymax", 5}}}};
  try {
    (void)load_scenario(doc, "rules.json");
    FAIL() << "loaded";
  } catch (const ScenarioError& e) {
    expect_has(e.what(), "key 'world.arena.xmax' = -5.0: arena needs xmax > xmin and ymax > ymin");
  }
  expect_has(error_with("comm.burst_loss", json{{"p_gb", 0.1}, {"p_bg", 0.0}}),
             "key 'comm.burst_loss.p_bg' = 0.0: must be > 0 when p_gb > 0");
  json fast = minimal();
  fast["agents"] = {{"count", 3}, {"random", {{"region", {0, 0, 4, 4}}, {"max_speed", 200.0}}}};
  try {
    (void)load_scenario(fast, "rules.json");
    FAIL() << "loaded";
  } catch (const ScenarioError& e) {
    expect_has(e.what(), "key 'agents.random.max_speed' = 200.0: max_speed*dt must be <= 1 m");
  }
}

// A noise bound that leaves no room in the band is refused at load naming the user's key and the room left
// (it was a message about meas_error from the filter's constructor, after load, so eval and sweep missed it).
TEST(CrossKeyRules, NoiseThatLeavesNoRoomInTheBandNamesTheKey) {
  const std::string e = error_with("sensing.noise_bound", 1e6);
  expect_has(e, "key 'sensing.noise_bound' = 1000000.0: the robust margins leave no room in the band");
  expect_has(e, "widen the band");
  json doc = minimal();
  doc["sensing"] = {{"noise_std", 0.01}};
  doc["safety"]["flockbox"] = {{"robust", {{"noise_std", 5.0}}}};
  try {
    (void)load_scenario(doc, "rules.json");
    FAIL() << "loaded";
  } catch (const ScenarioError& err) {
    expect_has(err.what(), "key 'safety.flockbox.robust.noise_std' = 5.0");
  }
  doc["safety"]["flockbox"]["robust"]["enabled"] = false;  // the exact filter assumes nothing
  EXPECT_NO_THROW(load_scenario(doc, "rules.json"));
}

// Bursts that lose (almost) everything pass no more than iid loss does (capped at 0.99 in all).
TEST(CrossKeyRules, TheRadiosTotalLossIsCapped) {
  expect_has(error_with("comm.burst_loss", json{{"p_gb", 1.0}, {"p_bg", 1e-9}}),
             "key 'comm.burst_loss.p_gb' = 1.0: the radio would lose 1 of all messages");
  expect_has(error_with("comm", json{{"loss", 0.99}, {"burst_loss", {{"p_gb", 0.5}, {"p_bg", 0.5}}}}), "would lose 0.995");
  EXPECT_EQ(error_with("comm.burst_loss", json{{"p_gb", 0.1}, {"p_bg", 0.3}}), "");
}

TEST(CrossKeyRules, TheRadiusRuleIsEnforcedOnlyWhenAskedFor) {
  json doc = minimal();
  doc["agents"]["radius"] = 0.3;  // A = 2 for H = I: the rule needs d_r >= 1.2
  EXPECT_NO_THROW(load_scenario(doc, "rules.json")) << "a warning only (scenario_warnings)";
  doc["safety"]["require_collision_free"] = true;
  try {
    (void)load_scenario(doc, "rules.json");
    FAIL() << "loaded";
  } catch (const ScenarioError& e) {
    expect_has(e.what(), "key 'safety.d_r' = 0.5: require_collision_free needs the radius rule d_r >= 2*radius*A = 1.2");
  }
}
