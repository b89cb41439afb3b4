#include "sim/run.hpp"

#include <gtest/gtest.h>

#include <filesystem>

#include "io/csv.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "sim/trace_recorder.hpp"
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
  const auto summary = run_scenario(small(), o);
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

TEST(Run, AKilledRunLeavesNoSummaryAndNoHalfTrace) {
  const auto dir = fbtest::scratch_dir("run_killed");
  RunOptions o;
  o.out_dir = dir;
  // A run that dies mid-way (the observer throws at step 50, as a crash would stop it).
  o.observer = [](const Simulation& sim, bool) {
    if (sim.steps_done() == 50) throw std::runtime_error("killed");
  };
  EXPECT_THROW(run_scenario(small(), o), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  EXPECT_FALSE(fs::exists(dir / "trace/agents.csv"));
  EXPECT_FALSE(fs::exists(dir / "trace/edges.csv"));
  // A stale summary from an earlier finished run in the same folder is removed at the start.
  RunOptions ok;
  ok.out_dir = dir;
  run_scenario(small(), ok);
  ASSERT_TRUE(fs::exists(dir / "summary.json"));
  EXPECT_THROW(run_scenario(small(), o), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
}

TEST(Run, SameSeedSameTraceOtherSeedOtherTrace) {
  const auto a = fbtest::scratch_dir("det_a"), b = fbtest::scratch_dir("det_b"), c = fbtest::scratch_dir("det_c");
  RunOptions oa, ob, oc;
  oa.out_dir = a;
  ob.out_dir = b;
  oc.out_dir = c;
  oc.seed = 99;
  const auto sa = run_scenario(small(), oa);
  const auto sb = run_scenario(small(), ob);
  const auto sc = run_scenario(small(), oc);
  std::printf("observed trace hash: %s\n", sa["trace_hash"].get<std::string>().c_str());
  EXPECT_EQ(sa["trace_hash"], sb["trace_hash"]);
  EXPECT_NE(sa["trace_hash"], sc["trace_hash"]);
}
