#include "app/eval_runner.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <sstream>
#include <thread>

#include "test_paths.hpp"

namespace flockbox {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string quick_file() { return (fbtest::source_dir() / "assets/families/mission_quick.json").string(); }

EvalOptions quick(const fs::path& out, int jobs = 2) {
  EvalOptions o;
  o.families = quick_file();
  o.out = out;
  o.jobs = jobs;
  o.progress = false;
  return o;
}

SweepOptions tables_only(const fs::path& out) {
  SweepOptions o;
  o.out = out;
  o.progress = false;
  o.use_mpi = false;
  o.write_tables = [](const SweepSpec& plan, const std::vector<RunRecord>& records, const fs::path& dir) {
    write_eval_tables(plan, records, dir);
  };
  return o;
}

int count_results(const SweepSpec& s, const fs::path& out) {
  int n = 0;
  for (const auto& r : s.runs) n += fs::exists(out / r.folder / "result.json");
  return n;
}

// Runs the whole quick benchmark (the family file shipped for ctest) end to end through eval_main.
TEST(EvalRunner, QuickBenchmarkEndToEnd) {
  const fs::path out = fbtest::scratch_dir("eval_quick");
  ASSERT_EQ(eval_main(quick(out)), 0);
  const std::string results = slurp(out / "results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 1 + 2 * 2 * 3);  // header + families x seeds x filters
  EXPECT_EQ(results.find(",failed,"), std::string::npos) << results;
  const std::string card = slurp(out / "scorecard.csv");
  EXPECT_EQ(std::count(card.begin(), card.end(), '\n'), 1 + 2 * 3 + 3);  // cells + one pooled row per filter
  const std::string md = slurp(out / "scorecard.md");
  for (const char* f : {"| off |", "| paper |", "| flockbox |", "quick_quadratic_forest", "quick_logcosh_force"})
    EXPECT_NE(md.find(f), std::string::npos) << f;
  for (const char* p : {"success_rate.png", "violation_rate.png", "time_ratio.png"})
    EXPECT_GT(fs::file_size(out / "plots" / p), 1000u) << p;
  // Every run's summary has the mission block the tables come from.
  const auto summary = nlohmann::json::parse(slurp(out / "runs/family=quick_logcosh_force,filter=paper/2/summary.json"));
  EXPECT_TRUE(summary["mission"].is_object());
  EXPECT_EQ(summary["filter"], "paper");
  fs::remove_all(out);
}

// Killed in the middle, resumed: byte-identical results.csv; shards merged: the same again.
TEST(EvalRunner, KilledEvaluationResumesToIdenticalResults) {
  const FamilySet set = load_families(quick_file());
  const SweepSpec spec = eval_plan(set, {"off", "flockbox"}, {1, 2});
  ASSERT_EQ(spec.runs.size(), 8u);
  const fs::path full = fbtest::scratch_dir("eval_full"), cut = fbtest::scratch_dir("eval_cut");
  run_sweep(spec, tables_only(full));
  const std::string reference = slurp(full / "results.csv");
  EXPECT_EQ(std::count(reference.begin(), reference.end(), '\n'), 9);

  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    SweepOptions o = tables_only(cut);
    o.before_run = [](const SweepRun&) { std::this_thread::sleep_for(std::chrono::milliseconds(300)); };
    try {
      run_sweep(spec, o);
    } catch (...) {
    }
    ::_exit(0);
  }
  const auto t0 = std::chrono::steady_clock::now();
  while (count_results(spec, cut) == 0 && std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  const int done = count_results(spec, cut);
  ASSERT_GE(done, 1);
  ASSERT_LT(done, 8);
  const SweepReport resumed = run_sweep(spec, tables_only(cut));
  EXPECT_EQ(resumed.skipped, done);
  EXPECT_EQ(slurp(cut / "results.csv"), reference);

  const fs::path sharded = fbtest::scratch_dir("eval_shard");
  for (const char* sh : {"0/3", "1/3", "2/3"}) {
    SweepOptions o = tables_only(sharded);
    o.shard = sh;
    run_sweep(spec, o);
  }
  fs::remove(sharded / "results.csv");
  merge_sweep(sharded, tables_only(sharded));
  EXPECT_EQ(slurp(sharded / "results.csv"), reference);
  for (const auto& d : {full, cut, sharded}) fs::remove_all(d);
}

// Two evals started into one --out (issue 34): the second is refused at once (exit 2, one line naming the
// first one's pid) and the first one's results hold no false crash (they used to: both ran every run in the
// same folders).
TEST(EvalRunner, ASecondEvalIntoTheSameFolderIsRefused) {
  const fs::path out = fbtest::scratch_dir("eval_twice");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::cout.setstate(std::ios::failbit);  // the scorecard
    ::_exit(eval_main(quick(out, 1)));
  }
  // Frozen as soon as it holds the folder (SIGSTOP), so that the second eval surely meets it there; it
  // may be writing sweep.json at that instant, which the second must not take for a user's file.
  const auto t0 = std::chrono::steady_clock::now();
  while (slurp(out / ".flockbox.lock").find("pid " + std::to_string(pid) + " ") == std::string::npos &&
         std::chrono::steady_clock::now() - t0 < std::chrono::seconds(60))
    std::this_thread::yield();
  ::kill(pid, SIGSTOP);
  testing::internal::CaptureStderr();
  const int second = eval_main(quick(out, 1));
  const std::string err = testing::internal::GetCapturedStderr();
  ::kill(pid, SIGCONT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  EXPECT_EQ(second, 2) << err;
  EXPECT_EQ(err.rfind("flockbox eval: error: key 'out' = \"" + out.string() + "\": in use by pid " +
                          std::to_string(pid) + " on host ",
                      0),
            0u)
      << err;
  EXPECT_NE(err.find(": flockbox eval, since "), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
  const std::string results = slurp(out / "results.csv");
  EXPECT_EQ(std::count(results.begin(), results.end(), '\n'), 1 + 2 * 2 * 3);
  EXPECT_EQ(results.find(",failed,"), std::string::npos) << results;
  fs::remove_all(out);
}

// Bad input stops with exit code 2 before anything is written.
TEST(EvalRunner, BadInputExitsTwoAndWritesNothing) {
  const fs::path scratch = fbtest::scratch_dir("eval_bad");
  auto expect_refused = [&](EvalOptions o, const std::string& tag) {
    o.out = scratch / tag;
    EXPECT_EQ(eval_main(o), 2) << tag;
    EXPECT_FALSE(fs::exists(o.out)) << tag;
  };
  EvalOptions o = quick(scratch);
  o.filters = "off,nosuchfilter";
  expect_refused(o, "filter");
  o = quick(scratch);
  o.seeds = "5-1";
  expect_refused(o, "seeds");
  o = quick(scratch);
  o.jobs = 0;
  expect_refused(o, "jobs");
  auto family_file = [&](const std::string& name, const std::string& text) {
    const fs::path p = scratch / name;
    std::ofstream(p) << text;
    return p.string();
  };
  o = quick(scratch);
  o.families = family_file("unknown_key.json", R"({"families": [{"name": "a", "n": 4, "wind": 3}]})");
  expect_refused(o, "unknown_key");
  o = quick(scratch);
  o.families = family_file("impossible.json",
                           R"({"families": [{"name": "a", "agents": {"radius": 0.2}, "band": {"d_r": [0.1, 0.3]}}]})");
  expect_refused(o, "impossible");
  o = quick(scratch);
  o.families = (scratch / "missing.json").string();
  expect_refused(o, "missing");
  fs::remove_all(scratch);
}

}  // namespace
}  // namespace flockbox

namespace flockbox {
namespace {

// `eval --merge` reads no family file: the robustness levels are kept in levels.json beside the plan, so the
// merged folder gets the same robustness figure (it used to get none).
TEST(EvalRunner, MergeDrawsTheRobustnessFigureFromTheKeptLevels) {
  const fs::path out = fbtest::scratch_dir("eval_levels") / "out";
  EvalOptions o;
  o.families = (fbtest::source_dir() / "assets/families/robustness.json").string();
  o.out = out;
  o.jobs = 2;
  o.progress = false;
  o.seeds = "1";
  o.filters = "flockbox";
  ASSERT_EQ(eval_main(o), 0);
  ASSERT_TRUE(fs::exists(out / "levels.json"));
  const auto levels = nlohmann::json::parse(slurp(out / "levels.json"));
  EXPECT_EQ(levels.size(), 12u) << levels.dump();
  fs::remove(out / "plots" / "robustness.png");
  EvalOptions m;
  m.out = out;
  m.merge = true;
  m.progress = false;
  ASSERT_EQ(eval_main(m), 0);
  EXPECT_TRUE(fs::exists(out / "plots" / "robustness.png"));
}

}  // namespace
}  // namespace flockbox
