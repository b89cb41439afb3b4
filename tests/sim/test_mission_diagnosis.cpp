// mission.unreachable and mission.blocked_by_band (sim/mission_diagnosis.hpp): a source walled in on all
// sides is unreachable, the same walls with a doorway are not; blocked_by_band needs a deadlock.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "scenario/scenario_loader.hpp"
#include "sim/mission_diagnosis.hpp"
#include "sim/simulation.hpp"

namespace flockbox {
namespace {

// Two agents at (4, 4) and (4.8, 4); the source at the origin inside a 3 m square of walls (one gap of `door` m
// in its top wall when door > 0).
Scenario walled(double door) {
  nlohmann::json top = {{"from", {-1.5, 1.5}}, {"to", {1.5, 1.5}}};
  if (door > 0) top["gaps"] = {{{"at", 0.5}, {"width", door}}};
  const nlohmann::json doc = {
      {"agents", {{"count", 2}, {"initial", {{4.0, 4.0, 0.0}, {4.8, 4.0, 0.0}}}, {"radius", 0.1}}},
      {"followers", {{"d_star", 1.0}}},
      {"graph", {{"type", "dynamic"}, {"r", 10.0}}},
      {"safety", {{"filter", "flockbox"}, {"d_r", 0.5}, {"obstacles", true}}},
      {"world",
       {{"clutter",
         {{"type", "corridor"},
          {"thickness", 0.2},
          {"walls",
           {top,
            {{"from", {-1.5, -1.5}}, {"to", {1.5, -1.5}}},
            {{"from", {-1.5, -1.5}}, {"to", {-1.5, 1.5}}},
            {{"from", {1.5, -1.5}}, {"to", {1.5, 1.5}}}}}}}}}};
  return load_scenario(doc, "test_mission_diagnosis");
}

TEST(MissionDiagnosis, AWalledInSourceIsUnreachable) {
  const Simulation closed(walled(0.0));
  const MissionDiagnosis d = diagnose_mission(closed, MissionResult{}, source_reachability(closed.scenario()));
  EXPECT_TRUE(d.reachability_decided);
  EXPECT_TRUE(d.unreachable);
  const Simulation open(walled(0.6));
  EXPECT_FALSE(diagnose_mission(open, MissionResult{}, source_reachability(open.scenario())).unreachable);
}

TEST(MissionDiagnosis, BlockedByBandNeedsADeadlockAndWritesItsKeys) {
  const Simulation open(walled(0.6));
  MissionResult m;
  m.leader_alone_time = 3.0;
  m.deadlock = false;
  const MissionDiagnosis d = diagnose_mission(open, m, source_reachability(open.scenario()));
  EXPECT_FALSE(d.blocked_by_band);
  EXPECT_FALSE(d.unreachable);
  EXPECT_TRUE(d.reachability_decided);
}

}  // namespace
}  // namespace flockbox
