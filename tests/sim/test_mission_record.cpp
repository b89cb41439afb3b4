#include "sim/mission_record.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_paths.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

// A real summary.json (the fixture test_run_summary.cpp reads) with a few values made distinct.
RunSummary fixture_summary() {
  std::ifstream in(fbtest::source_dir() / "tests/sim/fixtures/summary_before_schema_version.json");
  std::stringstream t;
  t << in.rdbuf();
  RunSummary s = summary_from_json(json::parse(t.str()));
  s.truth.steps_mu_below_d_r = 3;
  s.truth.initial_edges_exited_lower = 2;
  s.graph.band_exits.initial_edges_exited_lower = 5;  // measured: not what the record scores
  s.graph.steps_mu_below_d_r = 7;
  s.safety.degenerate.infeasible = 11;
  s.mission.time_ratio = -1.0;  // never: null in the file
  return s;
}

std::string error_of(const json& j) {
  try {
    (void)mission_record_from_json(j, "result.json");
  } catch (const SummaryError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// The record scores the truth and keeps the measured counters beside it; it writes and reads back equal.
TEST(MissionRecord, ScoresTheTruthAndRoundTrips) {
  const RunSummary s = fixture_summary();
  const MissionRecord r = mission_record_of(s);
  EXPECT_EQ(r.steps_mu_below_d_r, 3);
  EXPECT_EQ(r.band_exits.initial_edges_exited_lower, 2);
  EXPECT_EQ(r.measured.initial_edges_exited_lower, 5);
  EXPECT_EQ(r.measured.steps_mu_below_d_r, 7);
  EXPECT_EQ(r.infeasible, 11);
  const json j = to_json(r);
  EXPECT_TRUE(j.at("time_ratio").is_null());
  EXPECT_EQ(j.at("success"), s.mission.success);
  const MissionRecord back = mission_record_from_json(j, "result.json");
  EXPECT_EQ(to_json(back), j);
  EXPECT_EQ(back.judged.time_ratio, -1.0);
}

// A renamed or mistyped key is an error that names it, not a default (the 'deadlock' -> 'all_still' lesson).
TEST(MissionRecord, AMissingOrMistypedKeyIsNamed) {
  const json good = to_json(mission_record_of(fixture_summary()));
  json j = good;
  j.erase("blocked_by_band");
  EXPECT_NE(error_of(j).find("key 'mission.blocked_by_band' is missing"), std::string::npos) << error_of(j);
  j = good;
  j["band_exits"].erase("upper");
  EXPECT_NE(error_of(j).find("key 'mission.band_exits.upper' is missing"), std::string::npos) << error_of(j);
  j = good;
  j["infeasible"] = "many";
  EXPECT_NE(error_of(j).find("key 'mission.infeasible' = \"many\": must be an integer"), std::string::npos) << error_of(j);
  EXPECT_NE(error_of(json::array()).find("must be an object"), std::string::npos);
  EXPECT_EQ(error_of(good), "");
}
