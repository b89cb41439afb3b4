#include "sim/band_exits.hpp"

#include <gtest/gtest.h>

#include "sim/run_stats.hpp"

using namespace flockbox;

namespace {
// Gradients on a line: μ_ij = |g_i − g_j|.
std::vector<Vec2> line(std::initializer_list<double> xs) {
  std::vector<Vec2> g;
  for (double x : xs) g.emplace_back(x, 0.0);
  return g;
}
}  // namespace

TEST(BandExits, UpperExitOfAnInitialEdgeIsCountedOnce) {
  RunStats st;
  BandExitCounter c;
  const std::vector<Edge> e0{{0, 1}, {1, 2}};
  c.start(e0, line({0.0, 1.0, 2.0}), 0.5, st);
  EXPECT_EQ(st.initial_edges, 2);
  // Agent 2 moves out to μ = 3 ≥ r = 2.5: the graph builder dropped (1, 2).
  const std::vector<Edge> e1{{0, 1}};
  const std::vector<Edge> broken{{1, 2}};
  const BandExitStep& s = c.update(e1, broken, line({0.0, 1.0, 4.0}), 2.5, 0.5, st);
  EXPECT_EQ(s.upper, 1);
  ASSERT_EQ(s.upper_edges.size(), 1u);
  EXPECT_EQ(s.upper_edges[0], (Edge{1, 2}));
  EXPECT_EQ(st.band_exits_upper, 1);
  EXPECT_EQ(st.initial_band_exits_upper, 1);
  EXPECT_EQ(st.initial_edges_exited_upper, 1);
  EXPECT_EQ(st.band_exits_lower, 0);
  // It comes back and leaves again: two events, still one distinct initial edge.
  c.update(e0, {}, line({0.0, 1.0, 2.0}), 2.5, 0.5, st);
  c.update(e1, broken, line({0.0, 1.0, 4.0}), 2.5, 0.5, st);
  EXPECT_EQ(st.band_exits_upper, 2);
  EXPECT_EQ(st.initial_band_exits_upper, 2);
  EXPECT_EQ(st.initial_edges_exited_upper, 1);
}

TEST(BandExits, LowerExitCountsEntriesNotSteps) {
  RunStats st;
  BandExitCounter c;
  const std::vector<Edge> e{{0, 1}};
  c.start(e, line({0.0, 1.0}), 0.5, st);
  c.update(e, {}, line({0.0, 0.4}), 2.5, 0.5, st);  // μ = 0.4 ≤ d_r
  c.update(e, {}, line({0.0, 0.3}), 2.5, 0.5, st);  // still below: the same exit
  EXPECT_EQ(st.band_exits_lower, 1);
  EXPECT_EQ(st.initial_edges_exited_lower, 1);
  c.update(e, {}, line({0.0, 1.0}), 2.5, 0.5, st);
  c.update(e, {}, line({0.0, 0.5}), 2.5, 0.5, st);  // μ = d_r exactly is outside the open band
  EXPECT_EQ(st.band_exits_lower, 2);
  EXPECT_EQ(st.initial_band_exits_lower, 2);
  EXPECT_EQ(st.initial_edges_exited_lower, 1);
}

TEST(BandExits, NewEdgesAndLineOfSightLossesAreNotInitialUpperExits) {
  RunStats st;
  BandExitCounter c;
  c.start(std::vector<Edge>{{0, 1}}, line({0.0, 1.0, 9.0}), 0.5, st);
  // (1, 2) appears, then goes out of range: an upper exit of a non-initial edge.
  c.update(std::vector<Edge>{{0, 1}, {1, 2}}, {}, line({0.0, 1.0, 2.0}), 2.5, 0.5, st);
  c.update(std::vector<Edge>{{0, 1}}, std::vector<Edge>{{1, 2}}, line({0.0, 1.0, 9.0}), 2.5, 0.5, st);
  EXPECT_EQ(st.band_exits_upper, 1);
  EXPECT_EQ(st.initial_band_exits_upper, 0);
  EXPECT_EQ(st.initial_edges_exited_upper, 0);
  // (0, 1) is dropped while μ < r (a blocked line of sight): a break, not a band exit.
  c.update({}, std::vector<Edge>{{0, 1}}, line({0.0, 1.0, 9.0}), 2.5, 0.5, st);
  EXPECT_EQ(st.band_exits_upper, 1);
  EXPECT_EQ(st.edges_lost_other, 1);
}
