#include "flockbox_source_dir.hpp"
#include "app/sweep_runner.hpp"

#include "scenario/scenario_error.hpp"
#include "sim/interrupt.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sched.h>
#include <sys/mount.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>
#include <vector>

namespace flockbox {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

ojson tiny_sweep() {
  return ojson::parse(R"({
    "name": "tiny",
    "base": {
      "name": "tiny", "seed": 1, "dt": 0.01, "steps": 200,
      "field": {"type": "quadratic", "H": [[1, 0], [0, 1]], "center": [0, 0]},
      "agents": {"count": 3, "radius": 0.05, "random": {"region": [2, 2, 4, 4], "min_gap": 0.2}},
      "followers": {"law": "orientation_based", "d_star": 1.0},
      "graph": {"type": "dynamic", "r": 10},
      "safety": {"filter": "off", "d_r": 0.5}
    },
    "axes": {"safety.filter": ["off", "paper"]},
    "seeds": {"count": 3, "start": 1}
  })");
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path temp_dir(const std::string& tag) {
  const fs::path d = fs::temp_directory_path() / ("flockbox_sweep_" + std::to_string(::getpid()) + "_" + tag);
  fs::remove_all(d);
  return d;
}

int count_results(const SweepSpec& s, const fs::path& out) {
  int n = 0;
  for (const auto& r : s.runs) n += fs::exists(out / r.folder / "result.json");
  return n;
}

SweepOptions quiet(const fs::path& out, int jobs = 1) {
  SweepOptions o;
  o.out = out;
  o.jobs = jobs;
  o.progress = false;
  o.use_mpi = false;
  return o;
}

TEST(SweepRunner, KilledSweepResumesToIdenticalResults) {
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  ASSERT_EQ(spec.runs.size(), 6u);
  const fs::path full = temp_dir("full"), cut = temp_dir("cut");

  const SweepReport ref = run_sweep(spec, quiet(full, 2));
  EXPECT_EQ(ref.executed, 6);
  EXPECT_EQ(ref.failed, 0);
  const std::string reference = slurp(full / "results.csv");
  EXPECT_EQ(std::count(reference.begin(), reference.end(), '\n'), 7);  // header + 6 rows
  for (const auto& r : spec.runs) EXPECT_TRUE(fs::exists(full / r.folder / "summary.json")) << r.folder;

  // Interrupted: a child process runs the sweep (slowed down) and is SIGKILLed after the first result.
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    SweepOptions o = quiet(cut);
    o.before_run = [](const SweepRun&) { std::this_thread::sleep_for(std::chrono::milliseconds(300)); };
    try {
      run_sweep(spec, o);
    } catch (...) {
    }
    ::_exit(0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (count_results(spec, cut) == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the orphaned run dies with its parent
  const int done = count_results(spec, cut);
  ASSERT_GE(done, 1);
  ASSERT_LT(done, 6) << "the sweep finished before it was killed";
  EXPECT_FALSE(fs::exists(cut / "results.csv"));
  std::map<std::string, std::string> before;
  for (const auto& r : spec.runs)
    if (fs::exists(cut / r.folder / "result.json")) before[r.folder] = slurp(cut / r.folder / "result.json");

  const SweepReport resumed = run_sweep(spec, quiet(cut, 2));
  EXPECT_EQ(resumed.skipped, done);
  EXPECT_EQ(resumed.executed, 6 - done);
  for (const auto& [folder, text] : before) EXPECT_EQ(slurp(cut / folder / "result.json"), text) << folder;
  EXPECT_EQ(slurp(cut / "results.csv"), reference);

  // A third call has nothing to do and rewrites the same file; --merge rebuilds it too.
  EXPECT_EQ(run_sweep(spec, quiet(cut)).executed, 0);
  fs::remove(cut / "results.csv");
  const SweepReport merged = merge_sweep(cut);
  EXPECT_EQ(merged.total, 6);
  EXPECT_EQ(slurp(cut / "results.csv"), reference);
  const auto agg = load_sweep_aggregates(cut);
  ASSERT_EQ(agg.size(), 2u);
  EXPECT_EQ(agg[0].n, 3);

  // Shards 0/2 and 1/2 into one folder: each writes its own table (never results.csv, which a
  // concurrent shard would overwrite); --merge gives the same results.csv.
  const fs::path sharded = temp_dir("shard");
  SweepOptions s0 = quiet(sharded), s1 = quiet(sharded);
  s0.shard = "0/2";
  s1.shard = "1/2";
  EXPECT_EQ(run_sweep(spec, s0).executed, 3);
  EXPECT_EQ(run_sweep(spec, s1).executed, 3);
  EXPECT_FALSE(fs::exists(sharded / "results.csv"));
  EXPECT_FALSE(fs::exists(sharded / "aggregate.csv"));
  auto lines = [](const std::string& t) { return std::count(t.begin(), t.end(), '\n'); };
  for (const char* f : {"results.shard-0-of-2.csv", "results.shard-1-of-2.csv"})
    EXPECT_EQ(lines(slurp(sharded / f)), 4) << f;  // header + its own 3 rows
  EXPECT_EQ(run_sweep(spec, s1).executed, 0);      // a resumed shard rewrites only its own table
  EXPECT_EQ(lines(slurp(sharded / "results.shard-1-of-2.csv")), 4);
  EXPECT_FALSE(fs::exists(sharded / "results.csv"));
  merge_sweep(sharded);
  EXPECT_EQ(slurp(sharded / "results.csv"), reference);
  fs::remove_all(full);
  fs::remove_all(cut);
  fs::remove_all(sharded);
}

// A typo in an axis key (or any invalid axis value) is refused before the first run, with one
// line naming the cell and the key; nothing is written.
TEST(SweepRunner, InvalidCellsAreRefusedBeforeAnyRun) {
  for (const auto& [key, value] : {std::pair<std::string, ojson>{"safety.filtr", ojson::array({"off", "paper"})},
                                   std::pair<std::string, ojson>{"safety.d_r", ojson::array({0.5, 2.0})}}) {
    SCOPED_TRACE(key);
    ojson j = tiny_sweep();
    j["axes"] = {{key, value}};
    const SweepSpec spec = parse_sweep_spec(j, "tiny.json");
    const fs::path out = temp_dir("invalid");
    try {
      run_sweep(spec, quiet(out));
      ADD_FAILURE() << "accepted";
    } catch (const ScenarioError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(key.substr(key.find('.') + 1)), std::string::npos) << what;
      EXPECT_NE(what.find("cell '"), std::string::npos) << what;
      EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    }
    EXPECT_FALSE(fs::exists(out)) << "nothing may be written";
    const fs::path dir = temp_dir("invalid_main");
    fs::create_directories(dir);
    std::ofstream(dir / "s.json") << j.dump();
    SweepOptions o;
    o.spec = (dir / "s.json").string();
    o.out = dir / "out";
    o.progress = false;
    o.use_mpi = false;
    EXPECT_EQ(sweep_main(o), 2);
    EXPECT_FALSE(fs::exists(dir / "out"));
    fs::remove_all(dir);
  }
}

// Every failed run records why; a resume retries the environmental failures (disk full, killed
// from outside) and the crashes (a bug, or a run folder disturbed from outside: issue 34), and keeps the
// others.
TEST(SweepRunner, FailureKindsAreRecordedAndEnvironmentalFailuresRetried) {
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  ASSERT_EQ(spec.runs.size(), 6u);
  const fs::path out = temp_dir("fail");
  SweepOptions o = quiet(out, 2);
  o.timeout = 1.5;
  o.before_run = [](const SweepRun& r) {
    if (r.index == 0) std::this_thread::sleep_for(std::chrono::seconds(30));  // hang
    if (r.index == 1) std::abort();                                           // crash
    if (r.index == 2) ::raise(SIGKILL);                                       // as the OOM killer would
    if (r.index == 3) throw std::runtime_error(std::string("write failed for 'x': ") + std::strerror(ENOSPC));
  };
  const SweepReport rep = run_sweep(spec, o);
  EXPECT_EQ(rep.executed, 6);
  EXPECT_EQ(rep.failed, 4);
  auto result = [&](int i) { return nlohmann::json::parse(slurp(out / spec.runs[i].folder / "result.json")); };
  EXPECT_EQ(result(0)["failure"], "timeout") << result(0);
  EXPECT_NE(result(0)["error"].get<std::string>().find("timeout"), std::string::npos) << result(0);
  EXPECT_EQ(result(1)["failure"], "crash") << result(1);
  EXPECT_NE(result(1)["error"].get<std::string>().find("signal 6"), std::string::npos) << result(1);
  EXPECT_EQ(result(2)["failure"], "environment") << result(2);
  EXPECT_NE(result(2)["error"].get<std::string>().find("signal 9"), std::string::npos) << result(2);
  EXPECT_EQ(result(3)["failure"], "environment") << result(3);
  for (int i : {4, 5}) EXPECT_EQ(result(i)["status"], "ok");
  EXPECT_NE(slurp(out / "results.csv").find(",failed,environment,"), std::string::npos);

  o.before_run = nullptr;  // the environment is fine again, the crash is gone
  const SweepReport resumed = run_sweep(spec, o);
  EXPECT_EQ(resumed.executed, 3);
  EXPECT_EQ(resumed.failed, 1);
  for (int i : {1, 2, 3}) EXPECT_EQ(result(i)["status"], "ok") << result(i);
  EXPECT_EQ(result(0)["failure"], "timeout");
  fs::remove_all(out);
}

// SIGINT to a sweep: runs in flight stop and are not recorded, no temporary is left, exit 130, and
// the same command resumes to the uninterrupted results.
// Issue 34 item 6: a finished run whose summary.json was truncated, emptied or deleted afterwards is run
// again on resume (with a warning), not scored from its result.json alone.
TEST(SweepRunner, ResumeRunsAgainARunWhoseSummaryWasDamaged) {
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  const fs::path out = temp_dir("damaged");
  ASSERT_EQ(run_sweep(spec, quiet(out)).executed, 6);
  const std::string reference = slurp(out / "results.csv");
  const std::string full = slurp(out / spec.runs[0].folder / "summary.json");
  {
    std::ofstream(out / spec.runs[0].folder / "summary.json") << full.substr(0, full.size() / 2);  // truncated
    std::ofstream(out / spec.runs[1].folder / "summary.json");                                    // empty
  }
  fs::remove(out / spec.runs[2].folder / "summary.json");  // deleted
  const SweepReport again = run_sweep(spec, quiet(out));
  EXPECT_EQ(again.executed, 3);
  EXPECT_EQ(again.skipped, 3);
  // Rewritten by the run (timings aside, the same summary).
  EXPECT_EQ(nlohmann::json::parse(slurp(out / spec.runs[0].folder / "summary.json"))["mission"],
            nlohmann::json::parse(full)["mission"]);
  EXPECT_EQ(slurp(out / "results.csv"), reference);
  EXPECT_EQ(run_sweep(spec, quiet(out)).executed, 0);  // intact now: nothing to do
}

TEST(SweepRunner, InterruptedSweepStopsCleanlyAndResumes) {
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  const fs::path full = temp_dir("int_full"), cut = temp_dir("int_cut");
  run_sweep(spec, quiet(full, 2));
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    SweepOptions o = quiet(cut, 2);
    o.command = "eval";  // the message names the command that was interrupted (it said "sweep" for an eval)
    o.before_run = [](const SweepRun&) { std::this_thread::sleep_for(std::chrono::milliseconds(300)); };
    try {
      run_sweep(spec, o);
    } catch (const Interrupted& e) {
      std::ofstream(cut.string() + ".what") << e.what();
      ::_exit(e.exit_code());
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (count_results(spec, cut) == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  const std::string what = slurp(cut.string() + ".what");
  EXPECT_EQ(what.rfind("eval " + spec.name + " interrupted by SIGINT", 0), 0u) << what;
  fs::remove(cut.string() + ".what");
  const int done = count_results(spec, cut);
  EXPECT_GE(done, 1);
  EXPECT_LT(done, 6);
  for (const auto& e : fs::recursive_directory_iterator(cut))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  EXPECT_EQ(run_sweep(spec, quiet(cut, 2)).executed, 6 - done);
  EXPECT_EQ(slurp(cut / "results.csv"), slurp(full / "results.csv"));
  fs::remove_all(full);
  fs::remove_all(cut);
}

// Runs sweep_main(o) in a forked child with stderr captured, killed after `limit` (a hang fails
// the test instead of hanging it). Returns the exit status (-1: it hung) and the stderr lines.
struct ChildResult {
  int code = -1;
  std::vector<std::string> lines;
};
ChildResult sweep_main_in_child(const SweepOptions& o, const fs::path& err_file,
                                const std::function<void()>& setup = {},
                                std::chrono::seconds limit = std::chrono::seconds(60)) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::FILE* f = std::freopen(err_file.c_str(), "w", stderr);
    if (!f) ::_exit(90);
    if (setup) setup();
    const int rc = sweep_main(o);
    std::fflush(stderr);
    ::_exit(rc);
  }
  ChildResult res;
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() - t0 > limit) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return res;  // hung
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  res.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  std::istringstream in(slurp(err_file));
  for (std::string l; std::getline(in, l);) res.lines.push_back(l);
  return res;
}

// A sweep slowed down (800 ms a run) in a forked child; returns its pid once it holds the lock on `out`
// and has written its plan.
pid_t start_slow_sweep(const SweepSpec& spec, const fs::path& out, const std::string& shard = "") {
  const pid_t pid = ::fork();
  if (pid == 0) {
    SweepOptions o = quiet(out);
    o.shard = shard;
    o.before_run = [](const SweepRun&) { std::this_thread::sleep_for(std::chrono::milliseconds(800)); };
    try {
      run_sweep(spec, o);
    } catch (...) {
      ::_exit(1);
    }
    ::_exit(0);
  }
  const fs::path lock = out / (shard.empty() ? ".flockbox.lock" : ".flockbox.lock.shard-" + shard.substr(0, 1) + "-of-" +
                                                                      shard.substr(2));
  const auto t0 = std::chrono::steady_clock::now();
  while ((slurp(lock).find("pid " + std::to_string(pid) + " ") == std::string::npos || !fs::exists(out / "sweep.json")) &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(30))
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// The message of the std::invalid_argument a session into `out` is refused with ("" if it was not).
std::string refused(const SweepSpec& spec, SweepOptions o) {
  try {
    if (o.merge)
      merge_sweep(o.out, o);
    else
      run_sweep(spec, o);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// Two sessions started into one folder (issue 34): the second is refused in one line naming the holder
// (exit 2) and the first one's results are those of a sweep alone, without a false crash. The shards of
// one plan still run side by side; the same shard twice, a shard of another split, or a whole-folder
// session beside a shard, is refused.
TEST(SweepRunner, ASecondSessionInTheSameFolderIsRefusedNamingTheHolder) {
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  const fs::path dir = temp_dir("lock"), ref = dir / "ref", out = dir / "out";
  fs::create_directories(dir);
  run_sweep(spec, quiet(ref, 2));
  const std::string reference = slurp(ref / "results.csv");

  const pid_t pid = start_slow_sweep(spec, out);
  const std::string holder = "in use by pid " + std::to_string(pid) + " on host ";
  std::string why = refused(spec, quiet(out, 2));
  EXPECT_NE(why.find("key 'out' = \"" + out.string() + "\": " + holder), std::string::npos) << why;
  EXPECT_NE(why.find(": flockbox sweep, since "), std::string::npos) << why;
  SweepOptions shard = quiet(out);
  shard.shard = "1/2";
  EXPECT_NE(refused(spec, shard).find(holder), std::string::npos);
  SweepOptions merge = quiet(out);
  merge.merge = true;
  EXPECT_NE(refused(spec, merge).find(holder), std::string::npos);
  // Through sweep_main: exit 2 and one line.
  std::ofstream(dir / "s.json") << tiny_sweep().dump();
  SweepOptions cli = quiet(out);
  cli.spec = (dir / "s.json").string();
  const ChildResult second = sweep_main_in_child(cli, dir / "err.txt");
  EXPECT_EQ(second.code, 2);
  ASSERT_EQ(second.lines.size(), 1u);
  EXPECT_EQ(second.lines[0].rfind("flockbox sweep: error: key 'out' = \"" + out.string() + "\": " + holder, 0), 0u)
      << second.lines[0];
  EXPECT_EQ(wait_exit(pid), 0);
  EXPECT_EQ(slurp(out / "results.csv"), reference) << "the refused sessions disturbed the first one";
  EXPECT_FALSE(fs::exists(out / ".flockbox.lock")) << "the lock file goes with its holder";

  // Shards: 0/2 runs (slowly) while 1/2 runs beside it; 0/2 twice and a whole-folder session are refused.
  const fs::path sharded = dir / "sharded";
  const pid_t s0 = start_slow_sweep(spec, sharded, "0/2");
  const std::string s0_holder = "in use by pid " + std::to_string(s0) + " on host ";
  SweepOptions o1 = quiet(sharded), o0 = quiet(sharded);
  o1.shard = "1/2";
  o0.shard = "0/2";
  EXPECT_EQ(run_sweep(spec, o1).executed, 3);
  why = refused(spec, o0);
  EXPECT_NE(why.find(s0_holder), std::string::npos) << why;
  EXPECT_NE(why.find(": flockbox sweep --shard 0/2, since "), std::string::npos) << why;
  why = refused(spec, quiet(sharded));
  EXPECT_NE(why.find(s0_holder), std::string::npos) << why;
  SweepOptions other_split = quiet(sharded);
  other_split.shard = "1/3";  // runs 1 and 4, of which 4 is shard 0/2's
  why = refused(spec, other_split);
  EXPECT_NE(why.find(s0_holder), std::string::npos) << why;
  EXPECT_EQ(wait_exit(s0), 0);
  merge_sweep(sharded);
  EXPECT_EQ(slurp(sharded / "results.csv"), reference);
  fs::remove_all(dir);
}

// A result.json that cannot be written (here: its name is taken by a folder, which fails as root
// too) stops the sweep with one line and exit 1. It used to hang for ever: the reaped child stayed
// in the pool, and the clean-up waited for it (issue 24).
TEST(SweepRunner, UnwritableResultStopsWithOneLineInsteadOfHanging) {
  const fs::path dir = temp_dir("unwritable");
  fs::create_directories(dir);
  std::ofstream(dir / "s.json") << tiny_sweep().dump();
  SweepOptions o = quiet(dir / "out", 2);
  o.spec = (dir / "s.json").string();
  o.before_run = [out = o.out](const SweepRun& r) {
    if (r.index == 0) {
      fs::create_directories(out / r.folder / "result.json" / "taken");
      ::_exit(0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // one run still in flight
  };
  const ChildResult res = sweep_main_in_child(o, dir / "err.txt");
  ASSERT_NE(res.code, -1) << "the sweep hung after a failed write of result.json";
  EXPECT_EQ(res.code, 1);
  ASSERT_EQ(res.lines.size(), 1u) << slurp(dir / "err.txt");
  EXPECT_NE(res.lines[0].find("cannot record run 0"), std::string::npos) << res.lines[0];
  EXPECT_NE(res.lines[0].find("result.json"), std::string::npos) << res.lines[0];
  fs::remove_all(dir);
}

// The issue's reproduction: a sweep on a small tmpfs that fills up (a private mount namespace, so
// nothing outside the test sees it). Skipped where mounting is not permitted.
TEST(SweepRunner, FullDiskStopsWithOneLineInsteadOfHanging) {
  const fs::path dir = temp_dir("fulldisk");
  fs::create_directories(dir / "mnt");
  std::ofstream(dir / "s.json") << tiny_sweep().dump();
  SweepOptions o = quiet(dir / "mnt" / "out", 1);
  o.spec = (dir / "s.json").string();
  o.before_run = [mnt = dir / "mnt"](const SweepRun& r) {
    if (r.index != 2) return;
    std::ofstream fill(mnt / "filler", std::ios::binary);  // the disk fills up during the sweep
    const std::string block(64 * 1024, 'x');
    while (fill.write(block.data(), static_cast<std::streamsize>(block.size())) && fill.flush()) {
    }
  };
  const fs::path mnt = dir / "mnt";
  const ChildResult res = sweep_main_in_child(o, dir / "err.txt", [mnt] {
    if (::unshare(CLONE_NEWNS) != 0 || ::mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
        ::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=1m") != 0)
      ::_exit(77);
  });
  fs::remove_all(dir);
  if (res.code == 77) GTEST_SKIP() << "cannot mount a private tmpfs here (needs CAP_SYS_ADMIN)";
  ASSERT_NE(res.code, -1) << "the sweep hung on a full disk";
  EXPECT_EQ(res.code, 1);
  ASSERT_EQ(res.lines.size(), 1u);
  EXPECT_NE(res.lines[0].find(std::strerror(ENOSPC)), std::string::npos) << res.lines[0];
}

TEST(SweepRunner, SweepMainExitCodesAndOptions) {
  EXPECT_EQ(parse_shard("1/3"), (std::pair<int, int>{1, 3}));
  EXPECT_THROW(parse_shard("3/3"), std::invalid_argument);
  EXPECT_THROW(parse_shard("a/3"), std::invalid_argument);
  EXPECT_THROW(parse_shard("1/3x"), std::invalid_argument);
  SweepOptions o;
  o.spec = "/no/such/sweep.json";
  o.progress = false;
  EXPECT_EQ(sweep_main(o), 2);
  o = SweepOptions{};
  o.merge = true;
  o.spec = "/no/such/folder";
  o.progress = false;
  EXPECT_EQ(sweep_main(o), 2);
  const fs::path dir = temp_dir("main");
  fs::create_directories(dir);
  std::ofstream(dir / "s.json") << tiny_sweep().dump();
  o = SweepOptions{};
  o.spec = (dir / "s.json").string();
  o.out = dir / "out";
  o.jobs = 0;
  o.progress = false;
  EXPECT_EQ(sweep_main(o), 2);
  o.jobs = 2;
  EXPECT_EQ(sweep_main(o), 0);
  EXPECT_TRUE(fs::exists(dir / "out" / "aggregate.csv"));
  // A different plan in the same folder is refused.
  ojson other = tiny_sweep();
  other["seeds"] = {7};
  std::ofstream(dir / "s2.json") << other.dump();
  o.spec = (dir / "s2.json").string();
  EXPECT_EQ(sweep_main(o), 2);
  fs::remove_all(dir);
}

TEST(SweepRunner, ShippedClutterSweepParses) {
  const fs::path p = fs::path(FLOCKBOX_SOURCE_DIR) / "assets" / "sweeps" / "clutter_default.json";
  const fs::path cwd = fs::current_path();
  fs::current_path(FLOCKBOX_SOURCE_DIR);
  try {
    const SweepSpec s = load_sweep_spec(p.string());
    EXPECT_GE(s.cells.size(), 4u);
    EXPECT_LE(s.runs.size(), 400u);
  } catch (const std::exception& e) {
    ADD_FAILURE() << e.what();
  }
  fs::current_path(cwd);
}

// Runs only under mpirun (skipped otherwise); .ci/run:
//   mpirun --allow-run-as-root --oversubscribe -np 2 build/tests/app/test_sweep_runner
//          --gtest_filter=SweepRunner.MpiMasterWorkerMatchesLocal
TEST(SweepRunner, MpiMasterWorkerMatchesLocal) {
  const char* size = std::getenv("OMPI_COMM_WORLD_SIZE");
  const char* rank = std::getenv("OMPI_COMM_WORLD_RANK");
  if (!size || !rank || std::atoi(size) < 2) GTEST_SKIP() << "not launched by mpirun with -np >= 2";
  const char* job = std::getenv("OMPI_MCA_ess_base_jobid");
  const fs::path dir = fs::temp_directory_path() / (std::string("flockbox_mpi_sweep_") + (job ? job : "0"));
  const fs::path mpi_out = dir / "mpi";
  fs::create_directories(dir);
  const std::string spec_file = (dir / std::string("spec_").append(rank).append(".json")).string();
  std::ofstream(spec_file) << tiny_sweep().dump();
  SweepOptions o;
  o.spec = spec_file;
  o.out = mpi_out;
  o.progress = false;
  // Each run leaves a mark naming the rank that ran it: rank 0 must work too, not only dispatch.
  const fs::path marks = dir / "marks";
  fs::create_directories(marks);
  o.before_run = [marks](const SweepRun& r) {
    std::ofstream(marks / ("rank" + std::string(std::getenv("OMPI_COMM_WORLD_RANK")) + "_run" + std::to_string(r.index)));
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // give every rank a share
  };
  const int code = sweep_main(o);  // MPI_Init .. MPI_Finalize inside
  ASSERT_EQ(code, 0);
  if (std::atoi(rank) != 0) return;
  int by_rank0 = 0, by_others = 0;
  for (const auto& e : fs::directory_iterator(marks))
    (e.path().filename().string().rfind("rank0_", 0) == 0 ? by_rank0 : by_others)++;
  EXPECT_EQ(by_rank0 + by_others, 6);
  EXPECT_GT(by_rank0, 0) << "rank 0 only dispatched";
  EXPECT_GT(by_others, 0);
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  const fs::path local = dir / "local";
  run_sweep(spec, quiet(local, 2));
  EXPECT_EQ(count_results(spec, mpi_out), 6);
  EXPECT_EQ(slurp(mpi_out / "results.csv"), slurp(local / "results.csv"));
  fs::remove_all(dir);
}

// Issue 34 item 6: a corrupt sweep.json on resume is one line naming the file, never a raw JSON exception.
TEST(SweepRunner, ACorruptPlanIsNamedNotARawException) {
  const SweepSpec spec = parse_sweep_spec(tiny_sweep(), "tiny.json");
  for (const char* junk : {"{\"axes\": [", "[]"}) {
    SCOPED_TRACE(junk);
    const fs::path out = temp_dir("corrupt_plan");
    fs::create_directories(out);
    std::ofstream(out / "sweep.json") << junk;
    try {
      (void)run_sweep(spec, quiet(out));
      ADD_FAILURE() << "ran over a corrupt sweep.json";
    } catch (const std::invalid_argument& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find("sweep.json"), std::string::npos) << m;
      EXPECT_NE(m.find("not a sweep plan flockbox wrote"), std::string::npos) << m;
      EXPECT_EQ(m.find("json.exception"), std::string::npos) << m;
    }
    fs::remove_all(out);
  }
}

}  // namespace
}  // namespace flockbox
