#include "app/sweep_stats.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace flockbox {
namespace {

TEST(Wilson, KnownValues) {
  // Reference values (z = 1.96): 5/10 → [0.2366, 0.7634]; 0/10 → [0, 0.2775]; 10/10 → [0.7225, 1];
  // 81/263 → [0.2553, 0.3662] (Wilson 1927 / Newcombe 1998 table); 1/20 → [0.0089, 0.2361].
  auto w = wilson_interval(5, 10);
  EXPECT_NEAR(w.lo, 0.2366, 5e-5);
  EXPECT_NEAR(w.hi, 0.7634, 5e-5);
  w = wilson_interval(0, 10);
  EXPECT_EQ(w.lo, 0.0);
  EXPECT_NEAR(w.hi, 0.2775, 5e-5);
  w = wilson_interval(10, 10);
  EXPECT_NEAR(w.lo, 0.7225, 5e-5);
  EXPECT_EQ(w.hi, 1.0);
  w = wilson_interval(81, 263);
  EXPECT_NEAR(w.lo, 0.2553, 5e-5);
  EXPECT_NEAR(w.hi, 0.3662, 5e-5);
  w = wilson_interval(1, 20);
  EXPECT_NEAR(w.lo, 0.0089, 5e-5);
  EXPECT_NEAR(w.hi, 0.2361, 5e-5);
  w = wilson_interval(0, 0);
  EXPECT_EQ(w.lo, 0.0);
  EXPECT_EQ(w.hi, 1.0);
  EXPECT_THROW(wilson_interval(3, 2), std::invalid_argument);
  EXPECT_THROW(wilson_interval(-1, 2), std::invalid_argument);
}

TEST(Median, OddEvenEmpty) {
  EXPECT_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_EQ(median({4.0, 1.0, 2.0, 3.0}), 2.5);
  EXPECT_TRUE(std::isnan(median({})));
}

TEST(Csv, QuotesOnlyWhenNeeded) {
  EXPECT_EQ(csv_field("abc"), "abc");
  EXPECT_EQ(csv_field("filter=paper,density=0.1"), "\"filter=paper,density=0.1\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
}

SweepSpec two_cell_plan() {
  nlohmann::json plan = {{"name", "t"},
                         {"axes", {{{"key", "safety.filter"}, {"name", "filter"}, {"values", {"off", "paper"}}}}},
                         {"seeds", {1, 2, 3}}};
  return plan_from_json(plan);
}

TEST(Aggregate, RatesCisAndMedians) {
  const SweepSpec plan = two_cell_plan();
  ASSERT_EQ(plan.cells.size(), 2u);
  ASSERT_EQ(plan.runs.size(), 6u);
  std::vector<RunRecord> recs;
  for (const auto& run : plan.runs) {
    RunRecord r;
    r.run = run.index;
    r.cell = run.cell;
    r.seed = run.seed;
    r.cell_id = plan.cells[run.cell].id;
    r.axis_values = plan.cells[run.cell].values;
    r.ok = !(run.cell == 1 && run.seed == 3);
    if (!r.ok) r.error = "scenario error: bad, \"quoted\"", r.failure = kFailureScenario;
    r.reached = run.seed != 2;
    r.time_to_source = r.reached ? 10.0 * static_cast<double>(run.seed) : std::nan("");
    r.collided = run.cell == 1;
    r.connected = true;
    r.success = r.reached && !r.collided;
    r.wall_seconds = static_cast<double>(run.seed);
    recs.push_back(r);
  }
  const auto agg = aggregate_records(plan, recs);
  ASSERT_EQ(agg.size(), 2u);
  EXPECT_EQ(agg[0].cell_id, "filter=off");
  EXPECT_EQ(agg[0].n, 3);
  EXPECT_EQ(agg[0].ok, 3);
  EXPECT_EQ(agg[0].successes, 2);
  EXPECT_NEAR(agg[0].success_rate, 2.0 / 3.0, 1e-15);
  EXPECT_EQ(agg[0].success_ci.lo, wilson_interval(2, 3).lo);
  EXPECT_EQ(agg[0].collisions, 0);
  EXPECT_EQ(agg[0].median_time_to_source, 20.0);  // seeds 1 and 3 reached: 10, 30
  EXPECT_EQ(agg[0].median_wall_seconds, 2.0);
  EXPECT_EQ(agg[1].failed, 1);
  EXPECT_EQ(agg[1].ok, 2);
  EXPECT_EQ(agg[1].collision_rate, 1.0);
  EXPECT_EQ(agg[1].successes, 0);

  const std::string csv = results_csv(plan, recs);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "run,cell,filter,seed,status,failure,error,success,reached,time_to_source,collided,agent_agent_contacts,"
            "agent_obstacle_contacts,stayed_connected,deadlock,final_distance,min_surface_gap,min_h,steps");
  EXPECT_NE(csv.find("5,filter=paper,paper,3,failed,scenario,\"scenario error: bad, \"\"quoted\"\"\",,,,,,,,,,,,\n"),
            std::string::npos)
      << csv;
  EXPECT_NE(csv.find("0,filter=off,off,1,ok,,,1,1,10,0,0,0,1,0,,,,0\n"), std::string::npos) << csv;
  const std::string acsv = aggregate_csv(plan, agg);
  EXPECT_NE(acsv.find("filter=off,off,3,3,0,2,"), std::string::npos) << acsv;

  // JSON round trip keeps every field used by the CSVs.
  for (const auto& r : recs) {
    const RunRecord back = record_from_json(record_to_json(r, plan));
    EXPECT_EQ(results_csv(plan, {back}), results_csv(plan, {r}));
  }
}

}  // namespace
}  // namespace flockbox
