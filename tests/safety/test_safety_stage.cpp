// SafetyStage: the adapters give exactly what the filters give when called directly, v' is decided
// by the filter (v_nom for "off", v + a dt otherwise), every status, and the stage's own checks.
#include "safety/safety_stage.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>
#include <string>

#include "safety/flockbox_filter.hpp"
#include "safety/paper_filter.hpp"
#include "safety/zcbf.hpp"
#include "safety_scene.hpp"

namespace flockbox {
namespace {

constexpr double kR = 3.0;

SafetyStageDef stage_def(const std::string& filter, int n, double lipschitz) {
  SafetyStageDef d = DefaultSafetyStageDef();
  d.filter = filter;
  d.filter_def.agents = n;
  SafetyParams& p = d.filter_def.params;
  p.r = kR;
  p.d_r = 0.3;
  p.a_min = -2.0;
  p.a_max = 2.0;
  p.omega_min = -3.0;
  p.omega_max = 3.0;
  p.dt = 0.01;
  p.k_a = 5.0;
  p.lipschitz = lipschitz;
  p.brake = 2.0;
  p.band_margin = 1e-3 * (p.r - p.d_r);
  return d;
}

TEST(SafetyStage, AdaptersMatchTheFiltersCalledDirectly) {
  Rng rng(11);
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 2 + static_cast<int>(rng.index(8));
    const test::SafetyScene sc = test::random_safety_scene(rng, n, kR, 2.0);
    for (const char* name : {"off", "paper", "flockbox"}) {
      SCOPED_TRACE(name);
      const SafetyStageDef d = stage_def(name, n, sc.lipschitz());
      const SafetyParams& p = d.filter_def.params;
      SafetyStage stage(d);
      EXPECT_EQ(stage.kinematic(), std::string(name) == "off");
      EXPECT_FALSE(stage.senses_obstacles());
      SafetyOutput out;
      // Two steps with the same input: the flockbox memory must be carried per agent.
      const PaperFilter paper(p, QpBackend::kFast);
      const FlockboxFilter flockbox(p);
      std::vector<FlockboxFilterState> states(static_cast<std::size_t>(n));
      for (int step = 0; step < 2; ++step) {
        const SafetyStatus st = stage.update(sc.input(), out);
        ASSERT_NE(st, SafetyStatus::kInvalidInput);
        ASSERT_EQ(out.agents.size(), static_cast<std::size_t>(n));
        for (int i = 0; i < n; ++i) {
          const LocalView view{sc.selves[i], sc.msgs[i]};
          const double v_nom = sc.nominal[i].v, w_nom = sc.nominal[i].omega;
          FilterResult ref;
          if (std::string(name) == "paper") ref = paper.filter(view, v_nom, w_nom);
          if (std::string(name) == "flockbox") ref = flockbox.filter(view, v_nom, w_nom, states[i]);
          if (std::string(name) == "off") {
            ref.a = p.k_a * (v_nom - sc.selves[i].v);
            ref.omega = w_nom;
          }
          const FilterResult& got = out.agents[i];
          EXPECT_EQ(got.a, ref.a) << "agent " << i;
          EXPECT_EQ(got.omega, ref.omega) << "agent " << i;
          EXPECT_EQ(got.status, ref.status);
          ASSERT_EQ(got.neighbors.size(), sc.msgs[i].size());
          if (std::string(name) != "off") {
            EXPECT_EQ(got.min_h, ref.min_h);
          } else {
            // "off" still evaluates the ZCBF of every neighbour, for the trace.
            for (std::size_t k = 0; k < sc.msgs[i].size(); ++k) {
              const ZcbfTerms z = inter_agent_zcbf(sc.selves[i], sc.msgs[i][k], ZcbfParams{p.r, p.d_r, p.epsilon});
              EXPECT_EQ(got.neighbors[k].h, z.h);
              EXPECT_EQ(got.neighbors[k].lf, z.Lf);
              EXPECT_EQ(got.neighbors[k].mu, z.mu);
            }
          }
          const double v_next = std::string(name) == "off" ? v_nom : sc.selves[i].v + got.a * p.dt;
          EXPECT_EQ(out.v_next[i], v_next);
          EXPECT_GE(out.agent_us[i], 0.0f);
        }
        if (std::string(name) != "off") {
          EXPECT_EQ(out.box_violations, 0);
        }
        EXPECT_GE(out.seconds, 0.0);
      }
    }
  }
}

TEST(SafetyStage, StatusesAreTheDocumentedOnes) {
  Rng rng(3);
  const test::SafetyScene sc = test::random_safety_scene(rng, 4, kR, 1.0);
  SafetyStage stage(stage_def("paper", 4, sc.lipschitz()));
  SafetyOutput out;
  EXPECT_EQ(stage.update(sc.input(), out), SafetyStatus::kOk);
  // Wrong sizes: kInvalidInput, the output is left as it was.
  const std::vector<FilterResult> before = out.agents;
  SafetyInput bad = sc.input();
  bad.nominal = bad.nominal.first(3);
  EXPECT_EQ(stage.update(bad, out), SafetyStatus::kInvalidInput);
  ASSERT_EQ(out.agents.size(), before.size());
  for (std::size_t i = 0; i < before.size(); ++i) EXPECT_EQ(out.agents[i].a, before[i].a);
  // A non-finite nominal: that agent brakes with its defined fallback, the step reports kFallback.
  test::SafetyScene nan = sc;
  nan.nominal[2].v = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(stage.update(nan.input(), out), SafetyStatus::kFallback);
  EXPECT_TRUE(out.agents[2].nan_input);
  EXPECT_EQ(to_string(SafetyStatus::kFallback), "fallback");
}

TEST(SafetyStage, RejectsUnknownFiltersAndBadSizes) {
  SafetyStageDef d = stage_def("nope", 3, 2.0);
  try {
    SafetyStage s(d);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("\"flockbox\""), std::string::npos) << e.what();
  }
  d = stage_def("paper", 0, 2.0);
  EXPECT_THROW(SafetyStage{d}, std::invalid_argument);
  d = stage_def("flockbox", 3, 2.0);
  d.filter_def.params.brake = 5.0;  // > min(−a_min, a_max)
  EXPECT_THROW(SafetyStage{d}, std::invalid_argument);
}

TEST(SafetyStage, ObstaclesAreSensedOnlyForFiltersThatUseThem) {
  SafetyStageDef d = stage_def("off", 2, 2.0);
  d.obstacles = true;
  EXPECT_FALSE(SafetyStage(d).senses_obstacles());  // "off" guards nothing
  for (const char* f : {"paper", "flockbox"}) {
    d.filter = f;
    SafetyStage s(d);
    EXPECT_TRUE(s.senses_obstacles()) << f;
    EXPECT_EQ(s.sensing_range(), d.obstacle.sensing_range);
    ASSERT_NE(s.obstacle_stats(), nullptr);
  }
  d.obstacle.sensing_range = 0.01;  // inside the margin
  EXPECT_THROW(SafetyStage{d}, std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
