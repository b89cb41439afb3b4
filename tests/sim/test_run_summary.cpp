#include "sim/run_summary.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "test_paths.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

// summary.json of `flockbox run assets/scenarios/default.json` as the release before schema_version wrote it.
const char* kBefore = "tests/sim/fixtures/summary_before_schema_version.json";

json read_doc(const std::string& rel) {
  std::ifstream in(fbtest::source_dir() / rel);
  std::stringstream t;
  t << in.rdbuf();
  return json::parse(t.str());
}

std::string error_of(const json& j) {
  try {
    (void)summary_from_json(j);
  } catch (const SummaryError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A summary written before schema_version reads, and writes back the same document plus the version.
TEST(RunSummary, ASummaryOfThePreviousReleaseReads) {
  const json before = read_doc(kBefore);
  ASSERT_FALSE(before.contains("schema_version"));
  const RunSummary s = summary_from_json(before, kBefore);
  EXPECT_EQ(s.schema_version, kSummarySchemaVersion);
  EXPECT_EQ(s.scenario, "default");
  EXPECT_TRUE(s.mission.success);
  json back = to_json(s);
  EXPECT_EQ(back.at("schema_version"), kSummarySchemaVersion);
  back.erase("schema_version");
  EXPECT_EQ(back.dump(2), before.dump(2));
}

// A renamed or mistyped key is an error that names it, never a default.
TEST(RunSummary, AMissingOrMistypedKeyIsNamed) {
  json j = read_doc(kBefore);
  j["deadlock"] = j["all_still"];
  j.erase("all_still");
  EXPECT_NE(error_of(j).find("key 'all_still' is missing"), std::string::npos) << error_of(j);
  j = read_doc(kBefore);
  j["graph"]["band_exits"]["lower"] = "none";
  EXPECT_NE(error_of(j).find("key 'graph.band_exits.lower' = \"none\": must be an integer"), std::string::npos)
      << error_of(j);
  j = read_doc(kBefore);
  j["mission"]["success"] = 1;
  EXPECT_NE(error_of(j).find("key 'mission.success' = 1: must be true or false"), std::string::npos) << error_of(j);
  j = read_doc(kBefore);
  j["schema_version"] = 99;
  EXPECT_NE(error_of(j).find("key 'schema_version' = 99"), std::string::npos) << error_of(j);
}
