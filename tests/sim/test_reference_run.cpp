// The reference run (sim/reference_run.cpp): the leader alone, the run's own leader, field, filter and horizon.
#include "sim/reference_run.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

nlohmann::json solo_doc() {
  return {{"name", "solo"},
          {"dt", 0.001},
          {"steps", 30000},
          {"field", {{"type", "quadratic"}, {"eigenvalues", {0.5, 0.5}}, {"center", {0, 0}}}},
          {"agents", {{"count", 2}, {"radius", 0.05}, {"initial", {{4.0, 0.0, M_PI}, {4.0, 0.6, 0.0}}}}},
          {"leader", {{"k_v", 0.3}, {"k_omega", 1.0}}},
          {"followers", {{"law", "orientation_based"}, {"d_star", 1.0}}},
          {"graph", {{"type", "dynamic"}, {"r", 3.0}}},
          {"metrics", {{"source_tolerance", 0.1}}}};
}

// The leader alone in velocity mode on J = −λ|p|², heading at the source: eq:SS gives
// v = 2 k_v λ |p|, so |p(t)| = |p0| e^{−2 k_v λ t} and t* = ln(|p0| / tol) / (2 k_v λ).
TEST(ReferenceRun, LeaderAloneTimeMatchesTheClosedForm) {
  const Scenario s = load_scenario(solo_doc(), "solo");
  const double t = leader_alone_time_to_source(s);
  const double expected = std::log(4.0 / 0.1) / (2 * 0.3 * 0.5);
  EXPECT_NEAR(t, expected, 0.01 * expected);
  // No time when the horizon is too short.
  Scenario shorter = s;
  shorter.steps = 1000;
  EXPECT_LT(leader_alone_time_to_source(shorter), 0.0);
}

// The followers are removed: where they start does not change the reference time.
TEST(ReferenceRun, FollowersDoNotChangeIt) {
  nlohmann::json other = solo_doc();
  other["agents"]["initial"][1] = {3.2, -1.0, 1.0};
  const double a = leader_alone_time_to_source(load_scenario(solo_doc(), "solo"));
  const double b = leader_alone_time_to_source(load_scenario(other, "solo"));
  ASSERT_GT(a, 0.0);
  EXPECT_EQ(a, b);
}

}  // namespace
}  // namespace flockbox
