#include "app/cli.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <tuple>
#include <vector>

#include <stdlib.h>

#include "test_paths.hpp"

namespace fs = std::filesystem;

namespace {

int run(std::vector<std::string> args) {
  args.insert(args.begin(), "flockbox");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return flockbox::run_cli(static_cast<int>(argv.size()), argv.data());
}

const char* kGood = R"({"name": "cli", "steps": 50,
  "agents": {"count": 3, "radius": 0.05, "initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0]]},
  "followers": {"law": "orientation_based", "d_star": 1.0},
  "graph": {"type": "dynamic", "r": 10.0}, "safety": {"d_r": 0.5}})";

}  // namespace

TEST(Cli, RunWritesAFinishedFolder) {
  const auto dir = fbtest::scratch_dir("cli_ok");
  std::ofstream(dir / "s.json") << kGood;
  EXPECT_EQ(run({"run", (dir / "s.json").string(), "--out", (dir / "out").string(), "--quiet", "--no-plots"}), 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir / "out" / "trace" / "agents.csv"));
}

TEST(Cli, MalformedScenariosFailWithoutCreatingTheRunFolder) {
  const auto dir = fbtest::scratch_dir("cli_bad");
  const std::string good = kGood;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"syntax", "{\"name\": \"cli\",, }"},
      {"unknown_key", with("\"steps\": 50", "\"steps\": 50, \"stpes\": 3")},
      {"r_below_d_r", with("\"r\": 10.0", "\"r\": 0.4")},
      {"overlap", with("[2, 0, 0]", "[1.01, 0, 0]")},
      {"disconnected", with("[3, 0, 0]", "[30, 0, 0]")},
  };
  for (const auto& [name, text] : cases) {
    SCOPED_TRACE(name);
    std::ofstream(dir / (name + ".json")) << text;
    const auto out = dir / ("out_" + name);
    EXPECT_EQ(run({"run", (dir / (name + ".json")).string(), "--out", out.string(), "--quiet"}), 2);
    EXPECT_FALSE(fs::exists(out)) << "a rejected scenario must not leave a run folder";
  }
}

TEST(Cli, BadSizeAndUnwritableFolderAreClearErrors) {
  const auto dir = fbtest::scratch_dir("cli_io");
  std::ofstream(dir / "s.json") << kGood;
  EXPECT_NE(run({"run", (dir / "s.json").string(), "--out", (dir / "o").string(), "--frames", "--size", "12x9000"}), 0);
  std::ofstream(dir / "afile") << "x";
  EXPECT_NE(run({"run", (dir / "s.json").string(), "--out", (dir / "afile" / "sub").string(), "--quiet"}), 0);
  EXPECT_NE(run({"render", (dir / "nowhere").string()}), 0);
  // A missing font is a clear error, not a crash.
  ::setenv("FLOCKBOX_FONT", "/no/such/font.ttf", 1);
  EXPECT_NE(run({"run", (dir / "s.json").string(), "--out", (dir / "f").string(), "--quiet"}), 0);
  ::unsetenv("FLOCKBOX_FONT");
}

namespace {

// Exit code and stderr of one CLI call.
std::pair<int, std::string> run_capturing(std::vector<std::string> args) {
  testing::internal::CaptureStderr();
  const int rc = run(std::move(args));
  return {rc, testing::internal::GetCapturedStderr()};
}

}  // namespace

TEST(Cli, BadInputIsOneNamedLineExitTwoAndNoRunFolder) {
  const auto dir = fbtest::scratch_dir("cli_named");
  const std::string good = kGood;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  // {case, file text, a part the message must contain}
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"number", "1", "must be a JSON object"},
      {"string", "\"x\"", "must be a JSON object"},
      {"array", "[]", "must be a JSON object"},
      {"overflow", with("\"steps\": 50", "\"steps\": 50, \"dt\": 1e400"), "'dt' = 1e400"},
      {"duplicate", with("\"steps\": 50", "\"steps\": 50, \"steps\": 60"), "'steps' appears twice"},
      {"render_typo", with("\"steps\": 50", "\"steps\": 50, \"render\": {\"heatmapp\": false}"), "render.heatmapp"},
      {"camera_type", with("\"steps\": 50", "\"steps\": 50, \"render\": {\"camera\": \"wide\"}"), "render.camera"},
      {"count_wrap", with("\"count\": 3", "\"count\": 4294967298"), "agents.count"},
      {"density", with("\"radius\": 0.05", "\"radius\": 0.05, \"density\": 1e308"), "agents.density"},
      {"theta", with("[1, 0, 0]", "[1, 0, 1e308]"), "agents.initial[0]"},
      {"far_x", with("[3, 0, 0]", "[1e308, 0, 0]"), "agents.initial[2]"},
      {"a_max", with("\"d_r\": 0.5", "\"d_r\": 0.5, \"a_max\": 1e300"), "safety.a_max"},
      {"k_a", with("\"steps\": 50", "\"steps\": 50, \"actuation\": {\"k_a\": 1e308}"), "actuation.k_a"},
      {"center", with("\"steps\": 50", "\"steps\": 50, \"field\": {\"center\": [1e308, 1e308]}"), "field.center"},
      {"arena", with("\"steps\": 50", "\"steps\": 50, \"world\": {\"arena\": {\"xmin\": -1e39, \"ymin\": -5, \"xmax\": 5, \"ymax\": 5}}"), "world.arena.xmin"},
      {"name", with("\"name\": \"cli\"", "\"name\": \"x';touch INJECTED;'\""), "'name'"},
  };
  for (const auto& [name, text, part] : cases) {
    SCOPED_TRACE(name);
    std::ofstream(dir / (name + ".json")) << text;
    const auto out = dir / ("out_" + name);
    const auto [rc, err] = run_capturing({"run", (dir / (name + ".json")).string(), "--out", out.string(), "--quiet"});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_FALSE(fs::exists(out)) << "a rejected scenario must not leave a run folder";
    EXPECT_NE(err.find(part), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << "one line: " << err;
    EXPECT_EQ(err.find("json.exception"), std::string::npos) << err;
  }
  // A folder given as the scenario.
  const auto [rc, err] = run_capturing({"run", dir.string(), "--out", (dir / "out_dir").string(), "--quiet"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("is a directory"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "out_dir"));
}

TEST(Cli, UnknownSubcommandIsNamed) {
  const auto [rc, err] = run_capturing({"frobnicate", "x.json"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("unknown subcommand 'frobnicate'"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  const auto [rc2, err2] = run_capturing({"run", "--no-such-flag"});
  EXPECT_EQ(rc2, 2);
  EXPECT_EQ(std::count(err2.begin(), err2.end(), '\n'), 1) << err2;
}

TEST(Cli, LargeSeedsAreKeptUnsigned) {
  const auto dir = fbtest::scratch_dir("cli_seed");
  std::ofstream(dir / "s.json") << kGood;
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", (dir / "out").string(), "--quiet", "--no-plots", "--no-trace",
                 "--seed", "9223372036854775808"}),
            0);
  std::ifstream in(dir / "out" / "scenario.resolved.json");
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("\"seed\": 9223372036854775808"), std::string::npos) << text.str().substr(0, 400);
}
