#include "graph/graph_analysis.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/random.hpp"

namespace flockbox {
namespace {

std::vector<Edge> path(int n) {
  std::vector<Edge> e;
  for (int k = 0; k + 1 < n; ++k) e.push_back({k, k + 1});
  return e;
}

std::vector<Edge> complete(int n) {
  std::vector<Edge> e;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) e.push_back({i, j});
  return e;
}

TEST(Adjacency, NeighboursSortedAscending) {
  const std::vector<Edge> e{{0, 3}, {0, 4}, {1, 3}, {2, 3}, {3, 5}};
  Adjacency a;
  build_adjacency(6, e, a);
  ASSERT_EQ(a.size(), 6);
  EXPECT_EQ(std::vector<int>(a.of(3).begin(), a.of(3).end()), (std::vector<int>{0, 1, 2, 5}));
  EXPECT_EQ(std::vector<int>(a.of(0).begin(), a.of(0).end()), (std::vector<int>{3, 4}));
  EXPECT_TRUE(a.of(4).size() == 1 && a.of(4)[0] == 0);
  EXPECT_EQ(a.neighbors.size(), 10u);
  // Reuse with an unsorted list and fewer vertices.
  const std::vector<Edge> u{{1, 2}, {0, 2}, {0, 1}};
  build_adjacency(3, u, a);
  EXPECT_EQ(std::vector<int>(a.of(2).begin(), a.of(2).end()), (std::vector<int>{0, 1}));
  EXPECT_EQ(a.offsets.size(), 4u);
  build_adjacency(0, {}, a);
  EXPECT_EQ(a.size(), 0);
}

TEST(Adjacency, RejectsBadEdges) {
  Adjacency a;
  const std::vector<Edge> out_of_range{{0, 7}};
  try {
    build_adjacency(5, out_of_range, a);
    FAIL() << "expected throw";
  } catch (const std::invalid_argument& ex) {
    EXPECT_NE(std::string(ex.what()).find("(0, 7)"), std::string::npos) << ex.what();
    EXPECT_NE(std::string(ex.what()).find("n = 5"), std::string::npos) << ex.what();
  }
  const std::vector<Edge> reversed{{2, 1}};
  EXPECT_THROW(build_adjacency(5, reversed, a), std::invalid_argument);
  EXPECT_THROW(analyze_connectivity(5, reversed), std::invalid_argument);
  EXPECT_THROW(build_adjacency(-1, {}, a), std::invalid_argument);
}

TEST(Connectivity, KnownGraphs) {
  EXPECT_EQ(analyze_connectivity(0, {}).components, 0);
  EXPECT_TRUE(analyze_connectivity(0, {}).connected);
  EXPECT_TRUE(analyze_connectivity(1, {}).connected);
  EXPECT_FALSE(analyze_connectivity(2, {}).connected);
  EXPECT_EQ(analyze_connectivity(7, {}).components, 7);
  EXPECT_TRUE(analyze_connectivity(10, path(10)).connected);
  EXPECT_TRUE(analyze_connectivity(8, complete(8)).connected);
  // Two triangles, an edge and an isolated vertex: 4 components.
  const std::vector<Edge> e{{0, 1}, {0, 2}, {1, 2}, {3, 4}, {3, 5}, {4, 5}, {6, 7}};
  const Connectivity c = analyze_connectivity(9, e);
  EXPECT_FALSE(c.connected);
  EXPECT_EQ(c.components, 4);
  // Removing the middle edge of a path splits it in two.
  std::vector<Edge> p = path(10);
  p.erase(p.begin() + 4);
  EXPECT_EQ(analyze_connectivity(10, p).components, 2);
}

TEST(Connectivity, AgreesWithLambda2OnRandomGraphs) {
  Rng rng(11);
  for (int rep = 0; rep < 60; ++rep) {
    const int n = 2 + static_cast<int>(rng.index(30));
    const double prob = rng.uniform(0.0, 0.3);
    std::vector<Edge> e;
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j)
        if (rng.uniform() < prob) e.push_back({i, j});
    const bool connected = analyze_connectivity(n, e).connected;
    const double l2 = algebraic_connectivity(n, e);
    EXPECT_EQ(connected, l2 > 1e-9) << "n " << n << " lambda2 " << l2;
  }
}

TEST(EdgeDiffTest, SortedMerge) {
  const std::vector<Edge> prev{{0, 1}, {0, 2}, {1, 3}, {2, 3}, {4, 5}};
  const std::vector<Edge> cur{{0, 2}, {0, 3}, {1, 3}, {3, 4}, {4, 5}, {5, 6}};
  EdgeDiff d;
  diff_edges(prev, cur, d);
  EXPECT_EQ(d.broken, (std::vector<Edge>{{0, 1}, {2, 3}}));
  EXPECT_EQ(d.appeared, (std::vector<Edge>{{0, 3}, {3, 4}, {5, 6}}));
  diff_edges(cur, cur, d);
  EXPECT_TRUE(d.broken.empty() && d.appeared.empty());
  diff_edges({}, cur, d);
  EXPECT_EQ(d.appeared, cur);
  EXPECT_TRUE(d.broken.empty());
  diff_edges(prev, {}, d);
  EXPECT_EQ(d.broken, prev);
  const std::vector<Edge> unsorted{{1, 2}, {0, 1}};
  EXPECT_THROW(diff_edges(unsorted, cur, d), std::invalid_argument);
}

TEST(AlgebraicConnectivity, ClosedForms) {
  for (int n : {2, 3, 5, 10, 40}) {
    EXPECT_NEAR(algebraic_connectivity(n, complete(n)), n, 1e-9) << "K_" << n;
    EXPECT_NEAR(algebraic_connectivity(n, path(n)), 2.0 - 2.0 * std::cos(std::numbers::pi / n), 1e-9) << "P_" << n;
  }
  // Cycle C_n: 2 − 2 cos(2π/n); star S_n: 1.
  const int n = 12;
  std::vector<Edge> cyc = path(n);
  cyc.push_back({0, n - 1});
  EXPECT_NEAR(algebraic_connectivity(n, cyc), 2.0 - 2.0 * std::cos(2.0 * std::numbers::pi / n), 1e-9);
  std::vector<Edge> star;
  for (int k = 1; k < n; ++k) star.push_back({0, k});
  EXPECT_NEAR(algebraic_connectivity(n, star), 1.0, 1e-9);
  EXPECT_NEAR(algebraic_connectivity(5, {}), 0.0, 1e-12);
  EXPECT_EQ(algebraic_connectivity(1, {}), 0.0);
  EXPECT_EQ(algebraic_connectivity(0, {}), 0.0);
}

}  // namespace
}  // namespace flockbox
