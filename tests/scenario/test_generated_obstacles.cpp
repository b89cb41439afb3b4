// "world.clutter" and "world.map" through load_scenario: keep-outs, determinism, the report, the
// round trip of the resolved document, validation messages, occupancy maps and path resolution.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include "field/signal_field.hpp"
#include "scenario/clutter_generator.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/initial_conditions.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"

namespace flockbox {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

json base_doc() {
  return json::parse(R"({
    "name": "t", "seed": 4, "steps": 10,
    "agents": {"count": 4, "radius": 0.1, "initial": [[3, 3, 0], [3.5, 3, 0], [3, 3.5, 0, 0.5], [3.5, 3.5, 1]]},
    "followers": {"law": "orientation_based", "d_star": 1.0},
    "graph": {"type": "dynamic", "r": 10.0},
    "safety": {"filter": "flockbox", "d_r": 0.5, "obstacles": true, "obstacle_margin": 0.05},
    "world": {"clutter": {"type": "uniform", "region": {"min": [-1, -1], "max": [5, 5]}, "density": 0.15,
                          "radius_min": 0.1, "radius_max": 0.3, "half_extent_min": 0.1, "half_extent_max": 0.3}}
  })");
}

std::string error_of(const json& doc, const std::string& source = "case.json") {
  try {
    (void)load_scenario(doc, source);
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

bool same_obstacles(const std::vector<ObstacleDef>& a, const std::vector<ObstacleDef>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].kind != b[k].kind || a[k].center != b[k].center || a[k].radius != b[k].radius ||
        a[k].half_extents != b[k].half_extents || a[k].angle != b[k].angle || a[k].vertices != b[k].vertices)
      return false;
  }
  return true;
}

TEST(GeneratedObstacles, ClutterIsAppendedClearOfTheStartsAndTheSource) {
  json doc = base_doc();
  doc["world"]["obstacles"] = json::array({{{"type", "circle"}, {"center", {-3, -3}}, {"radius", 0.4}}});
  const Scenario s = load_scenario(doc, "case.json");
  ASSERT_GT(s.obstacles.size(), 5u);
  EXPECT_EQ(s.obstacles[0].center, Vec2(-3, -3));  // listed obstacles first, generated ones appended
  const double b = std::min(-s.safety.a_min, s.safety.a_max);
  for (std::size_t k = 1; k < s.obstacles.size(); ++k) {
    for (const InitialAgentState& st : s.initial) {
      const double v = std::abs(st.v);
      const double need = s.radius + 2 * s.safety.obstacle_margin + v * v / (2 * b) + v * s.dt;
      EXPECT_GE(distance_to_obstacle(s.obstacles[k], st.p), need - 1e-9);
    }
    const auto field = make_field(s.field);
    EXPECT_GE(distance_to_obstacle(s.obstacles[k], field->source()),
              s.d_star / field->curvature_lower() + s.radius + s.safety.obstacle_margin - 1e-9);
  }
  const json& rep = s.json["world"]["clutter"]["report"];
  EXPECT_EQ(rep["obstacles"].get<std::size_t>(), s.obstacles.size() - 1);
  EXPECT_TRUE(rep["met"].get<bool>());
  EXPECT_EQ(rep["keep_outs"].get<int>(), 5);  // 4 starts + the source
  EXPECT_NE(rep["message"].get<std::string>().find("world.clutter: "), std::string::npos);
}

TEST(GeneratedObstacles, DeterministicPerSeedAndIndependentPerLayer) {
  json doc = base_doc();
  const Scenario a = load_scenario(doc, "case.json"), b = load_scenario(doc, "case.json");
  EXPECT_TRUE(same_obstacles(a.obstacles, b.obstacles));
  doc["seed"] = 5;
  const Scenario c = load_scenario(doc, "case.json");
  EXPECT_FALSE(same_obstacles(a.obstacles, c.obstacles));
  // An explicit clutter seed freezes the layout while the scenario seed varies.
  doc = base_doc();
  doc["world"]["clutter"]["seed"] = 11;
  json doc2 = doc;
  doc2["seed"] = 99;
  EXPECT_TRUE(same_obstacles(load_scenario(doc, "case.json").obstacles, load_scenario(doc2, "case.json").obstacles));
  // Array of layers: two identical specs get different seeds (layer index mixed in).
  doc = base_doc();
  const json layer = doc["world"]["clutter"];
  doc["world"]["clutter"] = json::array({layer, layer});
  const Scenario d = load_scenario(doc, "case.json");
  const json& reps = d.json["world"]["clutter"];
  ASSERT_TRUE(reps.is_array());
  ASSERT_EQ(reps.size(), 2u);
  const std::size_t n0 = reps[0]["report"]["obstacles"].get<std::size_t>();
  const std::size_t n1 = reps[1]["report"]["obstacles"].get<std::size_t>();
  EXPECT_EQ(n0 + n1, d.obstacles.size());
  const std::vector<ObstacleDef> first(d.obstacles.begin(), d.obstacles.begin() + static_cast<long>(n0));
  const std::vector<ObstacleDef> second(d.obstacles.begin() + static_cast<long>(n0), d.obstacles.end());
  EXPECT_FALSE(same_obstacles(first, second));
  EXPECT_NE(reps[1]["report"]["message"].get<std::string>().find("world.clutter[1]"), std::string::npos);
}

TEST(GeneratedObstacles, ResolvedDocumentReloadsToTheSameObstacles) {
  json doc = base_doc();
  doc["world"]["clutter"]["keep_out"] = json::array({{1.0, 1.0, 0.8}});
  const Scenario s = load_scenario(doc, "case.json");
  for (std::size_t k = 0; k < s.obstacles.size(); ++k)
    EXPECT_GE(distance_to_obstacle(s.obstacles[k], Vec2(1.0, 1.0)), 0.8 - 1e-9);
  const Scenario again = load_scenario(s.json, "scenario.resolved.json");  // with "report" inside
  EXPECT_TRUE(same_obstacles(s.obstacles, again.obstacles));
  EXPECT_EQ(again.json["world"]["clutter"], s.json["world"]["clutter"]);
}

TEST(GeneratedObstacles, UnreachableDensityIsAReportNotAHang) {
  json doc = base_doc();
  doc["world"]["clutter"]["density"] = 0.85;
  doc["world"]["clutter"]["max_attempts"] = 3000;
  const Scenario s = load_scenario(doc, "case.json");
  const json& rep = s.json["world"]["clutter"]["report"];
  // Bounded work, not wall time: the generator stops at exactly max_attempts.
  EXPECT_EQ(rep["attempts"].get<long>(), 3000);
  EXPECT_FALSE(rep["met"].get<bool>());
  EXPECT_LT(rep["achieved_density"].get<double>(), 0.85);
  EXPECT_FALSE(rep["message"].get<std::string>().empty());
}

TEST(GeneratedObstacles, RandomStartsAvoidTheClutter) {
  json doc = base_doc();
  doc["agents"].erase("initial");
  doc["agents"]["count"] = 8;
  doc["agents"]["random"] = {{"region", {0, 0, 5, 5}}, {"min_gap", 0.1}};
  doc["world"]["clutter"] = {{"type", "forest"}, {"region", {{"min", {-1, -1}}, {"max", {6, 6}}}},
                             {"density", 0.08}, {"radius_min", 0.1}, {"radius_max", 0.2}, {"min_gap", 0.5}};
  const Scenario s = load_scenario(doc, "case.json");
  ASSERT_EQ(s.initial.size(), 8u);
  for (const auto& st : s.initial)
    for (const auto& o : s.obstacles) EXPECT_GE(distance_to_obstacle(o, st.p), s.radius);
  // min_gap 0.1 ≥ obstacle_margin 0.05: no warning in the report.
  EXPECT_EQ(s.json["world"]["clutter"]["report"]["message"].get<std::string>().find("min_gap"), std::string::npos)
      << s.json["world"]["clutter"]["report"].dump();
  doc["agents"]["random"]["min_gap"] = 0.01;
  const Scenario w = load_scenario(doc, "case.json");
  const json& rep = w.json["world"]["clutter"]["report"];
  EXPECT_FALSE(rep["met"].get<bool>());
  EXPECT_NE(rep["message"].get<std::string>().find("inside the obstacle margin"), std::string::npos);
  EXPECT_NE(rep["message"].get<std::string>().find("agents.random.min_gap"), std::string::npos);
}

TEST(GeneratedObstacles, ValidationNamesKeyValueAndRule) {
  json doc = base_doc();
  doc["world"]["clutter"]["densty"] = 0.1;
  expect_error(doc, {"world.clutter.densty"});
  doc = base_doc();
  doc["world"]["clutter"]["density"] = 2.0;
  expect_error(doc, {"world.clutter.density", "2"});
  doc = base_doc();
  doc["world"]["clutter"] = 5;
  expect_error(doc, {"world.clutter", "5", "object"});
  doc = base_doc();
  doc["world"]["clutter"] = json::array({doc["world"]["clutter"], "x"});
  expect_error(doc, {"world.clutter[1]", "must be an object"});
  doc = base_doc();
  doc["world"]["clutter"]["type"] = "maze";
  expect_error(doc, {"world.clutter.type", "maze"});
  doc = base_doc();
  doc["world"]["clutter"]["keep_out"] = json::array({{1.0, 2.0}});
  expect_error(doc, {"world.clutter.keep_out", "[x, y, radius]"});
}

json map_doc(const std::string& file) {
  json doc = base_doc();
  doc["world"].erase("clutter");
  doc["agents"]["initial"] = json::array({{5, 5, 0}, {5.5, 5, 0}, {5, 5.5, 0}, {5.5, 5.5, 0}});
  doc["world"]["map"] = {{"file", file}, {"meters_per_pixel", 0.05}, {"origin", {-1.6, -1.6}}, {"threshold", 128},
                         {"simplify", 0.02}};
  return doc;
}

TEST(GeneratedObstacles, OccupancyMapRelativeToTheScenarioFolder) {
  const std::string scen = (fbtest::source_dir() / "assets" / "scenarios" / "virtual.json").string();
  const Scenario s = load_scenario(map_doc("../maps/blobs_64.png"), scen);
  ASSERT_GT(s.obstacles.size(), 4u);
  for (const auto& o : s.obstacles) {
    EXPECT_EQ(o.kind, ObstacleDef::Kind::kPolygon);
    for (const Vec2& v : o.vertices) {
      EXPECT_GE(v.x(), -1.6 - 1e-9);
      EXPECT_LE(v.x(), 1.6 + 1e-9);
    }
  }
  const json& m = s.json["world"]["map"];
  EXPECT_FALSE(m.contains("file"));  // canonical keys in the resolved document
  EXPECT_TRUE(fs::path(m["path"].get<std::string>()).is_absolute());
  EXPECT_EQ(m["metres_per_pixel"], 0.05);
  EXPECT_EQ(m["report"]["obstacles"].get<std::size_t>(), s.obstacles.size());
  // The resolved document reloads from anywhere.
  const Scenario again = load_scenario(s.json, "/tmp/elsewhere/scenario.resolved.json");
  EXPECT_TRUE(same_obstacles(s.obstacles, again.obstacles));
  // The occupancy_map.hpp spellings work too; an array of maps appends both.
  json doc = map_doc("../maps/blobs_64.png");
  doc["world"]["map"] = {{"path", "../maps/blobs_64.png"}, {"metres_per_pixel", 0.05}, {"origin", {-1.6, -1.6}},
                         {"simplify_tolerance", 0.02}};
  doc["world"]["map"] = json::array({doc["world"]["map"], doc["world"]["map"]});
  EXPECT_EQ(load_scenario(doc, scen).obstacles.size(), 2 * s.obstacles.size());
}

TEST(GeneratedObstacles, OccupancyMapFallsBackToTheWorkingDirectory) {
  const fs::path cwd = fs::current_path();
  fs::current_path(fbtest::source_dir());
  std::size_t n = 0;
  try {
    n = load_scenario(map_doc("assets/maps/blobs_64.png"), "/nonexistent/dir/case.json").obstacles.size();
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what();
  }
  fs::current_path(cwd);
  EXPECT_GT(n, 4u);
}

TEST(GeneratedObstacles, OccupancyMapValidation) {
  expect_error(map_doc("no_such_map.png"), {"world.map.file", "no_such_map.png", "not found"});
  json doc = map_doc("../maps/blobs_64.png");
  doc["world"]["map"]["path"] = "x.png";
  expect_error(doc, {"world.map.file", "not both"});
  const std::string scen = (fbtest::source_dir() / "assets" / "scenarios" / "virtual.json").string();
  doc = map_doc("../maps/blobs_64.png");
  doc["world"]["map"]["threshold"] = 300;
  std::string msg = error_of(doc, scen);
  EXPECT_NE(msg.find("world.map.threshold"), std::string::npos) << msg;
  EXPECT_NE(msg.find("300"), std::string::npos) << msg;
  doc = map_doc("../maps/blobs_64.png");
  doc["world"]["map"]["colour"] = 1;
  msg = error_of(doc, scen);
  EXPECT_NE(msg.find("world.map.colour"), std::string::npos) << msg;
  EXPECT_EQ(msg.find('\n'), std::string::npos);
  doc = map_doc("../maps/blobs_64.png");
  doc["world"].erase("map");
  doc["world"]["map"] = {{"meters_per_pixel", 0.05}};
  expect_error(doc, {"world.map.file", "required"});
}

// The shipped clutter sweep's cells (fig6 base) load for every seed: keep-outs make the listed
// starts valid whatever the layout.
TEST(GeneratedObstacles, ClutterSweepCellsLoadForEverySeed) {
  const fs::path fig6 = fbtest::source_dir() / "assets" / "scenarios" / "paper" / "fig6_collision_free_cbf.json";
  const json base = read_scenario_json(fig6.string());
  for (const double density : {0.05, 0.1}) {
    for (int seed = 1; seed <= 20; ++seed) {
      json doc = base;
      doc["seed"] = seed;
      doc["world"] = {{"clutter", {{"type", "uniform"}, {"region", {{"min", {-1.5, -1.5}}, {"max", {3.5, 4.5}}}},
                                   {"density", density}, {"radius_min", 0.1}, {"radius_max", 0.3},
                                   {"half_extent_min", 0.1}, {"half_extent_max", 0.3}, {"min_gap", 0.4}}}};
      EXPECT_NO_THROW((void)load_scenario(doc, fig6.string())) << "density " << density << " seed " << seed;
    }
  }
}

TEST(GeneratedObstacles, WarningsComeFromTheTypedReportNotTheDocument) {
  json doc = base_doc();
  doc["world"]["clutter"]["density"] = 0.85;
  doc["world"]["clutter"]["max_attempts"] = 3000;
  Scenario s = load_scenario(doc, "case.json");
  ASSERT_EQ(s.obstacle_reports.size(), 1u);
  EXPECT_EQ(s.obstacle_reports[0].key, "world.clutter");
  EXPECT_FALSE(s.obstacle_reports[0].met);
  EXPECT_EQ(s.obstacle_reports[0].obstacles, s.obstacles.size());
  // The resolved document is output only: erasing its report changes no warning.
  s.json["world"]["clutter"].erase("report");
  const auto w = scenario_warnings(s);
  ASSERT_FALSE(w.empty());
  EXPECT_EQ(w[0], s.obstacle_reports[0].message);
  EXPECT_NE(w[0].find("world.clutter"), std::string::npos) << w[0];
}

TEST(GeneratedObstacles, HugeRegionBoundsAreRefusedBeforeAnyCellIndex) {
  json doc = base_doc();
  // 9.2e18 overflowed the spatial hash's int (UBSan) and placed 20 000 useless obstacles.
  doc["world"]["clutter"]["region"] = {{"min", {-9.2e18, -1}}, {"max", {9.2e18, 5}}};
  expect_error(doc, {"world.clutter.region", "world extent"});
  doc = base_doc();
  doc["world"]["clutter"]["max_attempts"] = 4294967298ull;
  expect_error(doc, {"world.clutter.max_attempts", "4294967298"});
  doc = base_doc();
  doc["world"]["clutter"]["radius_min"] = 1e-300;
  expect_error(doc, {"world.clutter.radius_min", ">= 0.001"});
}

}  // namespace
}  // namespace flockbox
