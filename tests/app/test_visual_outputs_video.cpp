// The movie step of a run: ffmpeg is started with an argument vector, never through a shell.
#include "app/visual_outputs.hpp"

#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;

namespace {

int run(std::vector<std::string> args) {
  args.insert(args.begin(), "flockbox");
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return flockbox::run_cli(static_cast<int>(argv.size()), argv.data());
}

// A stand-in ffmpeg first on PATH: it records its arguments, one per line, and writes the output
// file (its last argument), as the real one does. It never evaluates an argument.
struct FakeFfmpeg {
  fs::path dir;
  std::string old_path;
  explicit FakeFfmpeg(const fs::path& d) : dir(d / "bin") {
    fs::create_directories(dir);
    std::ofstream(dir / "ffmpeg") << "#!/bin/sh\n"
                                     "for a in \"$@\"; do printf '%s\\n' \"$a\" >> \"$(dirname \"$0\")/args\"; done\n"
                                     "for last; do :; done\n"
                                     ": > \"$last\"\n";
    fs::permissions(dir / "ffmpeg", fs::perms::owner_all);
    old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
    ::setenv("PATH", (dir.string() + ":" + old_path).c_str(), 1);
  }
  ~FakeFfmpeg() { ::setenv("PATH", old_path.c_str(), 1); }
  std::string args() const {
    std::ifstream in(dir / "args");
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
};

const char* kScenario = R"({"name": "video", "steps": 20,
  "agents": {"count": 3, "radius": 0.05, "initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0]]},
  "followers": {"law": "orientation_based", "d_star": 1.0},
  "graph": {"type": "dynamic", "r": 10.0}, "safety": {"d_r": 0.5}})";

}  // namespace

TEST(VisualOutputs, NoShellSeesTheRunFolderPath) {
  const auto dir = fbtest::scratch_dir("video_injection");
  const FakeFfmpeg ffmpeg(dir);
  std::ofstream(dir / "s.json") << kScenario;
  // The run folder name carries a shell injection: with a shell between flockbox and ffmpeg the
  // quote closes and `touch INJECTED` runs in the working directory.
  const fs::path work = dir / "work";
  fs::create_directories(work);
  const fs::path old_cwd = fs::current_path();
  fs::current_path(work);
  const std::string out = "x';touch INJECTED;'";
  const int rc = run({"run", (dir / "s.json").string(), "--out", out, "--quiet", "--no-plots", "--no-trace", "--frames",
                      "--every", "10", "--size", "64x64", "--video"});
  fs::current_path(old_cwd);
  EXPECT_EQ(rc, 0);
  EXPECT_FALSE(fs::exists(work / "INJECTED")) << "a shell ran the scenario's text";
  EXPECT_TRUE(fs::exists(work / out / "movie.mp4"));
  const std::string args = ffmpeg.args();
  // The folder name reached ffmpeg whole, as one argument (the run may encode in a staged sibling
  // folder whose name contains it).
  EXPECT_TRUE(std::regex_search(args, std::regex(R"((^|\n)/[^\n]*x';touch INJECTED;'[^\n/]*/frames/frame_%06d\.png\n)")))
      << args;
}

TEST(VisualOutputs, AScenarioNameCannotCarryAnInjection) {
  const auto dir = fbtest::scratch_dir("video_name");
  const FakeFfmpeg ffmpeg(dir);
  std::string text = kScenario;
  text.replace(text.find("\"video\""), 7, "\"x';touch INJECTED;'\"");
  std::ofstream(dir / "s.json") << text;
  const fs::path old_cwd = fs::current_path();
  fs::current_path(dir);
  const int rc = run({"run", "s.json", "--quiet", "--frames", "--video"});
  fs::current_path(old_cwd);
  EXPECT_EQ(rc, 2);  // refused at load by the name rule, nothing written
  EXPECT_FALSE(fs::exists(dir / "INJECTED"));
  EXPECT_FALSE(fs::exists(dir / "renders"));
}

TEST(VisualOutputs, NoSourceStartsAShell) {
  // system() and popen() hand a string to /bin/sh; the project starts programs with posix_spawnp.
  const std::regex call(R"((^|[^A-Za-z0-9_])(system|popen)\s*\()");
  int files = 0;
  for (const char* top : {"src", "bench"}) {
    for (const auto& e : fs::recursive_directory_iterator(fbtest::source_dir() / top)) {
      const auto ext = e.path().extension();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".h" && ext != ".cc") continue;
      ++files;
      std::ifstream in(e.path());
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        EXPECT_FALSE(std::regex_search(line, call)) << e.path().string() << ":" << n << ": " << line;
      }
    }
  }
  EXPECT_GT(files, 50);
}
