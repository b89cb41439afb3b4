// The shared benchmark scenes load, start connected with a leader neighbour, keep every initial
// edge inside the band and have a mean degree near 6.
#include "scenario/bench_scenes.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario/scenario_loader.hpp"

namespace flockbox {
namespace {

struct GraphFacts {
  int components = 0;
  double mean_degree = 0.0;
  double min_mu = 1e300;
};

// Brute force over μ_ij = ‖∇J_i − ∇J_j‖ = 2‖p_i − p_j‖ (H = I), independent of the graph layer.
GraphFacts facts(const Scenario& s) {
  const int n = s.n;
  std::vector<std::vector<int>> adj(n);
  GraphFacts f;
  long edges = 0;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) {
      const double mu = 2.0 * (s.initial[i].p - s.initial[j].p).norm();
      if (mu < s.r) {
        adj[i].push_back(j);
        adj[j].push_back(i);
        ++edges;
        f.min_mu = std::min(f.min_mu, mu);
      }
    }
  std::vector<int> comp(n, -1), stack;
  for (int s0 = 0; s0 < n; ++s0) {
    if (comp[s0] >= 0) continue;
    comp[s0] = f.components++;
    stack.push_back(s0);
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      for (int j : adj[i])
        if (comp[j] < 0) {
          comp[j] = comp[s0];
          stack.push_back(j);
        }
    }
  }
  f.mean_degree = 2.0 * static_cast<double>(edges) / n;
  return f;
}

class BenchScenes : public ::testing::TestWithParam<int> {};

TEST_P(BenchScenes, LoadConnectedWithMeanDegreeNearSix) {
  const int n = GetParam();
  for (const char* filter : {"off", "paper", "flockbox"}) {
    const nlohmann::json doc = bench_scene(n, filter);
    const Scenario s = load_scenario(doc, doc["name"].get<std::string>());
    EXPECT_EQ(s.n, n);
    EXPECT_EQ(s.world.mode, ActuationMode::kVelocity);
    EXPECT_EQ(s.graph, GraphMode::kDynamic);
    EXPECT_DOUBLE_EQ(s.dt, 0.01);
    EXPECT_TRUE(scenario_warnings(s).empty()) << "radius rule";
    const GraphFacts f = facts(s);
    EXPECT_EQ(f.components, 1) << filter;
    EXPECT_GT(f.mean_degree, 4.5) << filter;
    EXPECT_LT(f.mean_degree, 7.5) << filter;
    if (std::string(filter) != "off") {
      EXPECT_GT(f.min_mu, s.safety.d_r) << filter;
    }
    bool leader_has_neighbour = false;
    for (int j = 0; j < n; ++j)
      if (j != s.leader && 2.0 * (s.initial[j].p - s.initial[s.leader].p).norm() < s.r) leader_has_neighbour = true;
    EXPECT_TRUE(leader_has_neighbour);
    std::printf("bench_scene(%d, %s): side %.2f m, mean degree %.2f\n", n, filter, bench_scene_side(n), f.mean_degree);
  }
}

INSTANTIATE_TEST_SUITE_P(Sizes, BenchScenes, ::testing::Values(100, 1000));

TEST(BenchScenesErrors, RejectBadArguments) {
  EXPECT_THROW(bench_scene(1, "off"), std::invalid_argument);
  EXPECT_THROW(bench_scene(10, "qp"), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
