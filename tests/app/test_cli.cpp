#include "app/cli.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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
