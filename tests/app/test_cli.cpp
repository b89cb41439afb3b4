#include "app/cli.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <fstream>
#include <sstream>
#include <tuple>
#include <vector>

#include <nlohmann/json.hpp>

#include <signal.h>
#include <stdlib.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <sstream>
#include <thread>

#include "strict_csv.hpp"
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

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Entries of `dir` whose name contains ".tmp" (temporaries), recursively.
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) out.push_back(e.path().string());
  return out;
}

int frame_count(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames")) n += e.path().extension() == ".png";
  return n;
}

// A long run (filter off, 3 agents) in a forked child; returns its pid once its staging folder exists.
pid_t start_long_run(const fs::path& scenario, const fs::path& out) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::_exit(run({"run", scenario.string(), "--out", out.string(), "--quiet", "--no-plots", "--steps", "50000000"}));
  }
  std::string prefix(1, '.');
  prefix += out.filename().string() + ".tmp-" + std::to_string(pid) + "-";
  const auto t0 = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60)) {
    for (const auto& e : fs::directory_iterator(out.parent_path()))
      if (e.path().filename().string().rfind(prefix, 0) == 0 && fs::exists(e.path() / "trace")) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));  // well inside the run
        return pid;
      }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ::kill(pid, SIGKILL);
  return -1;
}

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

// Issue 24 item 10: nothing given is silently dropped or misnamed. Each is one line, exit 2, naming
// the key, the value and the rule; nothing is written.
TEST(Cli, GivenValuesAreNeverSilentlyDroppedOrMisnamed) {
  const auto dir = fbtest::scratch_dir("cli_item10");
  std::ofstream(dir / "s.json") << kGood;
  const std::string families = (fbtest::source_dir() / "assets/families/mission_quick.json").string();
  const std::string good = kGood;
  auto with = [&](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  std::ofstream(dir / "dt_tiny.json") << with("\"steps\": 50", "\"steps\": 50, \"dt\": 1e-320");
  std::ofstream(dir / "dt_null.json") << with("\"steps\": 50", "\"steps\": 50, \"dt\": null");
  fs::create_symlink(dir / "loop.json", dir / "loop.json");
  const std::string s = (dir / "s.json").string(), out = (dir / "out").string(), ev = (dir / "ev").string();
  // {args, parts the one line must contain}
  const std::vector<std::pair<std::vector<std::string>, std::vector<std::string>>> cases = {
      {{"eval", families, "--out", ev, "--timeout", "-5"}, {"'--timeout' = -5", ">= 0"}},
      {{"eval", families, "--out", ev, "--filters", ""}, {"'--filters' = \"\"", "non-empty"}},
      {{"eval", families, "--out", ev, "--seeds", ""}, {"'--seeds' = \"\"", "non-empty"}},
      {{"run", s, "--out", out, "--quiet", "--set", "dt=1e999"}, {"'dt' = 1e999", "out of range"}},
      {{"run", (dir / "loop.json").string(), "--out", out, "--quiet"}, {"loop.json", "a symlink loop"}},
      {{"run", (dir / "dt_tiny.json").string(), "--out", out, "--quiet"}, {"'dt' = 1e-320", "[1e-06, 0.1]"}},
      {{"run", (dir / "dt_null.json").string(), "--out", out, "--quiet"}, {"'dt' = null", "not null"}},
      {{"frobnicate"}, {"run, render, reproduce, sweep, eval, list, keys"}},
  };
  for (const auto& [args, parts] : cases) {
    SCOPED_TRACE(args[0] + " " + args.back());
    const auto [rc, err] = run_capturing(args);
    EXPECT_EQ(rc, 2) << err;
    for (const auto& p : parts) EXPECT_NE(err.find(p), std::string::npos) << "'" << p << "' missing in: " << err;
    EXPECT_EQ(err.find("no such file"), std::string::npos) << err;
    EXPECT_EQ(err.find("must be a number\n"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(ev));
  }
  fs::remove_all(dir);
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

// --threads N runs the per-agent stages on N threads: the same trace as one thread; 0 is refused (exit 2).
TEST(Cli, ThreadsKeepTheTraceAndZeroIsRefused) {
  const auto dir = fbtest::scratch_dir("cli_threads");
  std::ofstream(dir / "s.json") << kGood;
  auto hash_of = [&](const std::string& threads) {
    const auto out = dir / ("out" + threads);
    EXPECT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--no-plots", "--threads", threads}), 0);
    std::ifstream in(out / "summary.json");
    return nlohmann::json::parse(in).at("trace_hash").get<std::string>();
  };
  EXPECT_EQ(hash_of("1"), hash_of("2"));
  const auto [rc, err] = run_capturing({"run", (dir / "s.json").string(), "--threads", "0"});
  EXPECT_EQ(rc, 2);
  EXPECT_NE(err.find("--threads"), std::string::npos) << err;
}

// A re-run into a finished folder that is interrupted (SIGINT, SIGTERM) or killed (SIGKILL) leaves
// the previous run exactly as it was; after SIGINT/SIGTERM no temporary is left, after SIGKILL the
// next run removes it.
TEST(Cli, KilledOrInterruptedReRunKeepsThePreviousRun) {
  const auto dir = fbtest::scratch_dir("cli_kill");
  std::ofstream(dir / "s.json") << kGood;
  const auto out = dir / "out";
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--no-plots"}), 0);
  const std::string summary = slurp(out / "summary.json"), trace = slurp(out / "trace" / "agents.csv");
  const std::string resolved = slurp(out / "scenario.resolved.json");
  for (const int sig : {SIGINT, SIGTERM, SIGKILL}) {
    SCOPED_TRACE(strsignal(sig));
    const pid_t pid = start_long_run(dir / "s.json", out);
    ASSERT_GT(pid, 0) << "the re-run did not start";
    ::kill(pid, sig);
    int status = 0;
    ::waitpid(pid, &status, 0);
    if (sig == SIGKILL) {
      EXPECT_TRUE(WIFSIGNALED(status));
    } else {
      ASSERT_TRUE(WIFEXITED(status));
      EXPECT_EQ(WEXITSTATUS(status), 128 + sig);
      EXPECT_EQ(temporaries(dir), std::vector<std::string>{});
    }
    EXPECT_EQ(slurp(out / "summary.json"), summary);
    EXPECT_EQ(slurp(out / "trace" / "agents.csv"), trace);
    EXPECT_EQ(slurp(out / "scenario.resolved.json"), resolved);
  }
  EXPECT_FALSE(temporaries(dir).empty()) << "SIGKILL leaves the staging folder";
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--no-plots"}), 0);
  EXPECT_EQ(temporaries(dir), std::vector<std::string>{}) << "the next run removes a killed run's leftovers";
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

// A full disk in the middle of a re-run: the run fails with a clear error, the previous run stays and
// no temporary is left. Needs a small tmpfs, so root (CI runs as root).
TEST(Cli, DiskFullReRunKeepsThePreviousRun) {
  const auto dir = fbtest::scratch_dir("cli_full");
  std::ofstream(dir / "s.json") << kGood;
  const auto mnt = dir / "mnt";
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=512k") != 0)
    GTEST_SKIP() << "cannot mount a 512 KB tmpfs (needs root): " << std::strerror(errno);
  struct Unmount {
    fs::path p;
    ~Unmount() { ::umount2(p.c_str(), MNT_DETACH); }
  } unmount{mnt};
  const auto out = mnt / "out";
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--no-plots"}), 0);
  const std::string summary = slurp(out / "summary.json"), trace = slurp(out / "trace" / "agents.csv");
  testing::internal::CaptureStderr();
  const int code = run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--no-plots", "--steps", "20000"});
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(code, 1) << err;
  EXPECT_NE(err.find("No space left on device"), std::string::npos) << err;
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_EQ(slurp(out / "trace" / "agents.csv"), trace);
  EXPECT_EQ(temporaries(mnt), std::vector<std::string>{});
}

TEST(Cli, FrameOptionsNeedFrames) {
  const auto dir = fbtest::scratch_dir("cli_frames");
  std::ofstream(dir / "s.json") << kGood;
  for (const std::vector<std::string>& extra : {std::vector<std::string>{"--every", "10"}, {"--size", "64x64"}, {"--video"}}) {
    SCOPED_TRACE(extra.front());
    std::vector<std::string> args = {"run", (dir / "s.json").string(), "--out", (dir / "o").string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    testing::internal::CaptureStderr();
    EXPECT_EQ(run(args), 2);
    const std::string err = testing::internal::GetCapturedStderr();
    EXPECT_NE(err.find(extra.front() + " needs --frames"), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(dir / "o"));
  }
}

// --every counts simulation steps in both `run` and `render`, whatever the recording interval; a
// re-render replaces frames/ whole; render refuses a folder that is not a finished run.
TEST(Cli, EveryMeansStepsInRunAndRenderAndRenderNeedsAFinishedRun) {
  const auto dir = fbtest::scratch_dir("cli_every");
  std::ofstream(dir / "s.json") << kGood;
  const auto out = dir / "out";
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--frames", "--every", "10",
                 "--size", "64x64", "--set", "record_every=5"}),
            0);
  const int live = frame_count(out);
  EXPECT_EQ(live, 6);  // steps 0, 10, 20, 30, 40 and the last (49)
  ASSERT_EQ(run({"render", out.string(), "--every", "10", "--size", "64x64"}), 0);
  EXPECT_EQ(frame_count(out), live);
  ASSERT_EQ(run({"render", out.string(), "--every", "25", "--size", "64x64"}), 0);
  EXPECT_EQ(frame_count(out), 3) << "no stale frame of the earlier interval stays";  // 0, 25, 49

  fs::create_directories(dir / "unfinished");
  fs::copy(out / "scenario.resolved.json", dir / "unfinished" / "scenario.resolved.json");
  fs::copy(out / "trace", dir / "unfinished" / "trace");
  testing::internal::CaptureStderr();
  EXPECT_EQ(run({"render", (dir / "unfinished").string()}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("no summary.json"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir / "unfinished" / "final.png"));

  // Issue 34 item 7: a summary.json replaced by junk is refused too, before anything is drawn.
  std::ofstream(dir / "unfinished" / "summary.json") << "junk";
  testing::internal::CaptureStderr();
  EXPECT_EQ(run({"render", (dir / "unfinished").string()}), 2);
  const std::string junk = testing::internal::GetCapturedStderr();
  EXPECT_NE(junk.find("summary.json' is not a run summary"), std::string::npos) << junk;
  EXPECT_FALSE(fs::exists(dir / "unfinished" / "final.png"));
}

TEST(Cli, PlotsAndFinalPngGetAProgressLine) {
  const auto dir = fbtest::scratch_dir("cli_plots");
  std::ofstream(dir / "s.json") << kGood;
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  EXPECT_EQ(run({"run", (dir / "s.json").string(), "--out", (dir / "out").string()}), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("cli: writing final.png and plots/ ... done in "), std::string::npos) << err;
  EXPECT_TRUE(fs::exists(dir / "out" / "final.png"));
}

TEST(Cli, ListAndKeysShowWhatIsShipped) {
  testing::internal::CaptureStdout();
  EXPECT_EQ(run({"list", "--assets", (fbtest::source_dir() / "assets").string()}), 0);
  const std::string list = testing::internal::GetCapturedStdout();
  for (const char* what : {"default.json", "fig3", "fig8_connectivity_preserved.json", "clutter_default.json",
                           "A leader seeks the source"})
    EXPECT_NE(list.find(what), std::string::npos) << what << "\n" << list;
  testing::internal::CaptureStdout();
  EXPECT_EQ(run({"keys", "safety"}), 0);
  const std::string keys = testing::internal::GetCapturedStdout();
  EXPECT_NE(keys.find("safety.filter"), std::string::npos) << keys;
  EXPECT_NE(keys.find("one of \"off\", \"paper\", \"flockbox\""), std::string::npos) << keys;
  EXPECT_NE(keys.find("safety.flockbox.margin"), std::string::npos) << keys;
  EXPECT_EQ(run({"list", "--assets", "/no/such/assets"}), 2);
}

TEST(Cli, RunHelpSaysWhichOptionsNeedFrames) {
  testing::internal::CaptureStdout();
  run({"run", "--help"});
  const std::string help = testing::internal::GetCapturedStdout();
  for (const char* opt : {"--every", "--size", "--video"}) {
    const auto at = help.find(std::string(opt) + " ");
    ASSERT_NE(at, std::string::npos) << opt << "\n" << help;
    EXPECT_NE(help.substr(at, help.find('\n', at) - at).find("with --frames"), std::string::npos) << opt;
  }
}

// Every CSV the commands write (run traces, a sweep's tables, eval's tables with ok and failed rows)
// parses as RFC 4180 with one field per header name in every row. eval's results.csv had 27 header
// names and 29 fields per row (issue 24).
TEST(Cli, EveryCsvWrittenHasOneFieldPerHeaderNameInEveryRow) {
  const auto dir = fbtest::scratch_dir("cli_csv");
  std::ofstream(dir / "s.json") << kGood;
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", (dir / "run").string(), "--no-plots", "--quiet"}), 0);
  nlohmann::json sweep = {{"name", "csv"},
                          {"base", nlohmann::json::parse(kGood)},
                          {"axes", {{"safety.filter", {"off", "paper"}}}},
                          {"seeds", {1, 2}}};
  std::ofstream(dir / "sweep.json") << sweep.dump();
  const std::string families = (fbtest::source_dir() / "assets/families/mission_quick.json").string();
  testing::internal::CaptureStdout();  // eval prints its scorecard
  testing::internal::CaptureStderr();
  const int sweep_rc = run({"sweep", (dir / "sweep.json").string(), "--out", (dir / "sweep").string(), "--jobs", "2"});
  const int eval_rc = run({"eval", families, "--seeds", "1", "--jobs", "2", "--no-plots", "--out", (dir / "eval").string()});
  // A timeout no run meets: every row is a failed one.
  const int failed_rc = run({"eval", families, "--seeds", "1", "--jobs", "2", "--no-plots", "--timeout", "0.001",
                             "--out", (dir / "eval_failed").string()});
  const std::string err = testing::internal::GetCapturedStderr();
  testing::internal::GetCapturedStdout();
  ASSERT_EQ(sweep_rc, 0) << err;
  ASSERT_EQ(eval_rc, 0) << err;
  ASSERT_EQ(failed_rc, 0) << err;
  std::vector<std::string> checked;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".csv") continue;
    SCOPED_TRACE(e.path().string());
    const fbtest::CsvRecords records = fbtest::parse_csv_strict(slurp(e.path()));
    ASSERT_GE(records.size(), 2u) << "a header and at least one row";
    for (std::size_t i = 1; i < records.size(); ++i)
      ASSERT_EQ(records[i].size(), records[0].size()) << "row " << i << " of " << records.size() - 1;
    checked.push_back(fs::relative(e.path(), dir).string());
  }
  for (const char* must : {"run/trace/agents.csv", "run/trace/edges.csv", "sweep/results.csv", "sweep/aggregate.csv",
                           "eval/results.csv", "eval/scorecard.csv", "eval_failed/results.csv"})
    EXPECT_NE(std::find(checked.begin(), checked.end(), must), checked.end()) << must << " was not written";
  const auto failed = fbtest::parse_csv_strict(slurp(dir / "eval_failed" / "results.csv"));
  ASSERT_GE(failed.size(), 2u);
  const auto status = std::find(failed[0].begin(), failed[0].end(), "status") - failed[0].begin();
  EXPECT_EQ(failed[1].at(static_cast<std::size_t>(status)), "failed");
  fs::remove_all(dir);
}

// --seed, --set seed= and eval --seeds share one rule: an integer in [0, 2^64 - 1]. --seed -1 used to
// run seed 2^64 - 1 and --seed 2^64 was capped, silently (issue 24).
TEST(Cli, SeedsOutsideZeroToTwoToTheSixtyFourAreRefusedByValue) {
  const auto dir = fbtest::scratch_dir("cli_seed");
  std::ofstream(dir / "s.json") << kGood;
  const std::string rule = "a seed must be an integer in [0, 18446744073709551615] (2^64 - 1)";
  for (const char* bad : {"-1", "18446744073709551616", "1.5", "7x"}) {
    SCOPED_TRACE(bad);
    const auto out = dir / "out";
    auto [rc, err] = run_capturing({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--seed", bad});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_EQ(err, "flockbox run: error: --seed \"" + std::string(bad) + "\": " + rule + "\n");
    std::tie(rc, err) =
        run_capturing({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--set", std::string("seed=") + bad});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_NE(err.find("'seed'"), std::string::npos) << err;
    EXPECT_NE(err.find(rule), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    std::tie(rc, err) = run_capturing({"eval", (fbtest::source_dir() / "assets/families/mission_quick.json").string(),
                                       "--seeds", bad, "--out", (dir / "eval").string()});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_NE(err.find(bad), std::string::npos) << err;
    EXPECT_NE(err.find(rule), std::string::npos) << err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_FALSE(fs::exists(dir / "eval"));
  }
  const auto [rc, err] = run_capturing(
      {"run", (dir / "s.json").string(), "--out", (dir / "max").string(), "--quiet", "--no-plots", "--seed", "18446744073709551615"});
  ASSERT_EQ(rc, 0) << err;
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "max" / "summary.json"))["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  fs::remove_all(dir);
}

// Links planted in a finished run folder are never written through by `render` (issue 24): a plots/ or
// frames/ that is a link is refused (exit 2, one line, the target untouched), a link at the old
// temporary name final.png.tmp keeps its target's bytes.
TEST(Cli, RenderNeverWritesThroughPlantedLinks) {
  const auto dir = fbtest::scratch_dir("cli_links");
  std::ofstream(dir / "s.json") << kGood;
  const auto out = dir / "out";
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--no-plots"}), 0);
  std::ofstream(dir / "victim") << "precious";
  fs::create_directories(dir / "elsewhere");
  for (const char* sub : {"plots", "frames"}) {
    SCOPED_TRACE(sub);
    fs::remove_all(out / sub);
    fs::create_directory_symlink(dir / "elsewhere", out / sub);
    const auto [rc, err] = run_capturing({"render", out.string(), "--size", "64x64"});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_EQ(err, "flockbox render: error: '" + (out / sub).string() +
                       "' is a symbolic link: render writes only into the run folder itself; remove the link\n");
    EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
    fs::remove(out / sub);
  }
  fs::create_symlink(dir / "victim", out / "final.png.tmp");
  testing::internal::CaptureStdout();
  const auto [rc, err] = run_capturing({"render", out.string(), "--size", "64x64"});
  testing::internal::GetCapturedStdout();
  ASSERT_EQ(rc, 0) << err;
  EXPECT_EQ(slurp(dir / "victim"), "precious");
  EXPECT_TRUE(fs::is_regular_file(out / "final.png"));
  EXPECT_TRUE(fs::is_empty(dir / "elsewhere"));
  fs::remove_all(dir);
}

// --out that is a link to a run folder, or a link loop, is refused before the simulation: exit 2, one
// line (it used to fail with exit 1 after the whole run; issue 24).
TEST(Cli, OutThatIsASymlinkOrALinkLoopIsRefusedAtStart) {
  const auto dir = fbtest::scratch_dir("cli_outlink");
  std::ofstream(dir / "s.json") << kGood;
  ASSERT_EQ(run({"run", (dir / "s.json").string(), "--out", (dir / "real").string(), "--quiet", "--no-plots"}), 0);
  const std::string before = slurp(dir / "real" / "summary.json");
  fs::create_directory_symlink(dir / "real", dir / "link");
  fs::create_symlink(dir / "loop", dir / "loop");
  // {--out, what the line says}
  for (const auto& [out, says] : {std::pair{dir / "link", std::string("is a symbolic link (to '")},
                                  std::pair{fs::path((dir / "link").string() + "/"), std::string("is a symbolic link (to '")},
                                  std::pair{dir / "loop", std::string("is a symbolic link loop")},
                                  std::pair{dir / "loop" / "sub", std::string("Too many levels of symbolic links")}}) {
    SCOPED_TRACE(out.string());
    // 10^7 steps: had the check come after the simulation, this test would not finish.
    const auto [rc, err] = run_capturing({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet",
                                          "--no-plots", "--steps", "10000000"});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_NE(err.find(says), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  EXPECT_EQ(slurp(dir / "real" / "summary.json"), before);
  fs::remove_all(dir);
}

// A std::bad_alloc that reaches the top (here: the address space capped below what a dense scenario
// needs, with memory_limit_mb raised past it) is one line and exit 1, not a raw "std::bad_alloc".
TEST(Cli, OutOfMemoryIsOneLineAndExitOne) {
  const auto dir = fbtest::scratch_dir("cli_oom");
  const int n = 16000, k = 127;
  nlohmann::json init = nlohmann::json::array();
  for (int i = 0; i < n; ++i) init.push_back({(i % k - 63) * 0.3, (i / k - 63) * 0.3, 0.0});
  const nlohmann::json doc = {{"name", "dense"}, {"steps", 3}, {"memory_limit_mb", 1000000},
                              {"agents", {{"count", n}, {"radius", 0.05}, {"leader", 63 * k + 63}, {"initial", init}}},
                              {"followers", {{"law", "orientation_based"}, {"d_star", 1.0}}},
                              {"graph", {{"type", "dynamic"}, {"r", 8.0}}},
                              {"safety", {{"filter", "flockbox"}, {"d_r", 0.5}}}};
  std::ofstream(dir / "dense.json") << doc.dump();
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (!std::freopen((dir / "err.txt").c_str(), "w", stderr)) ::_exit(90);
    const rlimit cap{800u << 20, 800u << 20};  // about 4 GB would be needed
    if (::setrlimit(RLIMIT_AS, &cap) != 0) ::_exit(91);
    const int rc = run({"run", (dir / "dense.json").string(), "--out", (dir / "out").string(), "--quiet", "--no-plots"});
    std::fflush(stderr);
    ::_exit(rc);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const std::string err = slurp(dir / "err.txt");
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status) << "\n" << err;
  EXPECT_EQ(WEXITSTATUS(status), 1) << err;
  EXPECT_EQ(err.rfind("flockbox: error: out of memory (std::bad_alloc): ", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// Issue 24 item 9: one folder rule for every command. `run` replaces only a folder it made (summary.json)
// and only when everything in it is its own; `sweep`/`eval` refuse a non-empty folder without sweep.json.
// Each refusal is one line, exit 2, and the user's file is still there.
TEST(Cli, OnlyAFolderThisProgramMadeIsReplacedAndOnlyItsOwnFiles) {
  const auto dir = fbtest::scratch_dir("cli_folder_rule");
  std::ofstream(dir / "s.json") << kGood;
  const std::string s = (dir / "s.json").string();
  const auto out = dir / "out";
  ASSERT_EQ(run({"run", s, "--out", out.string(), "--quiet", "--no-plots"}), 0);
  ASSERT_EQ(run({"run", s, "--out", out.string(), "--quiet", "--no-plots"}), 0) << "a re-run replaces its own folder";
  std::ofstream(out / "notes.txt") << "mine";
  auto [rc, err] = run_capturing({"run", s, "--out", out.string(), "--quiet", "--no-plots"});
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("holds 'notes.txt', which flockbox did not write"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(slurp(out / "notes.txt"), "mine");
  fs::remove(out / "notes.txt");
  // Issue 34 item 2: a regular file with the name of one of our folders (frames, plots) is the user's, and so
  // is a link of any name.
  for (const char* name : {"frames", "plots"}) {
    std::ofstream(out / name) << "mine";
    std::tie(rc, err) = run_capturing({"run", s, "--out", out.string(), "--quiet", "--frames", "--size", "64x64"});
    EXPECT_EQ(rc, 2) << name << ": " << err;
    EXPECT_NE(err.find(std::string("holds '") + name + "', which flockbox did not write"), std::string::npos) << err;
    EXPECT_EQ(slurp(out / name), "mine");
    fs::remove(out / name);
  }
  fs::create_symlink(dir / "s.json", out / "final.png");
  std::tie(rc, err) = run_capturing({"run", s, "--out", out.string(), "--quiet", "--no-plots"});
  EXPECT_EQ(rc, 2) << err;
  EXPECT_TRUE(fs::is_symlink(out / "final.png"));
  fs::remove(out / "final.png");
  ASSERT_EQ(run({"run", s, "--out", out.string(), "--quiet", "--no-plots"}), 0) << "its own folder again";
  // A scenario.resolved.json alone does not make a folder ours (it used to: the user's files went).
  const auto half = dir / "half";
  fs::create_directories(half);
  std::ofstream(half / "scenario.resolved.json") << "{}";
  std::ofstream(half / "thesis.tex") << "mine";
  std::tie(rc, err) = run_capturing({"run", s, "--out", half.string(), "--quiet", "--no-plots"});
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("no summary.json"), std::string::npos) << err;
  EXPECT_EQ(slurp(half / "thesis.tex"), "mine");
  // sweep and eval: a non-empty folder they did not make is refused before any run.
  const auto user = dir / "user";
  fs::create_directories(user);
  std::ofstream(user / "thesis.tex") << "mine";
  std::tie(rc, err) = run_capturing(
      {"eval", (fbtest::source_dir() / "assets/families/mission_quick.json").string(), "--out", user.string(), "--seeds", "1"});
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("holds no sweep.json"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  std::tie(rc, err) = run_capturing({"sweep", (fbtest::source_dir() / "assets/sweeps/clutter_default.json").string(),
                                     "--out", user.string()});
  EXPECT_EQ(rc, 2) << err;
  EXPECT_NE(err.find("holds no sweep.json"), std::string::npos) << err;
  EXPECT_EQ(std::vector<fs::path>(fs::directory_iterator(user), fs::directory_iterator()).size(), 1u);
  EXPECT_EQ(slurp(user / "thesis.tex"), "mine");
  fs::remove_all(dir);
}

namespace {

// Every entry below `dir` (folders as "<path>/") with the bytes of each file: equal snapshots = a folder
// left byte-identical.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> m;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string rel = fs::relative(e.path(), dir).string();
    if (e.is_directory()) m[rel + "/"] = "";
    else m[rel] = slurp(e.path());
  }
  return m;
}

// The same text without its line number `k` (0 = the header).
std::string without_line(const std::string& text, int k) {
  std::size_t start = 0;
  for (int i = 0; i < k; ++i) start = text.find('\n', start) + 1;
  return text.substr(0, start) + text.substr(text.find('\n', start) + 1);
}

// A finished run of kGood with frames every `every` steps at 64x64 in a fresh scratch folder `tag`: its folder.
fs::path run_with_frames(const std::string& tag, const std::string& every) {
  const auto dir = fbtest::scratch_dir(tag);
  std::ofstream(dir / "s.json") << kGood;
  const auto out = dir / "out";
  EXPECT_EQ(run({"run", (dir / "s.json").string(), "--out", out.string(), "--quiet", "--frames", "--every", every,
                 "--size", "64x64"}),
            0);
  return out;
}

// `flockbox render ARGS...` with stdout (its "rendered" line) swallowed: the exit code and stderr.
std::pair<int, std::string> render_quietly(std::vector<std::string> args) {
  args.insert(args.begin(), "render");
  testing::internal::CaptureStdout();
  auto res = run_capturing(std::move(args));
  testing::internal::GetCapturedStdout();
  return res;
}

}  // namespace

// A render killed between moving frames/ aside and finishing leaves .frames.old-<pid> (issue 24, item 7):
// the next render recovers it (the old set replaces a partial frames/; a stale one next to a complete set
// is removed) and says so in one line; no .frames.old-* is left behind.
TEST(Cli, InterruptedRenderLeftoversAreRecovered) {
  const auto out = run_with_frames("cli_frames_old", "25");
  auto leftovers = [&] {
    int k = 0;
    for (const auto& e : fs::directory_iterator(out)) k += e.path().filename().string().rfind(".frames.old-", 0) == 0;
    return k;
  };
  // Killed mid-render: the complete old set aside, a partial new frames/ without the completion mark.
  fs::rename(out / "frames", out / ".frames.old-999999");
  fs::create_directories(out / "frames");
  std::ofstream(out / "frames" / "partial.png") << "x";
  testing::internal::CaptureStderr();
  ASSERT_EQ(run({"render", out.string(), "--every", "25", "--size", "64x64"}), 0);
  std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("restored frames/"), std::string::npos) << err;
  EXPECT_EQ(leftovers(), 0);
  EXPECT_FALSE(fs::exists(out / "frames" / "partial.png"));
  EXPECT_TRUE(fs::exists(out / "frames" / ".complete"));
  // Killed after the new set was complete: the stale old set is removed.
  fs::create_directories(out / ".frames.old-999998");
  std::ofstream(out / ".frames.old-999998" / "old.png") << "x";
  testing::internal::CaptureStderr();
  ASSERT_EQ(run({"render", out.string(), "--every", "25", "--size", "64x64"}), 0);
  err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("removed 1 stale frame set"), std::string::npos) << err;
  EXPECT_EQ(leftovers(), 0);
}


// `render` reads and checks the whole trace before it writes anything (issue 34, item 2): with one row
// removed from agents.csv or edges.csv cut mid-row, it exits 1 with one line naming the file and leaves the
// run folder byte-identical (it used to write 2 of 11 frames, or one, and then fail).
TEST(Cli, RenderOfABadTraceWritesNothing) {
  const auto out = run_with_frames("cli_render_bad_trace", "5");
  const fs::path agents = out / "trace" / "agents.csv", edges = out / "trace" / "edges.csv";
  const std::string agents_text = slurp(agents), edges_text = slurp(edges);
  const long agent_rows = std::count(agents_text.begin(), agents_text.end(), '\n') - 1;
  ASSERT_GT(agent_rows, 30);
  ASSERT_GT(std::count(edges_text.begin(), edges_text.end(), '\n'), 30);
  std::size_t cut = edges_text.size() * 6 / 10;
  while (edges_text[cut - 1] == '\n' || edges_text[cut] == '\n') --cut;  // mid-row
  const std::vector<std::tuple<std::string, fs::path, std::string>> cases = {
      {"agents row removed", agents, without_line(agents_text, static_cast<int>(agent_rows * 6 / 10))},
      {"edges cut mid-row", edges, edges_text.substr(0, cut)},
  };
  // With no frames/ yet (a run without --frames): the partial frames of a failed render used to stay.
  fs::remove_all(out / "frames");
  for (const auto& [name, file, text] : cases) {
    SCOPED_TRACE(name);
    { std::ofstream(file, std::ios::binary | std::ios::trunc) << text; }
    const auto before = snapshot(out);
    const auto [rc, err] = render_quietly({out.string(), "--every", "5", "--size", "64x64"});
    EXPECT_EQ(rc, 1) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_NE(err.find(file.string()), std::string::npos) << err;
    EXPECT_TRUE(snapshot(out) == before) << "render wrote into the folder of a bad trace";
    { std::ofstream(file, std::ios::binary | std::ios::trunc) << (file == agents ? agents_text : edges_text); }
  }
  // The same folder with its trace whole renders.
  EXPECT_EQ(render_quietly({out.string(), "--every", "5", "--size", "64x64"}).first, 0);
  fs::remove_all(out.parent_path());
}

// `render` never deletes what flockbox did not make (issue 34, item 2): a user's regular file named frames
// or plots, or a file of theirs inside frames/ (which a render replaces whole), is refused with exit 2 and
// one line naming it, and the folder is left byte-identical. A file named frames is not in the way of a
// render without frames.
TEST(Cli, RenderRefusesAUsersFileNamedFramesOrPlots) {
  const auto out = run_with_frames("cli_render_user_files", "25");
  const auto expect_refused = [&](const fs::path& named, const std::string& rule) {
    const auto before = snapshot(out);
    const auto [rc, err] = render_quietly({out.string(), "--size", "64x64"});
    EXPECT_EQ(rc, 2) << err;
    EXPECT_EQ(err.rfind("flockbox render: error: '" + named.string() + "' " + rule, 0), 0u) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    EXPECT_TRUE(snapshot(out) == before) << "render changed the folder it refused";
  };
  std::ofstream(out / "frames" / "notes.txt") << "my notes";
  expect_refused(out / "frames" / "notes.txt", "was not written by flockbox");
  EXPECT_EQ(slurp(out / "frames" / "notes.txt"), "my notes");
  fs::remove_all(out / "frames");
  std::ofstream(out / "frames") << "my frames";
  expect_refused(out / "frames", "is a file, not a folder flockbox made");
  EXPECT_EQ(slurp(out / "frames"), "my frames");
  const auto [rc, err] = render_quietly({out.string(), "--no-frames", "--size", "64x64"});
  EXPECT_EQ(rc, 0) << err;
  EXPECT_EQ(slurp(out / "frames"), "my frames");
  fs::remove(out / "frames");
  fs::remove_all(out / "plots");
  std::ofstream(out / "plots") << "my plots";
  expect_refused(out / "plots", "is a file, not a folder flockbox made");
  EXPECT_EQ(slurp(out / "plots"), "my plots");
  EXPECT_FALSE(fs::exists(out / "frames")) << "nothing was written before the refusal";
  fs::remove_all(out.parent_path());
}
