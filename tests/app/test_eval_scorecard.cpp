#include "app/eval_scorecard.hpp"

#include <gtest/gtest.h>

namespace flockbox {
namespace {

SweepSpec plan() {
  return plan_from_json({{"name", "t"},
                         {"axes", {{{"key", "family"}, {"name", "family"}, {"values", {"a", "b"}}},
                                   {{"key", "safety.filter"}, {"name", "filter"}, {"values", {"off", "x"}}}}},
                         {"seeds", {1, 2, 3}}});
}

RunRecord record(int cell, std::uint64_t seed, bool success, bool contact, double ratio) {
  RunRecord r;
  r.cell = cell;
  r.run = cell * 3 + static_cast<long>(seed) - 1;
  r.seed = seed;
  r.ok = true;
  r.steps = 100;
  r.wall_seconds = 0.5;
  MissionRecord m;
  m.judged.success = success;
  m.judged.reached = true;
  m.judged.flocked = success;
  m.judged.collision_free = !contact;
  m.judged.connected = true;
  m.judged.deadlock = false;
  m.judged.time_ratio = ratio;
  m.agent_agent_contacts = contact ? 2 : 0;
  m.band_exits.initial_edges_exited_upper = contact ? 1 : 0;
  r.mission = m;
  return r;
}

TEST(EvalScorecard, CountsRatesAndPooledRows) {
  const SweepSpec p = plan();
  std::vector<RunRecord> recs = {record(0, 1, true, false, 1.2), record(0, 2, false, true, 1.6), record(0, 3, true, false, 1.0),
                                 record(3, 1, true, false, 2.0)};
  RunRecord failed;
  failed.cell = 3;
  failed.run = 10;
  failed.seed = 2;
  failed.error = "crashed";
  recs.push_back(failed);
  const auto rows = scorecard_rows(p, recs);
  ASSERT_EQ(rows.size(), 4u + 2u);
  EXPECT_EQ(rows[0].family, "a");
  EXPECT_EQ(rows[0].filter, "off");
  EXPECT_EQ(rows[0].runs, 3);
  EXPECT_EQ(rows[0].success, 2);
  EXPECT_EQ(rows[0].agent_contact, 1);
  EXPECT_EQ(rows[0].initial_exit_upper, 1);
  EXPECT_EQ(rows[0].violated, 1);
  EXPECT_DOUBLE_EQ(rows[0].median_time_ratio, 1.2);
  EXPECT_DOUBLE_EQ(rows[0].steps_per_second, 200.0);
  EXPECT_EQ(rows[0].success_ci.lo, wilson_interval(2, 3).lo);
  // A failed run counts in the denominator: 1 success of 2 runs.
  EXPECT_EQ(rows[3].runs, 2);
  EXPECT_EQ(rows[3].failed, 1);
  EXPECT_EQ(rows[3].success_ci.hi, wilson_interval(1, 2).hi);
  EXPECT_EQ(rows[1].runs, 0);
  // Pooled rows, one per filter.
  EXPECT_EQ(rows[4].family, "all");
  EXPECT_EQ(rows[4].filter, "off");
  EXPECT_EQ(rows[4].runs, 3);
  EXPECT_EQ(rows[5].filter, "x");
  EXPECT_EQ(rows[5].runs, 2);

  const std::string csv = eval_results_csv(p, recs);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 6);
  EXPECT_NE(csv.find("\n0,a,off,1,ok,,1,1,1,1,1,0,"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",b,x,2,failed,crashed,"), std::string::npos) << csv;
  const std::string md = scorecard_table_md(rows);
  EXPECT_NE(md.find("| a | off | 3 | 2/3 = 67% ["), std::string::npos) << md;
  EXPECT_NE(md.find("| b | x | 2 (1 failed) | 1/2 = 50%"), std::string::npos) << md;
}

}  // namespace
}  // namespace flockbox
