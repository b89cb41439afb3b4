// Property tests of the flockbox filter's robust margins (docs/safety.md §Robust margins): on seeded
// random scenarios (tests/sim/property_scenarios.hpp) with bounded gradient noise and bias, Gaussian noise
// certified at k = 4, message delay with jitter, iid and bursty loss, and all of them at once, the run
// judged on the TRUE state (noise-free ∇J at the true positions, Box2D contacts) has no violation:
// no μ ≤ d_r, no initial edge out of the band or broken, no agent–agent contact, no infeasible filter call.
// The same draws under the exact margins are measured and printed beside (they do break).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "property_scenarios.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

using test::PropertyLaw;

constexpr int kSeeds = 10;     // per model and law
constexpr long kSteps = 1200;  // 12 s at dt = 0.01

struct Model {
  const char* name;
  double eps = 0, beta = 0, sigma = 0;  // fractions of d_r
  int delay = 0, jitter = 0;
  double loss = 0, burst = 0;           // burst: mean burst length (steps), 0 = iid
};

const Model kModels[] = {
    {"bounded noise 5% + bias 2%", 0.05, 0.02, 0, 0, 0, 0, 0},
    {"gaussian 2% (k = 4)", 0, 0, 0.02, 0, 0, 0, 0},
    {"delay 5 + jitter 2", 0, 0, 0, 5, 2, 0, 0},
    {"iid loss 30%", 0, 0, 0, 0, 0, 0.3, 0},
    {"bursty loss 30%, bursts of 5", 0, 0, 0, 0, 0, 0.3, 5},
    {"all at once", 0.05, 0.02, 0, 5, 2, 0.3, 5},
};

nlohmann::json with_model(const test::PropertyCase& c, const Model& m, bool robust) {
  nlohmann::json d = c.doc;
  const double E = (m.eps + m.beta + 4.0 * m.sigma) * c.d_r;
  // The robust filter's assumption A5': measured initial edges 6E below r (families draw starts this way).
  d["agents"]["random"]["upper_clearance"] = std::min(0.5, 0.02 + 6.0 * E / (c.r - c.d_r));
  nlohmann::json sensing = nlohmann::json::object(), comm = nlohmann::json::object();
  if (m.eps > 0) sensing["noise_bound"] = m.eps * c.d_r;
  if (m.beta > 0) sensing["bias_bound"] = m.beta * c.d_r;
  if (m.sigma > 0) sensing["noise_std"] = m.sigma * c.d_r;
  if (m.delay > 0) comm["delay_steps"] = m.delay;
  if (m.jitter > 0) comm["delay_jitter_steps"] = m.jitter;
  if (m.loss > 0 && m.burst >= 1) {
    const double p_bg = 1.0 / m.burst;
    comm["burst_loss"] = {{"p_gb", m.loss * p_bg / (1.0 - m.loss)}, {"p_bg", p_bg}};
  } else if (m.loss > 0) {
    comm["loss"] = m.loss;
  }
  if (!sensing.empty()) d["sensing"] = sensing;
  if (!comm.empty()) d["comm"] = comm;
  if (!robust) d["safety"]["robust"] = {{"enabled", false}};
  return d;
}

struct Truth {
  bool violated = false;
  long infeasible = 0;
  std::string what;
};

Truth run_case(const nlohmann::json& doc) {
  const Scenario s = load_scenario(doc, doc.at("name").get<std::string>());
  Simulation sim(s);
  while (!sim.done()) sim.step();
  const TruthStats& t = sim.truth();
  const long contacts = sim.world().contacts().agent_agent_begins;
  Truth out;
  out.infeasible = sim.stats().infeasible;
  out.violated = t.steps_mu_below_d_r > 0 || t.initial_edges_exited_lower > 0 || t.initial_edges_exited_upper > 0 ||
                 t.initial_edges_broken > 0 || contacts > 0;
  out.what = "true steps mu <= d_r " + std::to_string(t.steps_mu_below_d_r) + ", initial exits lower/upper " +
             std::to_string(t.initial_edges_exited_lower) + "/" + std::to_string(t.initial_edges_exited_upper) +
             ", initial broken " + std::to_string(t.initial_edges_broken) + ", contacts " + std::to_string(contacts) +
             ", min true mu " + std::to_string(t.min_mu) + ", readings outside the bound " +
             std::to_string(t.readings_outside_bound) + "/" + std::to_string(t.readings);
  return out;
}

void check_model(const Model& m) {
  const auto t0 = std::chrono::steady_clock::now();
  int runs = 0, robust_violations = 0, exact_violations = 0;
  long robust_infeasible = 0;
  for (PropertyLaw law : {PropertyLaw::kOrientationFree, PropertyLaw::kOrientationBased}) {
    for (int seed = 1; seed <= kSeeds; ++seed) {
      const test::PropertyCase c = test::property_case(law, static_cast<std::uint64_t>(seed), "flockbox", kSteps);
      const std::string who = std::string(m.name) + ", " + test::law_name(law) + " seed " + std::to_string(seed) +
                              " (n = " + std::to_string(c.n) + (c.force ? ", force" : ", velocity") + ")";
      const Truth r = run_case(with_model(c, m, true));
      ++runs;
      robust_violations += r.violated;
      robust_infeasible += r.infeasible;
      if (m.sigma == 0.0) {  // the bounded models are certified: no violation at all
        EXPECT_FALSE(r.violated) << who << ": " << r.what;
        EXPECT_EQ(r.infeasible, 0) << who;
      }
      exact_violations += run_case(with_model(c, m, false)).violated;
    }
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("| %s | %d | %d | %ld | %d | %.1f s |\n", m.name, runs, robust_violations, robust_infeasible,
              exact_violations, secs);
  // Gaussian noise is certified at ‖n‖ ≤ 4σ per reading, so a violation is possible but rare: at most 1 %
  // of runs (here: none of 20 expected, allow one).
  if (m.sigma > 0.0) EXPECT_LE(robust_violations, 1) << m.name;
}

// The models above run the default lower rows, "bearing" (docs/safety.md §Bearing rows). The previous rows,
// safety.flockbox.robust.lower_rows = "fixed" (the initial edges' half-plane fixed at the first call, the agnostic
// row for later edges), are certified too: on the radio models and on everything at once, no true violation and
// no infeasible call.
TEST(RobustSafetyProperties, FixedLowerRowsUnderRadioFaults) {
  for (int k = 2; k < 6; ++k) {
    const Model& m = kModels[k];
    int violations = 0;
    for (PropertyLaw law : {PropertyLaw::kOrientationFree, PropertyLaw::kOrientationBased}) {
      for (int seed = 1; seed <= kSeeds; ++seed) {
        const test::PropertyCase c = test::property_case(law, static_cast<std::uint64_t>(seed), "flockbox", kSteps);
        nlohmann::json d = with_model(c, m, true);
        d["safety"]["flockbox"]["robust"]["lower_rows"] = "fixed";
        const Truth r = run_case(d);
        violations += r.violated;
        EXPECT_FALSE(r.violated) << m.name << ", " << test::law_name(law) << " seed " << seed << ": " << r.what;
        EXPECT_EQ(r.infeasible, 0) << m.name << ", " << test::law_name(law) << " seed " << seed;
      }
    }
    std::printf("fixed rows | %s | %d runs | %d with a true violation\n", m.name, 2 * kSeeds, violations);
  }
}

TEST(RobustSafetyProperties, BoundedNoiseAndBias) { check_model(kModels[0]); }
TEST(RobustSafetyProperties, GaussianNoiseAtFourSigma) { check_model(kModels[1]); }
TEST(RobustSafetyProperties, DelayAndJitter) { check_model(kModels[2]); }
TEST(RobustSafetyProperties, IidLoss) { check_model(kModels[3]); }
TEST(RobustSafetyProperties, BurstyLoss) { check_model(kModels[4]); }
TEST(RobustSafetyProperties, AllModelsAtOnce) { check_model(kModels[5]); }

// The exact margins are not robust: on the same draws under bounded noise some run breaks the band (the
// reason the robust margins exist). If this ever passes with no violation the test set is too easy.
TEST(RobustSafetyProperties, ExactMarginsBreakUnderNoise) {
  int violated = 0;
  for (int seed = 1; seed <= kSeeds && violated == 0; ++seed) {
    const test::PropertyCase c =
        test::property_case(PropertyLaw::kOrientationBased, static_cast<std::uint64_t>(seed), "flockbox", kSteps);
    violated += run_case(with_model(c, kModels[0], false)).violated;
  }
  EXPECT_GT(violated, 0);
}

}  // namespace
}  // namespace flockbox
