// The seeded start generator and the start checks: the grid-accelerated code gives exactly the start the
// all-pairs generator gave (kept below as the reference), on many seeded scenes; the checks name the
// same first offending pair as the all-pairs loops.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/random.hpp"
#include "field/signal_field.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/initial_conditions.hpp"
#include "scenario/scenario_error.hpp"
#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

// The generator as it was before the grid (all pairs per attempt), verbatim in its decisions.
std::vector<InitialAgentState> reference_start(const Scenario& s) {
  const auto field = make_field(s.field);
  const bool filtered = s.safety.traits().filters;
  auto obstacle_clear = [&](const Vec2& p, double gap) {
    for (const auto& o : s.obstacles)
      if (distance_to_obstacle(o, p) < s.radius + gap) return false;
    if (s.arena.enabled) {
      if (p.x() - s.radius - gap < s.arena.xmin || p.x() + s.radius + gap > s.arena.xmax ||
          p.y() - s.radius - gap < s.arena.ymin || p.y() + s.radius + gap > s.arena.ymax)
        return false;
    }
    return true;
  };
  Rng rng(s.seed * 0x9E3779B97F4A7C15ull + 0x5EEDull);
  const auto& R = s.random_init;
  const double A = field->curvature_upper(), B = field->curvature_lower();
  const double mu_lo = std::max(s.safety.d_r * 1.15, 1e-9);
  const double mu_hi = (s.graph == GraphMode::kComplete ? s.d_star * 2.0 : s.r) * 0.85;
  std::vector<Vec2> pos, grad;
  while (static_cast<int>(pos.size()) < s.n) {
    Vec2 p;
    if (pos.empty()) {
      p = Vec2(rng.uniform(R.xmin, R.xmax), rng.uniform(R.ymin, R.ymax));
    } else {
      const Vec2& anchor = pos[rng.index(pos.size())];
      const double ang = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const double d = rng.uniform(mu_lo / B, mu_hi / A);
      p = anchor + d * Vec2(std::cos(ang), std::sin(ang));
    }
    if (p.x() < R.xmin || p.x() > R.xmax || p.y() < R.ymin || p.y() > R.ymax) continue;
    if (!obstacle_clear(p, R.min_gap)) continue;
    const Vec2 g = field->gradient(p);
    bool ok = true, linked = pos.empty();
    for (size_t k = 0; k < pos.size() && ok; ++k) {
      if ((p - pos[k]).norm() < 2 * s.radius + R.min_gap) ok = false;
      const double mu = (g - grad[k]).norm();
      if (mu < s.r || s.graph == GraphMode::kComplete) {
        if (mu < s.r) linked = true;
        if (filtered && mu <= mu_lo) ok = false;
      }
    }
    if (!ok || !linked) continue;
    pos.push_back(p);
    grad.push_back(g);
  }
  std::vector<InitialAgentState> out;
  for (int i = 0; i < s.n; ++i) {
    InitialAgentState st;
    st.p = pos[i];
    st.theta = rng.uniform(-std::numbers::pi, std::numbers::pi);
    st.v = R.max_speed > 0 ? rng.uniform(0.0, R.max_speed) : 0.0;
    out.push_back(st);
  }
  std::swap(out[0], out[s.leader]);
  return out;
}

void expect_same_start(const json& doc, const std::string& what) {
  const Scenario s = load_scenario(doc, what);
  const auto ref = reference_start(s);
  ASSERT_EQ(s.initial.size(), ref.size()) << what;
  for (size_t i = 0; i < ref.size(); ++i) {
    ASSERT_EQ(s.initial[i].p, ref[i].p) << what << " agent " << i;
    ASSERT_EQ(s.initial[i].theta, ref[i].theta) << what << " agent " << i;
    ASSERT_EQ(s.initial[i].v, ref[i].v) << what << " agent " << i;
  }
}

}  // namespace

TEST(InitialConditions, GridGeneratorGivesTheAllPairsStartOnSeededScenes) {
  int checked = 0;
  for (const char* filter : {"off", "paper", "flockbox"})
    for (const int n : {2, 7, 40, 300})
      for (unsigned long long seed = 1; seed <= 4; ++seed) {
        json d = bench_scene(n, filter, 10);
        d["seed"] = seed;
        d["agents"]["leader"] = static_cast<int>(seed % static_cast<unsigned long long>(n));
        if (seed == 4) d["agents"]["random"]["min_gap"] = 0.0;  // bodies may nearly touch: only the band and r decide
        expect_same_start(d, std::string(filter) + " n=" + std::to_string(n) + " seed=" + std::to_string(seed));
        ++checked;
      }
  // The shipped default (anisotropic, rotated field) on 20 seeds, and a complete graph.
  const json def = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  for (unsigned long long seed = 1; seed <= 20; ++seed) {
    json d = def;
    d["seed"] = seed;
    expect_same_start(d, "default seed=" + std::to_string(seed));
    d["graph"] = {{"type", "complete"}};
    d["safety"]["filter"] = "off";  // the CBF filters need a dynamic graph
    expect_same_start(d, "default complete seed=" + std::to_string(seed));
    checked += 2;
  }
  EXPECT_EQ(checked, 88);
}

void expect_load_error(const json& doc, const std::string& part) {
  try {
    load_scenario(doc, "t");
    FAIL() << "expected an error naming '" << part << "'";
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST(InitialConditions, ChecksNameTheFirstOffendingPair) {
  json d = bench_scene(6, "flockbox", 10);
  d["agents"].erase("random");
  // Agents 1-4 and 2-5 overlap; the all-pairs loop names (1, 4) first.
  d["agents"]["initial"] = json::parse("[[0,0,0],[1,0,0],[0.5,0.6,0],[0,0.6,0],[1.05,0,0],[0.55,0.6,0]]");
  expect_load_error(d, "agents 1 and 4: initial bodies overlap");
  // No overlap, but mu_03 = 2 * 0.11 = 0.22 <= d_r = 0.25 and mu_25 likewise: (0, 3) first.
  d["agents"]["initial"] = json::parse("[[0,0,0],[0.5,0,0],[0.5,0.5,0],[0,0.11,0],[0,0.5,0],[0.5,0.61,0]]");
  expect_load_error(d, "agents 0 and 3: initial mu_ij = 0.22");
  // Two clusters 10 m apart (mu = 20 > r = 2): two components.
  d["agents"]["initial"] = json::parse("[[0,0,0],[0.3,0,0],[0,0.3,0],[10,0,0],[10.3,0,0],[10,0.3,0]]");
  expect_load_error(d, "has 2 components");
}
