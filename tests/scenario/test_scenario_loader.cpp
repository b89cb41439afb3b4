#include "scenario/scenario_loader.hpp"

#include <gtest/gtest.h>

#include <tuple>

#include <fstream>

#include "field/gradient_sensor.hpp"
#include "field/signal_field.hpp"
#include "safety/safety_filter_registry.hpp"
#include "scenario/field_factory.hpp"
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

// ---- bad input: every case names the key, the value and the rule (issues: security, robustness) ----

TEST(ScenarioLoader, NameIsRestrictedToASafeCharacterSet) {
  json d = minimal();
  d["name"] = "x';touch INJECTED;'";
  expect_error(d, {"'name'", "[A-Za-z0-9_.-]"});
  for (const char* bad : {"", "a/b", "..", "-rf", "a b", "$(id)"}) {
    d["name"] = bad;
    SCOPED_TRACE(bad);
    expect_error(d, {"'name'", "1 to 64 characters"});
  }
  d["name"] = std::string(65, 'a');
  expect_error(d, {"'name'"});
  d["name"] = "fig3_orientation-free.v2";
  EXPECT_EQ(error_of(d), "");
}

TEST(ScenarioLoader, IntegersAreRangeCheckedBeforeAnyCast) {
  json d = minimal();
  d["agents"]["count"] = 4294967298ull;  // wrapped to 2 in a 32-bit int before the check
  expect_error(d, {"agents.count", "4294967298", "[2, 100000]"});
  d = minimal();
  d["steps"] = 9.2e18;
  expect_error(d, {"steps", "[1, 100000000]"});
  d = minimal();
  d["record_every"] = -1;
  expect_error(d, {"record_every"});
  d = minimal();
  d["agents"]["leader"] = 4294967296ull;
  expect_error(d, {"agents.leader", "4294967296"});
  d = minimal();
  d["agents"]["count"] = 3.5;
  expect_error(d, {"agents.count", "integer"});
}

TEST(ScenarioLoader, SeedsUseTheFullUnsignedRange) {
  json d = minimal();
  d["seed"] = 9223372036854775808ull;  // was reported as a negative seed
  EXPECT_EQ(load_scenario(d, "case.json").seed, 9223372036854775808ull);
  d["seed"] = 18446744073709551615ull;
  EXPECT_EQ(load_scenario(d, "case.json").seed, 18446744073709551615ull);
  d["seed"] = -1;
  expect_error(d, {"seed", "-1", "[0, 18446744073709551615]"});
  d = minimal();
  d["sensing"] = {{"noise_seed", -3}};
  expect_error(d, {"sensing.noise_seed", "-3"});
}

TEST(ScenarioLoader, NumbersThatWouldAbortBox2DAreRefusedNamingTheKey) {
  json d = minimal();
  d["agents"]["density"] = 1e308;  // Box2D: m_I > 0
  expect_error(d, {"agents.density", "1e+308"});
  d = minimal();
  d["agents"]["initial"][0] = {1, 0, 1e308};  // b2IsValid(angle)
  expect_error(d, {"agents.initial[0]", "theta"});
  d = minimal();
  d["agents"]["initial"][1] = {1e308, 0, 0};  // position.IsValid()
  expect_error(d, {"agents.initial[1]", "world extent"});
  d = minimal();
  d["agents"]["initial"][2] = {3, 0, 0, 1e30};
  expect_error(d, {"agents.initial[2]", "b2_maxTranslation"});
  d = minimal();
  d["world"] = {{"arena", {{"xmin", -1e39}, {"ymin", -5}, {"xmax", 5}, {"ymax", 5}}}};  // a NaN in the graph before
  expect_error(d, {"world.arena.xmin", "-1e+39", "float32"});
  d["world"]["arena"]["xmin"] = -1e20;
  expect_error(d, {"world.arena.xmin", "world extent"});
  d = minimal();
  d["field"] = {{"center", {1e308, 1e308}}};
  expect_error(d, {"field.center", "float32"});
  d = minimal();
  d["field"] = {{"center", {2000, 0}}};
  expect_error(d, {"field.center", "world extent"});
  d = minimal();
  d["actuation"] = {{"k_a", 1e308}};
  expect_error(d, {"actuation.k_a", "float32"});
  d = minimal();
  d["actuation"] = {{"k_a", 1e30}};
  expect_error(d, {"actuation.k_a", "1e+06"});
  d = minimal();
  d["safety"]["a_max"] = 1e300;  // named WorldDef.max_force_accel before
  expect_error(d, {"safety.a_max"});
  d = minimal();
  d["safety"]["a_max"] = 1e20;
  expect_error(d, {"safety.a_max", "1e+06"});
  d = minimal();
  d["world"] = {{"obstacles", {{{"type", "circle"}, {"center", {0, 5}}, {"radius", 1e300}}}}};
  expect_error(d, {"world.obstacles[0].radius"});
}

TEST(ScenarioLoader, AStartTooFarFromTheSourceIsRefusedAtLoadNotMidRun) {
  json d = minimal();
  d["agents"]["initial"] = json::parse("[[990, 0, 0], [991, 0, 0], [992, 0, 0]]");
  d["graph"]["r"] = 10.0;
  expect_error(d, {"agents.initial[0]", "too far from the source", "Box2D"});
  d["dt"] = 0.001;  // k_v |grad J| dt = 0.3 * 1980 * 0.001 = 0.59 m and k_omega |grad J| dt = 0.2 rad: fit
  d["leader"] = {{"k_omega", 0.1}};
  EXPECT_EQ(error_of(d), "");
}

TEST(ScenarioLoader, WrongTypesAreNamedNotLibraryErrors) {
  json d = minimal();
  d["render"] = {{"camera", {"a", "b", "c", "d"}}};
  expect_error(d, {"render.camera", "numbers"});
  d = minimal();
  d["field"] = {{"type", "log_cosh"}, {"terms", {{{"w", {1, 0}}, {"s", "big"}}}}};
  expect_error(d, {"field.terms[0].s", "\"big\"", "number"});
  d = minimal();
  d["agents"].erase("initial");
  d["agents"]["random"] = {{"region", {"-5", "-5", "5", "5"}}};
  expect_error(d, {"agents.random.region", "numbers"});
  for (const char* m : {"json.exception", "type_error"}) EXPECT_EQ(error_of(d).find(m), std::string::npos);
}

TEST(ScenarioLoader, RenderIsValidatedAtLoad) {
  json d = minimal();
  d["render"] = {{"heatmapp", false}};  // passed with --no-plots, failed after the trace otherwise
  expect_error(d, {"render.heatmapp", "unknown key"});
  d["render"] = {{"trail_steps", -1}};
  expect_error(d, {"render.trail_steps"});
  d["render"] = {{"camera", {0, 0, -1, 1}}};
  expect_error(d, {"render.camera", "xmax > xmin"});
  d["render"] = {{"heatmap", false}, {"camera", {-2, -2, 2, 2}}, {"trail_steps", 7}};
  const Scenario s = load_scenario(d, "case.json");
  EXPECT_FALSE(s.render.heatmap);
  EXPECT_TRUE(s.render.camera);
  EXPECT_EQ(s.render.camera_max, Vec2(2, 2));
  EXPECT_EQ(s.render.trail_steps, 7);
  EXPECT_TRUE(s.json["render"].contains("contours"));  // defaults recorded
}

TEST(ScenarioLoader, FilesThatAreNotScenarioObjectsAreNamed) {
  const auto dir = fbtest::scratch_dir("loader_files");
  auto message = [](const std::string& path) {
    try {
      (void)read_scenario_json(path);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  for (const char* text : {"1", "\"x\"", "[]", "null"}) {
    std::ofstream(dir / "t.json") << text;
    const std::string msg = message((dir / "t.json").string());
    EXPECT_NE(msg.find("must be a JSON object"), std::string::npos) << text << ": " << msg;
  }
  EXPECT_NE(message(dir.string()).find("is a directory"), std::string::npos);
  std::ofstream(dir / "dup.json") << R"({"name": "a", "name": "b"})";
  EXPECT_NE(message((dir / "dup.json").string()).find("'name' appears twice"), std::string::npos);
  std::ofstream(dir / "big.json") << R"({"agents": {"density": 1e400}})";
  EXPECT_NE(message((dir / "big.json").string()).find("agents.density"), std::string::npos);
}

TEST(ScenarioLoader, OverridesAreParsedUnderTheSameBounds) {
  json d = minimal();
  std::string deep = "[";
  for (int i = 0; i < 100; ++i) deep += "[";
  EXPECT_THROW(apply_overrides(d, {"render.camera=" + deep}), ScenarioError);
  apply_overrides(d, {"safety.filter=paper"});
  EXPECT_EQ(d["safety"]["filter"], "paper");
}

TEST(ScenarioLoader, ObstacleCountsAreBounded) {
  json d = minimal();
  d["world"] = {{"obstacles", json::array()}};
  d["world"]["obstacles"].get_ref<json::array_t&>().resize(100001);  // counted before any entry is read
  expect_error(d, {"world.obstacles", "100000"});
}

// The sensing, comm and safety.robust keys (issue: sensors and radios): each rule is one line naming the
// key, the value and the rule.
TEST(ScenarioLoader, SensingCommAndRobustKeysNameKeyValueAndRule) {
  json d = minimal();
  d["sensing"] = {{"noise_bound", -0.1}};
  expect_error(d, {"sensing.noise_bound", "-0.1", "must be in [0,"});
  d = minimal();
  d["sensing"] = {{"bias_bound", -2}};
  expect_error(d, {"sensing.bias_bound", "-2", "must be in [0,"});
  d = minimal();
  d["sensing"] = {{"noise_std", -0.5}};
  expect_error(d, {"sensing.noise_std", "-0.5", "must be in [0,"});
  d = minimal();
  d["sensing"] = {{"hessian_noise", 1.0}};
  expect_error(d, {"sensing.hessian_noise", "1", "must be in [0, 0.99]"});
  // Unknown keys: the loader's convention names the key and the keys allowed there (not the value).
  d = minimal();
  d["sensing"] = {{"noise_bund", 0.1}};
  expect_error(d, {"unknown key 'sensing.noise_bund'", "allowed here:", "noise_bound", "noise_seed"});
  d = minimal();
  d["comm"] = {{"loss", 1}};
  expect_error(d, {"comm.loss", "1", "must be in [0, 0.99]"});
  d = minimal();
  d["comm"] = {{"delay_steps", -1}};
  expect_error(d, {"comm.delay_steps", "-1"});
  d = minimal();
  d["comm"] = {{"delay_jitter_steps", 1.5}};
  expect_error(d, {"comm.delay_jitter_steps", "1.5", "integer"});
  d = minimal();
  d["comm"] = {{"burst_loss", {{"p_gb", 0.1}, {"p_bg", 0}}}};
  expect_error(d, {"comm.burst_loss.p_bg", "= 0", "must be > 0 when p_gb > 0"});
  d = minimal();
  d["comm"] = {{"burst_loss", {{"p_gb", 1.5}}}};
  expect_error(d, {"comm.burst_loss.p_gb", "1.5", "must be in [0, 1]"});
  d = minimal();
  d["comm"] = {{"burst_loss", {{"p_gb", 0.1}, {"len", 3}}}};
  expect_error(d, {"unknown key 'comm.burst_loss.len'", "allowed here: p_bg, p_gb"});
  d = minimal();
  d["comm"] = {{"delay", 2}};
  expect_error(d, {"unknown key 'comm.delay'", "allowed here: burst_loss, delay_jitter_steps, delay_steps, loss"});
  d = minimal();
  d["safety"]["flockbox"]["robust"] = {{"enabled", true}, {"noise_bond", 0.1}};
  expect_error(d, {"unknown key 'safety.flockbox.robust.noise_bond'", "allowed here:", "bias_bound", "enabled", "gaussian_k",
                   "noise_bound", "noise_std"});
  d = minimal();
  d["safety"]["flockbox"]["robust"] = {{"noise_bound", -1}};
  expect_error(d, {"safety.flockbox.robust.noise_bound", "-1", "must be in [0,"});
  d = minimal();
  d["safety"]["flockbox"]["robust"] = {{"gaussian_k", 101}};
  expect_error(d, {"safety.flockbox.robust.gaussian_k", "101", "must be in [0, 100]"});
  d = minimal();
  d["safety"]["flockbox"]["robust"] = {{"enabled", "yes"}};
  expect_error(d, {"safety.flockbox.robust.enabled", "\"yes\""});

  // The valid values load and reach the scenario.
  d = minimal();
  d["sensing"] = {{"noise_bound", 0.02}, {"bias_bound", 0.01}, {"noise_std", 0.005}, {"hessian_noise", 0.1}};
  d["comm"] = {{"delay_steps", 3}, {"delay_jitter_steps", 2}, {"loss", 0.1}, {"burst_loss", {{"p_gb", 0.05}, {"p_bg", 0.2}}}};
  d["safety"]["flockbox"]["robust"] = {{"enabled", true}, {"noise_bound", 0.03}, {"gaussian_k", 3}};
  const Scenario s = load_scenario(d, "case.json");
  EXPECT_EQ(s.sensing.noise_bound, 0.02);
  EXPECT_EQ(s.sensing.bias_bound, 0.01);
  EXPECT_EQ(s.sensing.noise_std, 0.005);
  EXPECT_EQ(s.sensing.hessian_noise, 0.1);
  EXPECT_EQ(s.radio.delay_steps, 3);
  EXPECT_EQ(s.radio.delay_jitter_steps, 2);
  EXPECT_EQ(s.radio.loss, 0.1);
  EXPECT_EQ(s.radio.p_gb, 0.05);
  EXPECT_EQ(s.radio.p_bg, 0.2);
  EXPECT_TRUE(s.safety.flockbox.robust.enabled);
  EXPECT_EQ(s.safety.flockbox.robust.noise_bound, 0.03);
  EXPECT_EQ(s.safety.flockbox.robust.gaussian_k, 3.0);
  EXPECT_EQ(s.json["comm"]["burst_loss"]["p_bg"], 0.2) << "written back into the resolved document";
}

// The noise stream follows the run's seed unless sensing.noise_seed is given: two seeds give different
// readings (the start is listed, so the seed changes nothing else), the same noise_seed the same readings.
TEST(ScenarioLoader, NoiseFollowsTheSeedUnlessNoiseSeedIsGiven) {
  auto readings = [](json d, std::uint64_t seed) {
    d["seed"] = seed;
    const Scenario s = load_scenario(d, "case.json");
    const auto field = make_field(s.field);
    GradientSensor sensor(*field, s.sensing, s.n);
    std::vector<double> out;
    for (int k = 0; k < 20; ++k)
      for (int i = 0; i < s.n; ++i) {
        const Vec2 g = sensor.gradient(i, s.initial[static_cast<std::size_t>(i)].p);
        out.push_back(g.x());
        out.push_back(g.y());
      }
    return out;
  };
  json d = minimal();
  d["sensing"] = {{"noise_bound", 0.05}};
  EXPECT_NE(readings(d, 1), readings(d, 2)) << "noise_bound > 0, no noise_seed: the seed must move the noise";
  EXPECT_EQ(readings(d, 1), readings(d, 1));
  d["sensing"]["noise_seed"] = 99;
  EXPECT_EQ(readings(d, 1), readings(d, 2)) << "the same noise_seed: one noise stream whatever the run seed";
  EXPECT_EQ(load_scenario(d, "case.json").sensing.seed, 99u);
  json off = minimal();
  EXPECT_EQ(readings(off, 1), readings(off, 2)) << "no noise: exact readings whatever the seed";
  // The radio's stream follows the seed too.
  off["seed"] = 1;
  const auto c1 = load_scenario(off, "case.json").radio.seed;
  off["seed"] = 2;
  EXPECT_NE(c1, load_scenario(off, "case.json").radio.seed);
}

// Issue 24 item 8: an agent start inside an obstacle (circle, box, polygon) is refused by name; a source
// inside an obstacle, or out of reach of a disc of the agents' radius, is a warning naming field.center.
TEST(ScenarioLoader, StartsInsideObstaclesAreRefusedAndBlockedSourcesWarnByName) {
  for (const char* obstacle : {R"({"type": "circle", "center": [2, 0], "radius": 0.3})",
                               R"({"type": "box", "center": [2, 0.1], "half_extents": [0.2, 0.4]})",
                               R"({"type": "polygon", "vertices": [[1.8, -0.3], [2.3, -0.3], [2.0, 0.4]]})"}) {
    SCOPED_TRACE(obstacle);
    json d = minimal();
    d["world"]["obstacles"] = json::array({json::parse(obstacle)});
    expect_error(d, {"agents.initial[1]", "overlaps an obstacle"});
  }
  auto warnings_of = [](const json& d) { return scenario_warnings(load_scenario(d, "case.json")); };
  json d = minimal();
  d["field"] = {{"center", {6, 0}}};
  EXPECT_TRUE(warnings_of(d).empty());
  d["world"]["obstacles"] = json::array({{{"type", "circle"}, {"center", {6, 0}}, {"radius", 1.0}}});
  auto w = warnings_of(d);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("'field.center' = [6, 0]"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("inside obstacle 0"), std::string::npos) << w[0];
  // A closed ring of boxes around a free source: not inside anything, but no disc gets in.
  json ring = json::array();
  for (const auto& [cx, cy, hx, hy] : {std::tuple{6.0, 1.0, 1.2, 0.2}, std::tuple{6.0, -1.0, 1.2, 0.2},
                                       std::tuple{7.0, 0.0, 0.2, 1.2}, std::tuple{5.0, 0.0, 0.2, 1.2}})
    ring.push_back({{"type", "box"}, {"center", {cx, cy}}, {"half_extents", {hx, hy}}});
  d["world"]["obstacles"] = ring;
  w = warnings_of(d);
  ASSERT_EQ(w.size(), 1u);
  EXPECT_NE(w[0].find("'field.center' = [6, 0]"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("unreachable for a disc of radius 0.05"), std::string::npos) << w[0];
  ring.erase(ring.begin() + 3);  // open the ring on the agents' side: reachable again
  d["world"]["obstacles"] = ring;
  EXPECT_TRUE(warnings_of(d).empty());
}

// null is never "the default" in a scenario, for any kind of key: --set seed=null once ran seed 1.
TEST(ScenarioLoader, NullIsRefusedForEveryKindOfKey) {
  for (const char* key : {"seed", "steps", "comm.delay_steps", "sensing.noise_seed", "safety.flockbox.robust.enabled",
                          "memory_limit_mb", "safety.filter", "name", "safety.flockbox.margin", "world.clutter",
                          "render.heatmap"}) {
    SCOPED_TRACE(key);
    json d = minimal();
    set_dotted(d, key, nullptr);
    expect_error(d, {(std::string("key '") + key + "' = null").c_str(), "must not be null"});
  }
}

TEST(ScenarioLoader, TheBacktrackSectionBindsItsRows) {
  json d = minimal();
  d["safety"]["liveness"] = {{"leader_backtrack", true}};
  d["safety"]["backtrack"] = {{"hold_time", 3.0}, {"capacity", 100}};
  const Scenario s = load_scenario(d, "case.json");
  EXPECT_TRUE(s.safety.liveness.leader_backtrack);
  EXPECT_EQ(s.safety.liveness.backtrack.hold_time, 3.0);
  EXPECT_EQ(s.safety.liveness.backtrack.capacity, 100);
  EXPECT_EQ(s.safety.liveness.backtrack.speed, BacktrackOptions{}.speed);
  d["safety"]["backtrack"] = {{"release", 0.05}};  // below stretch
  expect_error(d, {"safety.backtrack.release", "0.05"});
  d = minimal();
  d["safety"]["backtrack"] = {{"capacity", 300}};
  expect_error(d, {"safety.backtrack.capacity", "300"});
}

TEST(ScenarioLoader, TrailAndSqueezeSectionsBindTheirRows) {
  json d = minimal();
  d["safety"]["liveness"] = {{"trail_following", true}, {"squeeze", true}};
  d["safety"]["trail"] = {{"capacity", 12}, {"lag", 0.25}};
  d["safety"]["squeeze"] = {{"fraction", 0.5}};
  const Scenario s = load_scenario(d, "case.json");
  EXPECT_TRUE(s.safety.liveness.trail_following);
  EXPECT_EQ(s.safety.liveness.trail.capacity, 12);
  EXPECT_EQ(s.safety.liveness.trail.lag, 0.25);
  EXPECT_EQ(s.safety.liveness.trail.crumb_spacing, TrailOptions{}.crumb_spacing);
  EXPECT_EQ(s.safety.liveness.squeezing.fraction, 0.5);
  d["safety"]["trail"]["capacity"] = 40;
  expect_error(d, {"safety.trail.capacity", "40"});
  d = minimal();
  d["safety"]["squeeze"] = {{"fraction", 0.0}};
  expect_error(d, {"safety.squeeze.fraction", "0"});
  d = minimal();
  d["safety"]["trail"] = {{"spacing", 1.0}};
  expect_error(d, {"safety.trail.spacing", "unknown key"});
}
