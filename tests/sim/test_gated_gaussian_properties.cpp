// Property test of sensing.gate (docs/math.md G1–G3, docs/safety.md §Gaussian noise over a run): on seeded
// random scenarios (tests/sim/property_scenarios.hpp, short horizon) with Gaussian noise σ = 2 % d_r, the
// robust flockbox filter with gated readings keeps the TRUE band (noise-free ∇J at the true positions), and
// every gated estimate (accepted reading or prediction) is within E of the true gradient. The same draws
// without the gate have readings outside E (what the gate removes).
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

#include "property_scenarios.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

using test::PropertyLaw;

constexpr int kSeeds = 15;    // per law
constexpr long kSteps = 300;  // 3 s at dt = 0.01
constexpr double kSigma = 0.02;  // of d_r

struct Outcome {
  bool violated = false;
  long infeasible = 0, outside = 0, gated_outside = 0, rejected = 0, readings = 0;
  std::string what;
};

Outcome run(const test::PropertyCase& c, bool gate) {
  nlohmann::json d = c.doc;
  const double E = 4.0 * kSigma * c.d_r;
  d["agents"]["random"]["upper_clearance"] = std::min(0.5, 0.02 + 6.0 * E / (c.r - c.d_r));
  d["sensing"] = {{"noise_std", kSigma * c.d_r}, {"gate", gate}};
  const Scenario s = load_scenario(d, d.at("name").get<std::string>());
  Simulation sim(s);
  while (!sim.done()) sim.step();
  const TruthStats& t = sim.truth();
  Outcome o;
  o.violated = t.steps_mu_below_d_r > 0 || t.initial_edges_exited_lower > 0 || t.initial_edges_exited_upper > 0 ||
               t.initial_edges_broken > 0 || sim.world().contacts().agent_agent_begins > 0;
  o.infeasible = sim.stats().infeasible;
  o.outside = t.readings_outside_bound;
  o.gated_outside = t.gated_outside_bound;
  o.rejected = t.gate_rejected;
  o.readings = t.readings;
  o.what = "true steps mu <= d_r " + std::to_string(t.steps_mu_below_d_r) + ", min true mu " + std::to_string(t.min_mu) +
           ", initial broken " + std::to_string(t.initial_edges_broken);
  return o;
}

TEST(GatedGaussianProperties, TrueBandHoldsAndGatedEstimatesStayWithinE) {
  long readings = 0, rejected = 0, outside_gated = 0, outside_ungated = 0;
  for (PropertyLaw law : {PropertyLaw::kOrientationFree, PropertyLaw::kOrientationBased})
    for (int seed = 1; seed <= kSeeds; ++seed) {
      const test::PropertyCase c = test::property_case(law, static_cast<std::uint64_t>(300 + seed), "flockbox", kSteps);
      const std::string who = std::string(test::law_name(law)) + " seed " + std::to_string(300 + seed);
      const Outcome g = run(c, true);
      EXPECT_FALSE(g.violated) << who << ": " << g.what;
      EXPECT_EQ(g.infeasible, 0) << who;
      EXPECT_EQ(g.gated_outside, 0) << who << ": a gated estimate left E";
      readings += g.readings;
      rejected += g.rejected;
      outside_gated += g.outside;
      outside_ungated += run(c, false).outside;
    }
  std::printf("gated: %ld readings, %ld rejected, %ld outside E (ungated warm-up only); ungated: %ld outside E\n",
              readings, rejected, outside_gated, outside_ungated);
  EXPECT_GT(rejected, 0);                      // the gate acts
  EXPECT_GT(outside_ungated, outside_gated);   // and removes readings outside E
}

}  // namespace
}  // namespace flockbox
