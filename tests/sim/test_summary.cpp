// make_summary / format_summary: the summary reports the run's statistics under the documented keys
// (docs/outputs.md), including how the implicit speeds were solved with the filter off, and the text
// form names what matters.
#include "sim/summary.hpp"

#include <gtest/gtest.h>

#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "test_paths.hpp"
#include "world/world.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {
json two_agents(const std::string& filter) {
  json d = json::parse(R"({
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
  Simulation sim(load_scenario(two_agents("paper"), "sum.json"));
  while (!sim.done()) sim.step();
  const json j = make_summary(sim, {"a warning"});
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
  EXPECT_EQ(j["warnings"], json::array({"a warning"}));
  const std::string text = format_summary(j);
  EXPECT_NE(text.find("scenario sum"), std::string::npos) << text;
  EXPECT_NE(text.find("safety           min h"), std::string::npos) << text;
  EXPECT_NE(text.find("warning: a warning"), std::string::npos) << text;
}

TEST(Summary, FilterOffReportsTheImplicitSolve) {
  Simulation sim(load_scenario(two_agents("off"), "sum.json"));
  while (!sim.done()) sim.step();
  const json j = make_summary(sim, {});
  const json& is = j["flocking"]["implicit_speeds"];
  ASSERT_TRUE(is.is_object()) << j.dump(2);
  EXPECT_EQ(is["solver"], "direct");
  EXPECT_DOUBLE_EQ(is["tolerance"].get<double>(), 1e-12);
  EXPECT_LE(is["max_residual"].get<double>(), 1e-12);
  EXPECT_EQ(is["steps_above_tolerance"], 0);
  EXPECT_EQ(is["steps_singular"], 0);
  EXPECT_TRUE(j["safety"]["min_h"].is_null());  // no filter: no h reported as the filter's
  EXPECT_EQ(format_summary(j).find("safety           min h"), std::string::npos);
}
