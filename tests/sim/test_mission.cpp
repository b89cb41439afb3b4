#include "sim/mission.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "scenario/scenario_family.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "sim/summary.hpp"
#include "sim/reference_run.hpp"
#include "summary_json.hpp"
#include "test_paths.hpp"
#include "world/world.hpp"

using namespace flockbox;

namespace {

nlohmann::json summary_of(const std::string& file, const std::vector<std::string>& overrides = {}, long steps = 0) {
  auto doc = read_scenario_json((fbtest::source_dir() / file).string());
  if (steps > 0) doc["steps"] = steps;
  apply_overrides(doc, overrides);
  Simulation sim(load_scenario(doc, file));
  while (!sim.done()) sim.step();
  return judged_summary(sim, {});
}

// The four parts, checked against the raw counters they are defined from.
void expect_consistent(const nlohmann::json& j, double d_star, double tol) {
  const auto& m = j["mission"];
  const bool reached = m["reached"], flocked = m["flocked"], cf = m["collision_free"], conn = m["connected"];
  EXPECT_EQ(m["success"].get<bool>(), reached && flocked && cf && conn);
  EXPECT_EQ(reached, j["leader"]["reached_source"].get<bool>() && j["leader"]["final_distance_to_source"].get<double>() <= tol);
  EXPECT_EQ(cf, j["contacts"]["agent_agent"].get<long>() == 0 && j["graph"]["steps_mu_below_d_r"].get<long>() == 0);
  EXPECT_EQ(conn, j["graph"]["band_exits"]["initial_edges_exited_lower"].get<long>() == 0 &&
                      j["graph"]["initial_edges_broken"].get<long>() == 0 && j["graph"]["stayed_connected"].get<bool>());
  if (flocked) {
    EXPECT_LE(m["final_spread"].get<double>(), m["gather_radius"].get<double>());
    EXPECT_EQ(m["followers_not_flocked"].get<long>(), 0);
  }
  if (m["law_flocked"].get<bool>()) {
    EXPECT_LE(m["final_flock_error"].get<double>(), 0.25 * d_star);
  }
  EXPECT_DOUBLE_EQ(m["gather_radius"].get<double>(),
                   (1.0 + std::sqrt(j["n"].get<double>())) * d_star);
  if (m["time_ratio"].is_number()) {
    EXPECT_DOUBLE_EQ(m["time_ratio"].get<double>(), m["time_to_source"].get<double>() / m["leader_alone_time"].get<double>());
  }
}

}  // namespace

// Fig. 7 with no filter: the leader-follower edge leaves at the upper band. The graph drops it before
// any row is written, so only the band-exit count and h of the exit step show it.
TEST(Mission, UpperBandExitWithTheFilterOffIsCounted) {
  const auto j = summary_of("assets/scenarios/paper/fig7_connectivity_break.json");
  EXPECT_GE(j["graph"]["band_exits"]["upper"].get<long>(), 1) << j["graph"].dump();
  EXPECT_GE(j["graph"]["band_exits"]["initial_edges_exited_upper"].get<long>(), 1);
  ASSERT_TRUE(j["safety"]["min_h"].is_number()) << "filter off: min_h must not be null";
  EXPECT_LE(j["safety"]["min_h"].get<double>(), 0.0);
  EXPECT_GE(j["safety"]["steps_h_nonpositive"].get<long>(), 1);
  EXPECT_FALSE(j["mission"]["connected"].get<bool>());
  EXPECT_FALSE(j["mission"]["success"].get<bool>());
  expect_consistent(j, 2.0, 0.1);
}

// Fig. 8 with the paper filter: initial edges break at the upper band; before the fix the summary said
// 0 steps with h <= 0.
TEST(Mission, UpperBandExitWithThePaperFilterShowsAsHNonpositive) {
  const auto j = summary_of("assets/scenarios/paper/fig8_connectivity_preserved.json", {"safety.filter=paper"});
  const long exits = j["graph"]["band_exits"]["initial_edges_exited_upper"].get<long>();
  ASSERT_GE(exits, 1) << j["graph"].dump();
  EXPECT_EQ(exits, j["graph"]["initial_edges_broken"].get<long>());  // every initial break here is an upper exit
  EXPECT_GE(j["safety"]["steps_h_nonpositive"].get<long>(), 1);
  EXPECT_LE(j["safety"]["min_h"].get<double>(), 0.0);
  EXPECT_FALSE(j["mission"]["connected"].get<bool>());
  expect_consistent(j, 2.0, 0.1);
}

// Fig. 5 with no filter: μ falls to d_r (lower exits, contacts); min_h is a number and h <= 0 steps counted.
TEST(Mission, FilterOffLowerExitsShowAsHNonpositive) {
  const auto j = summary_of("assets/scenarios/paper/fig5_collision_no_safety.json");
  ASSERT_TRUE(j["safety"]["min_h"].is_number());
  EXPECT_LE(j["safety"]["min_h"].get<double>(), 0.0);
  EXPECT_GT(j["safety"]["steps_h_nonpositive"].get<long>(), 0);
  EXPECT_GE(j["graph"]["band_exits"]["lower"].get<long>(), 1);
  EXPECT_GE(j["graph"]["steps_mu_below_d_r"].get<long>(), 1);
  EXPECT_FALSE(j["mission"]["collision_free"].get<bool>());
  expect_consistent(j, 1.0, 0.1);
}

TEST(Mission, PartsAgreeWithTheirCountersUnderEveryFilter) {
  for (const char* f : {"off", "paper", "flockbox"}) {
    const auto j = summary_of("assets/scenarios/default.json", {std::string("safety.filter=") + f});
    SCOPED_TRACE(f);
    expect_consistent(j, 1.0, 0.1);
    EXPECT_TRUE(j["mission"]["leader_alone_time"].is_number());
  }
}

// A follower with no neighbour at the end is not flocked, whatever its (undefined, zero) error says:
// follower 2 starts behind a wall that blocks its line of sight to everyone.
TEST(Mission, FollowerWithoutNeighboursIsNotFlocked) {
  nlohmann::json doc = {{"name", "isolated"},
                        {"steps", 300},
                        {"field", {{"type", "quadratic"}, {"eigenvalues", {1.0, 1.0}}, {"center", {0, 0}}}},
                        {"agents", {{"count", 3}, {"radius", 0.1}, {"initial", {{3.0, 0.0, M_PI}, {3.0, 0.8, M_PI}, {3.0, -1.2, M_PI}}}}},
                        {"followers", {{"law", "orientation_based"}, {"d_star", 1.0}}},
                        {"graph", {{"type", "dynamic"}, {"r", 4.0}, {"comm", "line_of_sight"}}},
                        {"world", {{"obstacles", {{{"type", "box"}, {"center", {3.0, -0.6}}, {"half_extents", {1.5, 0.1}}}}}}}};
  Simulation sim(load_scenario(doc, "isolated"));
  while (!sim.done()) sim.step();
  ASSERT_EQ(sim.data().agents[2].n_neighbors, 0);
  const MissionResult m = evaluate_mission(sim, -1.0);
  EXPECT_FALSE(m.flocked);
  EXPECT_GE(m.followers_not_flocked, 1);
  EXPECT_FALSE(m.connected);  // the graph was never connected
  EXPECT_LT(m.time_ratio, 0.0);  // no leader-alone time given
}

// ---------------------------------------------------------------------------- mission properties
// The flockbox filter with its liveness additions (the defaults) on 50 seeded scenarios per law
// (assets/families/property.json: a quadratic and a log-cosh family per law, 25 seeds each, velocity or
// force actuation drawn per seed): never a violation, never an infeasible brake, and the mission succeeds
// in at least 90 % of the runs (measured when written: 50/50 per law).
void check_mission_family(const char* law) {
  const FamilySet set = load_families((fbtest::source_dir() / "assets/families/property.json").string());
  int runs = 0, success = 0, reached = 0, flocked = 0;
  for (const FamilyDef& f : set.families) {
    if (f.name.find(std::string("_") + (std::string(law) == "orientation_free" ? "free" : "based") + "_") ==
        std::string::npos)
      continue;
    for (std::uint64_t seed : set.seeds) {
      nlohmann::json doc = family_scenario(f, seed);
      doc["safety"]["filter"] = "flockbox";
      const Scenario s = load_scenario(doc, f.name);
      Simulation sim(s);
      while (!sim.done()) sim.step();
      const MissionResult m = evaluate_mission(sim, leader_alone_time_to_source(s));
      const std::string who = f.name + " seed " + std::to_string(seed) + " (n = " + std::to_string(s.n) +
                              (s.world.mode == ActuationMode::kForce ? ", force)" : ", velocity)");
      EXPECT_TRUE(m.collision_free) << who;
      EXPECT_TRUE(m.connected) << who;
      EXPECT_EQ(sim.world().contacts().agent_obstacle_begins, 0) << who;
      EXPECT_EQ(sim.stats().infeasible, 0) << who << ": an infeasible brake";
      if (!m.success)
        std::printf("  [mission %s] %s: reached %d flocked %d deadlock %d\n", law, who.c_str(), m.reached, m.flocked,
                    m.deadlock);
      ++runs;
      success += m.success;
      reached += m.reached;
      flocked += m.flocked;
    }
  }
  std::printf("mission %s: success %d/%d, reached %d, flocked %d\n", law, success, runs, reached, flocked);
  ASSERT_EQ(runs, 50);
  EXPECT_GE(success, 45) << "success below 90 % on the property families";
}

TEST(MissionProperty, FlockboxSucceedsOrientationFree) { check_mission_family("orientation_free"); }
TEST(MissionProperty, FlockboxSucceedsOrientationBased) { check_mission_family("orientation_based"); }
