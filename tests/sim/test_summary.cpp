#include "sim/summary.hpp"
#include "summary_json.hpp"

#include <gtest/gtest.h>

#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "test_paths.hpp"
#include "world/world.hpp"

using namespace flockbox;

namespace {

nlohmann::json summary_of(const std::string& file, long steps, const std::vector<std::string>& overrides = {}) {
  auto doc = read_scenario_json((fbtest::source_dir() / file).string());
  doc["steps"] = steps;
  apply_overrides(doc, overrides);
  Simulation sim(load_scenario(doc, file));
  while (!sim.done()) sim.step();
  return judged_summary(sim, {});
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
  j["all_still"] = {{"detected", true}, {"time", 6.5}};
  j["mission"]["deadlock"] = true;
  j["mission"]["leader_progress_final_window"] = 0.0;
  j["mission"]["flocked"] = false;
  const std::string t = format_summary(j);
  EXPECT_FALSE(has(t, "= -")) << t;
  EXPECT_TRUE(has(t, "did not reach the source")) << t;
  EXPECT_TRUE(has(t, "WARNING: 8 agent-agent contacts, the first at t = 1.25 s")) << t;
  EXPECT_TRUE(has(t, "WARNING: 4 edges broke (3 of them initial)")) << t;
  EXPECT_TRUE(has(t, "deadlock         WARNING: the leader stalled")) << t;
  EXPECT_TRUE(has(t, "from t = 6.5 s every agent stayed nearly still")) << t;
  EXPECT_TRUE(has(t, "result           the leader did NOT reach the source; the followers did NOT end as a flock; "
                     "DEADLOCK; 8 agent-agent CONTACTS; "
                     "3 initial edges BROKE"))
      << t;

  j["leader"]["reached_source"] = true;
  j["leader"]["time_to_source"] = 2.5;
  j["contacts"]["agent_agent"] = 0;
  j["graph"]["edges_broken"] = 0;
  j["graph"]["initial_edges_broken"] = 0;
  j["all_still"] = {{"detected", false}, {"time", nullptr}};
  j["mission"]["deadlock"] = false;
  j["mission"]["flocked"] = true;
  j["mission"]["success"] = true;
  const std::string ok = format_summary(j);
  EXPECT_TRUE(has(ok, "result           mission success: the leader reached the source, the followers flocked, no contact, "
                      "no initial edge broke"))
      << ok;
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

// The summary's numbers are the run's statistics, under the documented keys (docs/outputs.md).
namespace {
nlohmann::json three_agents(const std::string& filter) {
  nlohmann::json d = nlohmann::json::parse(R"({
    "name": "sum", "steps": 150, "dt": 0.01,
    "agents": {"count": 3, "radius": 0.05, "initial": [[3, 0, 3.0], [4, 0, 2.0], [3.5, 1, 1.0]]},
    "followers": {"law": "orientation_based", "d_star": 1.0},
    "graph": {"type": "dynamic", "r": 10.0},
    "safety": {"filter": "off", "d_r": 0.5}
  })");
  d["safety"]["filter"] = filter;
  return d;
}
}  // namespace

TEST(Summary, ReportsTheRunStatistics) {
  Simulation sim(load_scenario(three_agents("paper"), "sum.json"));
  while (!sim.done()) sim.step();
  const nlohmann::json j = judged_summary(sim, {"a warning"});
  const RunStats& st = sim.stats();
  EXPECT_EQ(j["scenario"], "sum");
  EXPECT_EQ(j["n"], 3);
  EXPECT_EQ(j["steps"], 150);
  EXPECT_DOUBLE_EQ(j["t_final"].get<double>(), 1.5);
  EXPECT_EQ(j["filter"], "paper");
  EXPECT_DOUBLE_EQ(j["leader"]["final_distance_to_source"].get<double>(), st.leader_final_distance);
  EXPECT_DOUBLE_EQ(j["flocking"]["max_error"].get<double>(), st.max_flock_error);
  EXPECT_DOUBLE_EQ(j["graph"]["min_mu"].get<double>(), st.min_mu);
  EXPECT_EQ(j["graph"]["initial_edges_broken"], st.initial_edges_broken);
  EXPECT_EQ(j["contacts"]["agent_agent"], sim.world().contacts().agent_agent_begins);
  EXPECT_DOUBLE_EQ(j["safety"]["min_h"].get<double>(), st.min_h);
  EXPECT_EQ(j["safety"]["qp_time_us"]["samples"], st.qp_time_us.size());
  EXPECT_TRUE(j["flocking"]["implicit_speeds"].is_null());  // a filter: v is a state, no implicit system
  EXPECT_EQ(j["warnings"], nlohmann::json::array({"a warning"}));
  EXPECT_TRUE(has(format_summary(j), "a warning"));
}

// Filter off: how the implicit speeds were solved, and that they met the stated residual.
TEST(Summary, FilterOffReportsTheImplicitSolve) {
  Simulation sim(load_scenario(three_agents("off"), "sum.json"));
  while (!sim.done()) sim.step();
  const nlohmann::json j = judged_summary(sim, {});
  const nlohmann::json& is = j["flocking"]["implicit_speeds"];
  ASSERT_TRUE(is.is_object()) << j.dump(2);
  EXPECT_EQ(is["solver"], "direct");
  EXPECT_DOUBLE_EQ(is["tolerance"].get<double>(), 1e-12);
  EXPECT_LE(is["max_residual"].get<double>(), 1e-12);
  EXPECT_EQ(is["steps_above_tolerance"], 0);
  EXPECT_EQ(is["steps_singular"], 0);
}

// truth.certificate: whether the robust certificate's assumptions held, with the reason when not.
TEST(Summary, TheCertificateBlockSaysWhetherItsAssumptionsHeld) {
  const nlohmann::json exact = summary_of("assets/scenarios/default.json", 20);
  EXPECT_EQ(exact["truth"]["certificate"]["relied_on"], false) << "no noise model: nothing to rely on";
  const nlohmann::json noisy = summary_of("assets/scenarios/default.json", 20, {"sensing.noise_bound=0.005"});
  const auto& c = noisy["truth"]["certificate"];
  EXPECT_EQ(c["relied_on"], true);
  EXPECT_EQ(c["start_in_room"], true);
  EXPECT_EQ(c["readings_within_bound"], true) << "bounded noise never leaves its bound";
  EXPECT_EQ(c["held"], true);
  EXPECT_EQ(c["reason"], "");
  // Gaussian noise at k = 0.5: readings leave the kσ bound, and the block says so.
  const nlohmann::json loose = summary_of("assets/scenarios/default.json", 50,
                                          {"sensing.noise_std=0.002", "safety.flockbox.robust.gaussian_k=0.5"});
  const auto& l = loose["truth"]["certificate"];
  EXPECT_EQ(l["held"], false);
  EXPECT_EQ(l["readings_within_bound"], false);
  EXPECT_TRUE(has(l["reason"].get<std::string>(), "readings outside the bound")) << l.dump();
}

// Readings are judged against the bound the filter assumed, not the declared model's: a filter told the noise
// is 0 while it is 0.005 sees every reading outside its bound.
TEST(Summary, ReadingsAreJudgedAgainstTheAssumedBound) {
  const nlohmann::json j = summary_of("assets/scenarios/default.json", 20,
                                      {"sensing.noise_bound=0.005", "safety.flockbox.robust.noise_bound=0"});
  EXPECT_GT(j["truth"]["readings_outside_bound"].get<long>(), 0) << j["truth"].dump();
}
