#include "sim/summary.hpp"

#include <gtest/gtest.h>

#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "test_paths.hpp"

using namespace flockbox;

namespace {

nlohmann::json summary_of(const std::string& file, long steps, const std::vector<std::string>& overrides = {}) {
  auto doc = read_scenario_json((fbtest::source_dir() / file).string());
  doc["steps"] = steps;
  apply_overrides(doc, overrides);
  Simulation sim(load_scenario(doc, file));
  while (!sim.done()) sim.step();
  return make_summary(sim, {});
}

bool has(const std::string& text, const std::string& what) { return text.find(what) != std::string::npos; }

}  // namespace

// What happened, in words: no "t = - s" for a value that does not exist, contacts and broken edges
// flagged, a deadlock shown.
TEST(Summary, TextSaysWhatHappened) {
  nlohmann::json j = summary_of("assets/scenarios/paper/fig6_collision_free_cbf.json", 50);
  j["leader"]["reached_source"] = false;
  j["leader"]["time_to_source"] = nullptr;
  j["contacts"]["agent_agent"] = 8;
  j["contacts"]["first_agent_agent_time"] = 1.25;
  j["graph"]["edges_broken"] = 4;
  j["graph"]["initial_edges_broken"] = 3;
  j["deadlock"] = {{"detected", true}, {"time", 6.5}};
  const std::string t = format_summary(j);
  EXPECT_FALSE(has(t, "= -")) << t;
  EXPECT_TRUE(has(t, "did not reach the source")) << t;
  EXPECT_TRUE(has(t, "WARNING: 8 agent-agent contacts, the first at t = 1.25 s")) << t;
  EXPECT_TRUE(has(t, "WARNING: 4 edges broke (3 of them initial)")) << t;
  EXPECT_TRUE(has(t, "deadlock         WARNING: from t = 6.5 s")) << t;
  EXPECT_TRUE(has(t, "result           the leader did NOT reach the source; DEADLOCK; 8 agent-agent CONTACTS; "
                     "3 initial edges BROKE"))
      << t;

  j["leader"]["reached_source"] = true;
  j["leader"]["time_to_source"] = 2.5;
  j["contacts"]["agent_agent"] = 0;
  j["graph"]["edges_broken"] = 0;
  j["graph"]["initial_edges_broken"] = 0;
  j["deadlock"] = {{"detected", false}, {"time", nullptr}};
  const std::string ok = format_summary(j);
  EXPECT_TRUE(has(ok, "result           the leader reached the source; no contact; no initial edge broke")) << ok;
  EXPECT_TRUE(has(ok, "reached the source at t = 2.5 s")) << ok;
  EXPECT_TRUE(has(ok, "no two agents touched")) << ok;
  EXPECT_TRUE(has(ok, "deadlock         none")) << ok;
  EXPECT_FALSE(has(ok, "WARNING")) << ok;
}

// The paper filter on its own Fig. 5/6 set-up lets bodies touch: a real run's text says so.
TEST(Summary, APaperFilterRunWithContactsWarns) {
  const nlohmann::json j = summary_of("assets/scenarios/paper/fig6_collision_free_cbf.json", 3000);
  const std::string t = format_summary(j);
  ASSERT_GT(j["contacts"]["agent_agent"].get<long>(), 0) << t;
  EXPECT_TRUE(has(t, "WARNING: " + std::to_string(j["contacts"]["agent_agent"].get<long>()) + " agent-agent contact"))
      << t;
  EXPECT_TRUE(has(t, "CONTACT")) << t;
}
