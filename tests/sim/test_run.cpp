#include "sim/run.hpp"

#include <gtest/gtest.h>

#include <signal.h>

#include <filesystem>
#include <cstring>
#include <fstream>

#include "io/atomic_file.hpp"
#include "io/csv.hpp"
#include "io/hdf5_table.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/interrupt.hpp"
#include "sim/simulation.hpp"
#include "summary_json.hpp"
#include "sim/summary.hpp"
#include "sim/trace_recorder.hpp"
#include "sim/trace_tables.hpp"
#include "test_paths.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {
nlohmann::json small() {
  auto d = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  d["steps"] = 120;
  d["record_every"] = 10;
  return d;
}
}  // namespace

TEST(Run, WritesTraceAndSummary) {
  const auto dir = fbtest::scratch_dir("run");
  RunOptions o;
  o.out_dir = dir;
  const auto summary = to_json(run_scenario(small(), o));
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  ASSERT_TRUE(fs::exists(dir / "scenario.resolved.json"));
  const auto agents = read_csv((dir / "trace/agents.csv").string());
  // Steps 0, 10, ..., 110 and the last step 119.
  EXPECT_EQ(agents.rows.size(), 13u * summary["n"].get<size_t>());
  EXPECT_EQ(agents.header.front(), "step");
  const auto edges = read_csv((dir / "trace/edges.csv").string());
  EXPECT_GT(edges.rows.size(), 0u);
  EXPECT_EQ(summary["steps"], 120);
  EXPECT_EQ(summary["trace_hash"].get<std::string>().size(), 16u);
  for (const auto& e : fs::recursive_directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(Run, AFailedRunLeavesNothingAndThePreviousRunSurvives) {
  const auto dir = fbtest::scratch_dir("run_killed") / "out";
  RunOptions o;
  o.out_dir = dir;
  // A run that dies mid-way (the observer throws at step 50, as a crash would stop it).
  o.observer = [](const Simulation& sim, bool) {
    if (sim.steps_done() == 50) throw std::runtime_error("killed");
  };
  EXPECT_THROW(run_scenario(small(), o), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir)) << "a failed first run leaves no run folder";
  // A finished run, then a failing re-run into the same folder: the first run is untouched.
  RunOptions ok;
  ok.out_dir = dir;
  run_scenario(small(), ok);
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  const std::string summary = read_file(dir / "summary.json"), trace = read_file(dir / "trace/agents.csv");
  auto other = small();
  other["steps"] = 90;  // a different run: its files must not appear next to the old ones
  EXPECT_THROW(run_scenario(other, o), std::runtime_error);
  EXPECT_EQ(read_file(dir / "summary.json"), summary);
  EXPECT_EQ(read_file(dir / "trace/agents.csv"), trace);
  EXPECT_EQ(read_file(dir / "scenario.resolved.json").find("\"steps\": 90"), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
  // A successful re-run replaces the whole folder (no stale file of the old run stays).
  std::ofstream(dir / "trace" / "stale.csv") << "old";
  run_scenario(other, ok);
  EXPECT_FALSE(fs::exists(dir / "trace" / "stale.csv"));
  EXPECT_NE(read_file(dir / "scenario.resolved.json").find("\"steps\": 90"), std::string::npos);
  for (const auto& e : fs::directory_iterator(dir.parent_path())) EXPECT_EQ(e.path(), dir) << "no sibling left";
}

// A follower 100 m away (complete graph, no filter): its first command asks for ~5 m in one step.
// Before: World::step refused the step, the run ended with exit 1 and no summary.json. Now the command
// is held at Box2D's cap, the run goes on and the summary says so.
TEST(Run, AFarAwayAgentRunsToTheEndAndTheSummarySaysItsCommandsWereHeld) {
  const auto dir = fbtest::scratch_dir("run_far_agent");
  nlohmann::json d = {{"name", "far_agent"},
                      {"steps", 200},
                      {"agents", {{"count", 3}, {"radius", 0.05}, {"initial", {{0, 0, 0}, {1, 0, 0}, {100, 0, 0}}}}},
                      {"followers", {{"law", "orientation_free"}, {"d_star", 1.0}}},
                      {"graph", {{"type", "complete"}}}};
  RunOptions o;
  o.out_dir = dir;
  nlohmann::json summary;
  ASSERT_NO_THROW(summary = to_json(run_scenario(d, o)));
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_EQ(summary["steps"], 200);
  const auto& cap = summary["step_cap"];
  EXPECT_GT(cap["held_commands"].get<long>(), 0);
  EXPECT_EQ(cap["first_agent"], 2);
  EXPECT_EQ(cap["first_time"], 0.0);
  EXPECT_GT(cap["first_move"].get<double>(), 2.0);
  EXPECT_NE(format_summary(summary).find("HELD at Box2D's per-step cap"), std::string::npos) << format_summary(summary);
  // The shipped default runs within the caps: nothing held.
  RunOptions p;
  p.out_dir = fbtest::scratch_dir("run_far_agent_plain");
  const auto plain = to_json(run_scenario(small(), p));
  EXPECT_EQ(plain["step_cap"]["held_commands"], 0);
  EXPECT_TRUE(plain["step_cap"]["first_agent"].is_null());
}

TEST(Run, RefusesToReplaceAFolderThatIsNotARun) {
  const auto dir = fbtest::scratch_dir("run_notarun");
  std::ofstream(dir / "notes.txt") << "mine";
  RunOptions o;
  o.out_dir = dir;
  EXPECT_THROW(run_scenario(small(), o), RunFolderError);
  EXPECT_TRUE(fs::exists(dir / "notes.txt"));
  std::ofstream(dir / "afile") << "x";
  o.out_dir = dir / "afile";
  EXPECT_THROW(run_scenario(small(), o), RunFolderError);
}

TEST(Run, SigintAndSigtermStopAtAStepBoundaryAndLeaveTheFolderAsItWas) {
  for (const int sig : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(sig);
    const auto dir = fbtest::scratch_dir("run_sig") / "out";
    RunOptions o;
    o.out_dir = dir;
    run_scenario(small(), o);
    const std::string before = read_file(dir / "summary.json");
    long stopped_at = -1;
    o.observer = [&](const Simulation& sim, bool) {
      if (sim.steps_done() == 40) ::raise(sig);  // delivered now; the run stops before the next step
      stopped_at = sim.steps_done();
    };
    try {
      run_scenario(small(), o);
      ADD_FAILURE() << "not interrupted";
    } catch (const Interrupted& e) {
      EXPECT_EQ(e.signal(), sig);
      EXPECT_EQ(e.exit_code(), 128 + sig);
      EXPECT_NE(std::string(e.what()).find("at step 40 of 120"), std::string::npos) << e.what();
    }
    EXPECT_EQ(stopped_at, 40);
    EXPECT_EQ(read_file(dir / "summary.json"), before);
    for (const auto& e : fs::directory_iterator(dir.parent_path())) EXPECT_EQ(e.path(), dir) << "no temporary left";
    // The handlers are gone with the run: the default action would apply again.
    struct sigaction now {};
    ::sigaction(sig, nullptr, &now);
    EXPECT_EQ(now.sa_handler, SIG_DFL);
  }
}

TEST(Run, SameSeedSameTraceOtherSeedOtherTrace) {
  const auto a = fbtest::scratch_dir("det_a"), b = fbtest::scratch_dir("det_b"), c = fbtest::scratch_dir("det_c");
  RunOptions oa, ob, oc;
  oa.out_dir = a;
  ob.out_dir = b;
  oc.out_dir = c;
  oc.seed = 99;
  const auto sa = to_json(run_scenario(small(), oa));
  const auto sb = to_json(run_scenario(small(), ob));
  const auto sc = to_json(run_scenario(small(), oc));
  std::printf("observed trace hash: %s\n", sa["trace_hash"].get<std::string>().c_str());
  EXPECT_EQ(sa["trace_hash"], sb["trace_hash"]);
  EXPECT_NE(sa["trace_hash"], sc["trace_hash"]);
}

// Issue 33: trace_format = "hdf5" writes trace/trace.h5 (datasets /agents and /edges) instead of the two CSV
// files, holding exactly the CSV trace's values (every column, doubles bit for bit) with the same trace_hash.
TEST(Run, Hdf5TraceHoldsExactlyTheCsvTrace) {
  const auto base = fbtest::scratch_dir("run_hdf5");
  RunOptions csv, h5;
  csv.out_dir = base / "csv";
  h5.out_dir = base / "h5";
  h5.overrides = {"trace_format=hdf5"};
  const auto sc = to_json(run_scenario(small(), csv));
  const auto sh = to_json(run_scenario(small(), h5));
  EXPECT_EQ(sc["trace_hash"], sh["trace_hash"]) << "the hash is of the recorded values' CSV text, whatever the format";
  EXPECT_FALSE(sh["trace_hash"].get<std::string>().empty());
  EXPECT_FALSE(fs::exists(h5.out_dir / "trace/agents.csv"));
  EXPECT_FALSE(fs::exists(h5.out_dir / "trace/edges.csv"));
  EXPECT_FALSE(fs::exists(csv.out_dir / "trace/trace.h5"));
  std::vector<std::string> in_trace;
  for (const auto& e : fs::directory_iterator(h5.out_dir / "trace")) in_trace.push_back(e.path().filename().string());
  EXPECT_EQ(in_trace, std::vector<std::string>{"trace.h5"}) << "no temporary left";
  EXPECT_EQ(read_scenario_json((h5.out_dir / "scenario.resolved.json").string()).at("trace_format"), "hdf5");

  for (const TraceTable t : {TraceTable::kAgents, TraceTable::kEdges}) {
    SCOPED_TRACE(trace_table_name(t));
    const CsvTable c = read_csv(trace_csv_path(csv.out_dir, t).string());
    ASSERT_GT(c.rows.size(), 10u);
    // Cell by cell as text (doubles in shortest round-trip form: equal text, equal double).
    const auto r = open_trace_table(h5.out_dir, t);
    EXPECT_EQ(r->header(), c.header);
    std::vector<std::string> cells;
    for (size_t k = 0; k < c.rows.size(); ++k) {
      ASSERT_TRUE(r->next(cells)) << "row " << k;
      ASSERT_EQ(cells, c.rows[k]) << "row " << k;
    }
    EXPECT_FALSE(r->next(cells));
    // And as the stored numbers: every numeric column, bit for bit.
    const auto cols = read_hdf5_numeric_columns(trace_h5_path(h5.out_dir), trace_table_name(t));
    ASSERT_EQ(cols.size(), c.header.size() - (t == TraceTable::kAgents ? 1 : 0));  // all but role
    for (const auto& [name, values] : cols) {
      const auto col = static_cast<size_t>(c.column(name));
      ASSERT_EQ(values.size(), c.rows.size()) << name;
      for (size_t k = 0; k < values.size(); ++k) {
        const double want = to_double(c.rows[k][col]);
        ASSERT_EQ(std::memcmp(&values[k], &want, sizeof want), 0) << name << " row " << k << ": " << values[k] << " vs " << want;
      }
    }
  }
  fs::remove_all(base);
}
