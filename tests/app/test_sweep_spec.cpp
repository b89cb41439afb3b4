#include "app/sweep_spec.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <utility>
#include <unistd.h>

namespace flockbox {
namespace {

using ojson = nlohmann::ordered_json;

ojson tiny_scenario() {
  return ojson::parse(R"({
    "name": "tiny", "seed": 1, "dt": 0.01, "steps": 200,
    "field": {"type": "quadratic", "H": [[1, 0], [0, 1]], "center": [0, 0]},
    "agents": {"count": 3, "radius": 0.05, "initial": [[3, 3, 0], [3.5, 3, 0], [3, 3.5, 0]]},
    "followers": {"law": "orientation_based", "d_star": 1.0},
    "graph": {"type": "dynamic", "r": 10},
    "safety": {"filter": "off", "d_r": 0.5}
  })");
}

ojson spec_with(ojson axes) {
  ojson s;
  s["name"] = "t";
  s["base"] = tiny_scenario();
  s["axes"] = std::move(axes);
  s["seeds"] = {{"count", 2}, {"start", 5}};
  return s;
}

std::string error_of(const ojson& spec) {
  try {
    parse_sweep_spec(spec, "test.json");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no error";
}

TEST(SweepSpec, CartesianCellsInFileOrderWithStableIds) {
  ojson axes;
  axes["safety.filter"] = {"off", "paper"};
  axes["agents.radius"] = {0.05, 0.1, 0.02};
  const SweepSpec s = parse_sweep_spec(spec_with(axes), "test.json");
  ASSERT_EQ(s.axes.size(), 2u);
  EXPECT_EQ(s.axes[0].key, "safety.filter");  // file order, not alphabetical
  EXPECT_EQ(s.axes[0].name, "filter");
  EXPECT_EQ(s.axes[1].name, "radius");
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{5, 6}));
  ASSERT_EQ(s.cells.size(), 6u);
  EXPECT_EQ(s.cells[0].id, "filter=off,radius=0.05");
  EXPECT_EQ(s.cells[1].id, "filter=off,radius=0.1");  // last axis fastest
  EXPECT_EQ(s.cells[5].id, "filter=paper,radius=0.02");
  ASSERT_EQ(s.runs.size(), 12u);
  EXPECT_EQ(s.runs[3].folder, "runs/filter=off,radius=0.1/6");
  EXPECT_EQ(s.runs[3].index, 3);
  const auto doc = cell_scenario(s, s.cells[5]);
  EXPECT_EQ(doc["safety"]["filter"], "paper");
  EXPECT_EQ(doc["agents"]["radius"], 0.02);
  // The plan round-trips (for --merge).
  const SweepSpec p = plan_from_json(plan_to_json(s));
  ASSERT_EQ(p.runs.size(), s.runs.size());
  for (std::size_t i = 0; i < p.runs.size(); ++i) EXPECT_EQ(p.runs[i].folder, s.runs[i].folder);
}

TEST(SweepSpec, ArrayAxesNamesOverridesStepsAndNewKeysUnderExistingObjects) {
  ojson spec = spec_with(ojson::parse(R"([{"key": "safety.d_r", "values": [0.5, 0.6], "name": "dr"},
                                          {"key": "graph.comm", "values": ["gradient"]}])"));
  spec["overrides"] = {{"graph.r", 8}};
  spec["steps"] = 50;
  spec["seeds"] = {3, 1};
  const SweepSpec s = parse_sweep_spec(spec, "test.json");
  EXPECT_EQ(s.cells[1].id, "dr=0.6,comm=gradient");
  EXPECT_EQ(s.base["graph"]["r"], 8);
  EXPECT_EQ(cell_scenario(s, s.cells[0])["steps"], 50);
  EXPECT_EQ(s.seeds, (std::vector<std::uint64_t>{3, 1}));
  // Same last key on two axes → full keys as names.
  ojson axes;
  axes["agents.radius"] = {0.05};
  axes["agents.density"] = {1.0};
  axes["graph.r"] = {10};
  axes["safety.epsilon"] = {0.1};
  const SweepSpec t = parse_sweep_spec(spec_with(axes), "x.json");
  EXPECT_EQ(t.cells[0].id, "radius=0.05,density=1.0,r=10,epsilon=0.1");
}

TEST(SweepSpec, ValidationMessagesNameTheProblem) {
  ojson ok_axes;
  ok_axes["safety.filter"] = {"off"};
  ojson s = spec_with(ok_axes);
  s["axis"] = 1;
  EXPECT_NE(error_of(s).find("key 'axis'"), std::string::npos) << error_of(s);
  EXPECT_NE(error_of(s).find("unknown key"), std::string::npos);
  EXPECT_NE(error_of(s).find("sweep test.json: unknown key 'axis' (allowed here: axes, base, description, horizon, "
                            "keep_traces, name, overrides, seeds, steps, timeout)"),
            std::string::npos)
      << error_of(s);
  ojson null_name = spec_with(ok_axes);
  null_name["name"] = nullptr;  // a null is refused, as sweep specs always did
  EXPECT_NE(error_of(null_name).find("sweep test.json: key 'name' = null: must be a string"), std::string::npos)
      << error_of(null_name);
  ojson listed = spec_with(ojson::array({{{"key", "safety.filter"}, {"values", {"off"}}, {"label", "f"}}}));
  EXPECT_NE(error_of(listed).find("unknown key 'axes[0].label' (allowed here: key, name, values)"), std::string::npos)
      << error_of(listed);

  ojson empty;
  empty["safety.filter"] = ojson::array();
  EXPECT_NE(error_of(spec_with(empty)).find("'axes.safety.filter' = []: an axis needs at least one value"),
            std::string::npos)
      << error_of(spec_with(empty));

  ojson unknown;
  unknown["world.clutter.density"] = {0.1};
  EXPECT_NE(error_of(spec_with(unknown)).find("'world' does not exist in the base scenario"), std::string::npos)
      << error_of(spec_with(unknown));

  ojson scalar_parent;
  scalar_parent["seed.x"] = {1};
  EXPECT_NE(error_of(spec_with(scalar_parent)).find("'seed' is not an object"), std::string::npos)
      << error_of(spec_with(scalar_parent));

  ojson dup;
  dup["safety.filter"] = {"off", "off"};
  EXPECT_NE(error_of(spec_with(dup)).find("distinct"), std::string::npos);
  // Issue 34 item 9: numbers are one value whatever their spelling (two identical cells otherwise).
  ojson dup_number;
  dup_number["graph.r"] = ojson::parse("[1, 1.0]");
  EXPECT_NE(error_of(spec_with(dup_number)).find("1 and 1.0 are one value"), std::string::npos) << error_of(spec_with(dup_number));
  ojson dup_exp;
  dup_exp["graph.r"] = ojson::parse("[2, 0.5, 2e0]");
  EXPECT_NE(error_of(spec_with(dup_exp)).find("distinct"), std::string::npos);
  ojson fine;
  fine["graph.r"] = ojson::parse("[1, 1.5, \"1\"]");  // a string is not the number (the key's rule judges it later)
  EXPECT_EQ(error_of(spec_with(fine)).find("distinct"), std::string::npos);

  ojson not_array;
  not_array["safety.filter"] = "off";
  EXPECT_NE(error_of(spec_with(not_array)).find("must be an array"), std::string::npos);

  ojson bad_base = spec_with(ok_axes);
  bad_base["base"]["followers"]["d_star"] = -1.0;
  const std::string m = error_of(bad_base);
  EXPECT_NE(m.find("invalid base scenario"), std::string::npos) << m;
  EXPECT_NE(m.find("d_star"), std::string::npos) << m;

  ojson missing_file = spec_with(ok_axes);
  missing_file["base"] = "no/such/scenario.json";
  EXPECT_NE(error_of(missing_file).find("cannot read the base scenario"), std::string::npos) << error_of(missing_file);

  ojson seeds = spec_with(ok_axes);
  seeds["seeds"] = {{"count", 0}};
  EXPECT_NE(error_of(seeds).find("seeds.count"), std::string::npos);
  seeds["seeds"] = {{"count", 2}, {"first", 1}};
  EXPECT_NE(error_of(seeds).find("seeds.first"), std::string::npos);
  seeds["seeds"] = ojson::array();
  EXPECT_NE(error_of(seeds).find("at least one seed"), std::string::npos);

  ojson bad_override = spec_with(ok_axes);
  bad_override["overrides"] = {{"nosuch.key", 1}};
  EXPECT_NE(error_of(bad_override).find("overrides.nosuch.key"), std::string::npos);
}

TEST(SweepSpec, BasePathRelativeToSpecFolder) {
  const auto dir = std::filesystem::temp_directory_path() / ("flockbox_spec_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "tiny.json") << tiny_scenario().dump();
  ojson spec = spec_with(ojson::object());
  spec["base"] = "tiny.json";
  std::ofstream(dir / "sweep.json") << spec.dump();
  const SweepSpec s = load_sweep_spec((dir / "sweep.json").string());
  EXPECT_EQ(s.cells.size(), 1u);
  EXPECT_EQ(s.cells[0].id, "base");
  EXPECT_EQ(s.runs.size(), 2u);
  std::ofstream(dir / "broken.json") << "{\"name\": ";
  EXPECT_THROW(load_sweep_spec((dir / "broken.json").string()), std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST(SweepSpec, FormatAxisValue) {
  EXPECT_EQ(format_axis_value("paper"), "paper");
  EXPECT_EQ(format_axis_value(0.1), "0.1");
  EXPECT_EQ(format_axis_value(5), "5");
  EXPECT_EQ(format_axis_value(true), "true");
  EXPECT_EQ(format_axis_value(nlohmann::json::parse(R"({"type":"forest"})")), "{\"type\":\"forest\"}");
}

TEST(SweepSpec, ImpossiblePlansAreRefusedBeforeExpanding) {
  // 10 axes x 10 values = 1e10 cells: planned forever (30 MB/s) before; refused on the counts now.
  ojson axes = ojson::array();
  for (int a = 0; a < 10; ++a) {
    ojson values = ojson::array();
    for (int v = 0; v < 10; ++v) values.push_back(v + 1);
    std::string key = "x";
    key += std::to_string(a);
    axes.push_back({{"key", key}, {"values", values}});
  }
  const std::string m = error_of(spec_with(axes));
  EXPECT_NE(m.find("key 'axes'"), std::string::npos) << m;
  EXPECT_NE(m.find("more than 100000 cells"), std::string::npos) << m;
  // Cells times seeds are bounded too.
  ojson few;
  few["agents.radius"] = {0.05, 0.06};
  ojson spec = spec_with(few);
  spec["seeds"] = {{"count", 1000000}};
  EXPECT_NE(error_of(spec).find("runs"), std::string::npos) << error_of(spec);
}

TEST(SweepSpec, NamesSeedsAndStepsAreCheckedWithoutWrapping) {
  ojson ok_axes;
  ok_axes["safety.filter"] = {"off"};
  ojson s = spec_with(ok_axes);
  s["name"] = "x';touch INJECTED;'";
  EXPECT_NE(error_of(s).find("[A-Za-z0-9_.-]"), std::string::npos) << error_of(s);
  s = spec_with(ok_axes);
  s["seeds"] = {9223372036854775808ull, 1};  // was refused as negative
  EXPECT_EQ(parse_sweep_spec(s, "t.json").seeds.front(), 9223372036854775808ull);
  s["seeds"] = {{"count", 3}, {"start", 18446744073709551614ull}};
  EXPECT_NE(error_of(s).find("seeds.start"), std::string::npos) << error_of(s);
  s = spec_with(ok_axes);
  s["steps"] = 18446744073709551615ull;
  EXPECT_NE(error_of(s).find("key 'steps'"), std::string::npos) << error_of(s);
}

// One seed rule (scenario/seed.hpp) for the seed list, its start and the base scenario's seed.
TEST(SweepSpec, SeedsFollowTheOneSeedRule) {
  ojson ok_axes;
  ok_axes["safety.filter"] = {"off"};
  const std::string rule = "a seed must be an integer in [0, 18446744073709551615]";
  // {value, as the message shows it (2^64 is a JSON float)}
  for (const auto& [bad, shown] : {std::pair{"-1", "-1"}, std::pair{"18446744073709551616", "1.8446744073709552e+19"},
                                   std::pair{"1.5", "1.5"}}) {
    SCOPED_TRACE(bad);
    ojson s = spec_with(ok_axes);
    s["seeds"] = ojson::array({1, ojson::parse(bad)});
    EXPECT_NE(error_of(s).find(std::string("element ") + shown + ": " + rule), std::string::npos) << error_of(s);
    s["seeds"] = {{"count", 2}, {"start", ojson::parse(bad)}};
    EXPECT_NE(error_of(s).find("'seeds.start' = " + std::string(shown) + ": " + rule), std::string::npos) << error_of(s);
    s.erase("seeds");
    s["base"]["seed"] = ojson::parse(bad);
    EXPECT_NE(error_of(s).find("'base.seed' = " + std::string(shown) + ": " + rule), std::string::npos) << error_of(s);
  }
  ojson s = spec_with(ok_axes);
  s["seeds"] = {18446744073709551615ull};
  EXPECT_EQ(parse_sweep_spec(s, "t.json").seeds.front(), 18446744073709551615ull);
}

TEST(SweepSpec, SpecFilesAreReadUnderTheInputBounds) {
  const auto dir = std::filesystem::temp_directory_path() / ("flockbox_spec_bounds_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto message = [](const std::string& path) {
    try {
      (void)load_sweep_spec(path);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(dir.string()).find("is a directory"), std::string::npos) << message(dir.string());
  std::ofstream(dir / "dup.json") << R"({"name": "a", "seeds": [1], "seeds": [2], "base": {}})";
  EXPECT_NE(message((dir / "dup.json").string()).find("'seeds' appears twice"), std::string::npos);
  std::string deep;
  for (int i = 0; i < 200000; ++i) deep += "{\"a\": ";
  std::ofstream(dir / "deep.json") << "{\"base\": " << deep;
  EXPECT_NE(message((dir / "deep.json").string()).find("nested deeper"), std::string::npos);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace flockbox

namespace flockbox {
namespace {
// A key holding a newline (the fuzzer's find, fuzz/corpus/sweep_key_with_newline.json) still gives a one-line
// message: control characters are written as \uXXXX.
TEST(SweepSpec, KeyWithANewlineGivesAOneLineMessage) {
  ojson s = spec_with(ojson::object({{"safety.d_r", {0.4, 0.5}}}));
  s["\nbase"] = 1;
  const std::string e = error_of(s);
  EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  EXPECT_NE(e.find("\\u000abase"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
}
}  // namespace
}  // namespace flockbox
