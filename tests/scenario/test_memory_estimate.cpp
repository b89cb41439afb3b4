#include "scenario/memory_estimate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "scenario/field_factory.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

using nlohmann::json;

// n agents on a square grid of `spacing` m around the source (leader in the middle), graph range r.
json grid_scenario(int n, double spacing, double r) {
  const int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  json init = json::array();
  for (int i = 0; i < n; ++i) init.push_back({(i % k - k / 2) * spacing, (i / k - k / 2) * spacing, 0.0});
  return {{"name", "grid"},
          {"steps", 10},
          {"agents", {{"count", n}, {"radius", 0.05}, {"leader", (k / 2) * k + k / 2}, {"initial", init}}},
          {"followers", {{"law", "orientation_based"}, {"d_star", 1.0}}},
          {"graph", {{"type", "dynamic"}, {"r", r}}},
          {"safety", {{"filter", "flockbox"}, {"d_r", 0.5}}}};
}

long long brute_force_edges(const Scenario& s) {
  const auto field = make_field(s.field);
  long long e = 0;
  for (int i = 0; i < s.n; ++i)
    for (int j = i + 1; j < s.n; ++j)
      e += (field->gradient(s.initial[i].p) - field->gradient(s.initial[j].p)).norm() < s.r;
  return e;
}

TEST(MemoryEstimate, EdgesAreThePairsOfTheInitialGraph) {
  json doc = grid_scenario(400, 0.3, 4.0);
  doc["field"] = {{"type", "quadratic"}, {"H", {{2.0, 0.5}, {0.5, 1.0}}}, {"center", {0.3, -0.2}}};
  const Scenario s = load_scenario(doc, "grid");
  const MemoryEstimate e = estimate_memory(s, 4096);
  EXPECT_EQ(e.edges, brute_force_edges(s));
  EXPECT_GT(e.edges, 400);
  EXPECT_FALSE(e.edges_at_least);
  EXPECT_NEAR(e.agents_mb, 400 * kMemoryPerAgentBytes / 1048576.0, 1e-9);
  doc["graph"]["type"] = "complete";
  doc["safety"]["filter"] = "off";  // a CBF filter needs the dynamic graph
  EXPECT_EQ(estimate_memory(load_scenario(doc, "grid"), 4096).edges, 400 * 399 / 2);
}

// The case: 100 000 agents on a 0.3 m grid, every input limit respected, used to pass 8.5 GB
// and end in std::bad_alloc. It is refused at load, by name, with the numbers and the keys.
TEST(MemoryEstimate, TheHundredThousandAgentGridIsRefusedAtLoad) {
  try {
    load_scenario(grid_scenario(100000, 0.3, 10.0), "huge.json");
    FAIL() << "accepted";
  } catch (const ScenarioError& e) {
    const std::string m = e.what();
    for (const char* part : {"huge.json: scenario 'grid' (100000 agents) needs more than ", "initial edges",
                             "above memory_limit_mb = 4096", "graph.r", "raise memory_limit_mb"})
      EXPECT_NE(m.find(part), std::string::npos) << part << "\n" << m;
  }
}

// memory_limit_mb moves the line both ways; the shipped scale (tens of agents) is far below it.
TEST(MemoryEstimate, TheLimitIsAScenarioKey) {
  json doc = grid_scenario(2000, 0.3, 8.0);  // 420 738 initial edges: about 690 MB
  const MemoryEstimate e = estimate_memory(load_scenario(doc, "grid"), 4096);
  EXPECT_GT(e.total_mb(), 500);
  EXPECT_LT(e.total_mb(), 1000);
  doc["memory_limit_mb"] = 300;
  EXPECT_THROW(load_scenario(doc, "grid"), ScenarioError);
  doc["memory_limit_mb"] = 1000;
  EXPECT_NO_THROW(load_scenario(doc, "grid"));
  doc["memory_limit_mb"] = 0;
  try {
    load_scenario(doc, "grid");
    FAIL() << "memory_limit_mb = 0 accepted";
  } catch (const ScenarioError& err) {
    EXPECT_NE(std::string(err.what()).find("'memory_limit_mb' = 0"), std::string::npos) << err.what();
  }
  EXPECT_LT(estimate_memory(load_scenario(grid_scenario(50, 0.3, 10.0), "small"), 4096).total_mb(), 100);
}

// Issue 34, item 3: the radio keeps d + J + 1 broadcasts of 96 B per agent (64 B before the flockbox relays), allocated up front (n = 1000
// with d = J = 1000 peaked at 210 MB while estimated at 104 MB, as without the radio), plus each directed
// link's state and arrival buckets. The estimate counts them, and a scenario whose radio is the largest
// part is refused naming the comm keys.
TEST(MemoryEstimate, TheRadioHistoryIsCounted) {
  json doc = grid_scenario(1000, 0.3, 1.2);
  doc["safety"]["filter"] = "off";
  const MemoryEstimate ideal = estimate_memory(load_scenario(doc, "grid"), 4096);
  EXPECT_NEAR(ideal.radio_mb, 1000 * kMemoryPerRadioMessageBytes / 1048576.0, 1e-9) << "the ideal radio keeps one broadcast per agent";
  doc["comm"] = {{"delay_steps", 1000}, {"delay_jitter_steps", 1000}};
  const MemoryEstimate e = estimate_memory(load_scenario(doc, "grid"), 4096);
  const double history = 1000.0 * 2001 * kMemoryPerRadioMessageBytes / 1048576.0;  // 183 MB
  const double links = 2.0 * static_cast<double>(e.edges) * (kMemoryPerRadioLinkBytes + 8.0 * 1001) / 1048576.0;
  EXPECT_NEAR(e.radio_mb, history + links, 1e-6);
  EXPECT_NEAR(e.total_mb() - ideal.total_mb(), e.radio_mb - ideal.radio_mb, 1e-9);
  EXPECT_GT(e.total_mb(), 210) << "below the measured peak";
  doc["memory_limit_mb"] = 200;
  try {
    load_scenario(doc, "radio.json");
    FAIL() << "accepted";
  } catch (const ScenarioError& err) {
    const std::string m = err.what();
    for (const char* part : {"radio.json: ", ", radio 2", "above memory_limit_mb = 200", "lower comm.delay_steps, "
                             "comm.delay_jitter_steps or agents.count"})
      EXPECT_NE(m.find(part), std::string::npos) << part << "\n" << m;
  }
}

}  // namespace
}  // namespace flockbox
