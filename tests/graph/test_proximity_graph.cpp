#include "graph/proximity_graph.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/random.hpp"

namespace flockbox {
namespace {

std::vector<Vec2> uniform_points(Rng& rng, int n, double side) {
  std::vector<Vec2> p(n);
  for (auto& q : p) q = Vec2(rng.uniform(0, side), rng.uniform(0, side));
  return p;
}

// A few tight Gaussian clusters, plus exact duplicates and points snapped to a coarse lattice
// (many cocircular / collinear configurations and distances exactly equal to r).
std::vector<Vec2> clustered_points(Rng& rng, int n, double side) {
  std::vector<Vec2> p;
  const int clusters = 1 + static_cast<int>(rng.index(5));
  std::vector<Vec2> centres = uniform_points(rng, clusters, side);
  for (int k = 0; k < n; ++k) {
    const double u = rng.uniform();
    if (u < 0.1 && !p.empty()) {
      p.push_back(p[rng.index(p.size())]);  // exact duplicate
    } else if (u < 0.3) {
      p.emplace_back(std::floor(rng.uniform(0, side)), std::floor(rng.uniform(0, side)));  // lattice
    } else {
      const Vec2& c = centres[rng.index(centres.size())];
      p.push_back(c + 0.05 * side * Vec2(rng.normal(), rng.normal()));
    }
  }
  return p;
}

// Returns the number of edges compared.
class ProximityGraph : public ::testing::TestWithParam<ProximityMethod> {};

long long expect_same(std::span<const Vec2> pts, double r, ProximityGraphBuilder& b, const std::string& what) {
  std::vector<Edge> fast, slow;
  b.build(pts, r, fast);
  brute_force_edges(pts, r, slow);
  EXPECT_EQ(fast.size(), slow.size()) << what;
  EXPECT_TRUE(fast == slow) << what;
  EXPECT_TRUE(std::is_sorted(fast.begin(), fast.end())) << what;
  return static_cast<long long>(fast.size());
}

TEST_P(ProximityGraph, MatchesBruteForceOnRandomSets) {
  Rng rng(20240601);
  ProximityGraphBuilder builder(GetParam());  // reused across calls, as in the simulator
  const std::vector<int> sizes{0, 1, 2, 3, 4, 5, 7, 10, 20, 50, 100, 300, 1000, 2000};
  int cases = 0;
  long long total_edges = 0;
  for (int rep = 0; rep < 16; ++rep) {
    for (int n : sizes) {
      const bool clustered = (rep % 2) == 1;
      const double side = 10.0;
      const std::vector<Vec2> pts = clustered ? clustered_points(rng, n, side) : uniform_points(rng, n, side);
      // Radius for mean degree ≈ 2..12 on the uniform sets; the integer radius hits lattice distances exactly.
      const double r = (rep % 4 == 3) ? 1.0 : side * std::sqrt((2.0 + rng.uniform(0, 10)) / (3.14159 * std::max(n, 1)));
      total_edges += expect_same(pts, r, builder, "rep " + std::to_string(rep) + " n " + std::to_string(n));
      ++cases;
    }
  }
  EXPECT_GE(cases, 200);
  EXPECT_GT(total_edges, 10000);  // the comparison was not vacuous
}

TEST_P(ProximityGraph, BoundaryDistanceIsExcluded) {
  // Distances exactly r (3-4-5 triangle, axis-aligned unit steps) are not edges; just below are.
  const std::vector<Vec2> pts{{0, 0}, {3, 4}, {5, 0}, {0, 5}, {0, 4.999999}};
  std::vector<Edge> e, ref;
  ProximityGraphBuilder b(GetParam());
  b.build(pts, 5.0, e);
  brute_force_edges(pts, 5.0, ref);
  EXPECT_EQ(e, ref);
  std::vector<Edge> truth;
  for (int i = 0; i < 5; ++i)
    for (int j = i + 1; j < 5; ++j)
      if ((pts[i] - pts[j]).squaredNorm() < 25.0) truth.push_back({i, j});
  EXPECT_EQ(e, truth);
  EXPECT_TRUE(std::find(e.begin(), e.end(), Edge{0, 1}) == e.end());  // exactly 5 apart
  EXPECT_TRUE(std::find(e.begin(), e.end(), Edge{0, 2}) == e.end());
  EXPECT_TRUE(std::find(e.begin(), e.end(), Edge{0, 3}) == e.end());
  EXPECT_TRUE(std::find(e.begin(), e.end(), Edge{0, 4}) != e.end());
}

TEST_P(ProximityGraph, UnitLatticeWithRadiusOne) {
  // Grid spacing exactly r: every lattice neighbour is on the boundary, so no edges at all; a
  // radius a hair larger gives the 4-neighbour grid. Fully cocircular Delaunay input.
  std::vector<Vec2> pts;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 20; ++x) pts.emplace_back(x, y);
  ProximityGraphBuilder b(GetParam());
  std::vector<Edge> e;
  b.build(pts, 1.0, e);
  EXPECT_TRUE(e.empty());
  b.build(pts, std::nextafter(1.0, 2.0), e);
  EXPECT_EQ(e.size(), 2u * 20u * 19u);
  b.build(pts, 1.5, e);  // adds diagonals (√2 < 1.5)
  EXPECT_EQ(e.size(), 2u * 20u * 19u + 2u * 19u * 19u);
}

TEST_P(ProximityGraph, DuplicatesAndCollinearPoints) {
  ProximityGraphBuilder b(GetParam());
  std::vector<Edge> e;
  // All points coincident: complete graph.
  const std::vector<Vec2> same(6, Vec2(1.25, -3.5));
  b.build(same, 1e-6, e);
  std::vector<Edge> k6;
  complete_graph_edges(6, k6);
  EXPECT_EQ(e, k6);
  // Two coincident groups far apart.
  const std::vector<Vec2> two{{0, 0}, {10, 0}, {0, 0}, {10, 0}, {0, 0}};
  b.build(two, 1.0, e);
  EXPECT_EQ(e, (std::vector<Edge>{{0, 2}, {0, 4}, {1, 3}, {2, 4}}));
  // Collinear (1-D Delaunay) with spacing 1, r = 2.5: links to the next two.
  std::vector<Vec2> line;
  for (int k = 0; k < 10; ++k) line.emplace_back(9 - k, 2.0 * (9 - k));  // reversed order, slope 2
  b.build(line, 2.5 * std::sqrt(5.0), e);
  EXPECT_EQ(e.size(), 9u + 8u);
  expect_same(line, 2.5 * std::sqrt(5.0), b, "collinear");
  // Signed zeros are the same location.
  const std::vector<Vec2> zeros{{0.0, -0.0}, {-0.0, 0.0}};
  b.build(zeros, 0.5, e);
  EXPECT_EQ(e, (std::vector<Edge>{{0, 1}}));
}

TEST_P(ProximityGraph, SmallAndDegenerateInputs) {
  ProximityGraphBuilder b(GetParam());
  std::vector<Edge> e{{0, 1}};
  b.build({}, 1.0, e);
  EXPECT_TRUE(e.empty());  // out is replaced
  const std::vector<Vec2> one{{3, 3}};
  b.build(one, 1.0, e);
  EXPECT_TRUE(e.empty());
  const std::vector<Vec2> two{{0, 0}, {0, 0}};
  b.build(two, 0.0, e);  // 0 < 0 is false
  EXPECT_TRUE(e.empty());
  b.build(two, 1e-300, e);
  EXPECT_EQ(e.size(), 1u);
  Rng rng(5);
  const std::vector<Vec2> pts = uniform_points(rng, 50, 1.0);
  b.build(pts, std::numeric_limits<double>::infinity(), e);
  std::vector<Edge> k50;
  complete_graph_edges(50, k50);
  EXPECT_EQ(e, k50);
}

TEST_P(ProximityGraph, RejectsNonFinitePointsNamingTheIndex) {
  std::vector<Vec2> pts{{0, 0}, {1, 1}, {2, 2}, {3, 3}};
  pts[2].y() = std::nan("");
  ProximityGraphBuilder b(GetParam());
  std::vector<Edge> e;
  for (int which = 0; which < 2; ++which) {
    try {
      if (which == 0) b.build(pts, 1.0, e);
      else brute_force_edges(pts, 1.0, e);
      FAIL() << "expected throw";
    } catch (const std::invalid_argument& ex) {
      EXPECT_NE(std::string(ex.what()).find("point 2"), std::string::npos) << ex.what();
    }
  }
  pts[2] = Vec2(INFINITY, 0);
  EXPECT_THROW(b.build(pts, 1.0, e), std::invalid_argument);
  pts[2] = Vec2(2, 2);
  EXPECT_THROW(b.build(pts, -1.0, e), std::invalid_argument);
  EXPECT_THROW(b.build(pts, std::nan(""), e), std::invalid_argument);
  EXPECT_NO_THROW(b.build(pts, 1.0, e));
}

INSTANTIATE_TEST_SUITE_P(Methods, ProximityGraph,
                         ::testing::Values(ProximityMethod::UniformGrid, ProximityMethod::BoxIntersection,
                                           ProximityMethod::Delaunay),
                         [](const auto& info) {
                           switch (info.param) {
                             case ProximityMethod::UniformGrid: return std::string("UniformGrid");
                             case ProximityMethod::BoxIntersection: return std::string("BoxIntersection");
                             case ProximityMethod::Delaunay: return std::string("Delaunay");
                           }
                           return std::string("unknown");
                         });

TEST(CompleteGraph, CountsAndOrder) {
  std::vector<Edge> e;
  for (int n : {0, 1, 2, 5, 37}) {
    complete_graph_edges(n, e);
    EXPECT_EQ(e.size(), static_cast<std::size_t>(n * (n - 1) / 2)) << n;
    EXPECT_TRUE(std::is_sorted(e.begin(), e.end()));
    EXPECT_TRUE(std::adjacent_find(e.begin(), e.end()) == e.end());
  }
  complete_graph_edges(3, e);
  EXPECT_EQ(e, (std::vector<Edge>{{0, 1}, {0, 2}, {1, 2}}));
  EXPECT_THROW(complete_graph_edges(-1, e), std::invalid_argument);
}

TEST(ProximityGraphMethods, DefaultIsUniformGridAndMethodsAgree) {
  EXPECT_EQ(ProximityGraphBuilder().method(), ProximityMethod::UniformGrid);
  Rng rng(77);
  ProximityGraphBuilder grid, box(ProximityMethod::BoxIntersection), del(ProximityMethod::Delaunay);
  std::vector<Edge> a, b, c;
  for (int rep = 0; rep < 5; ++rep) {
    const std::vector<Vec2> pts = clustered_points(rng, 3000, 100.0);
    box.build(pts, 2.0, a);
    del.build(pts, 2.0, b);
    grid.build(pts, 2.0, c);
    EXPECT_EQ(a, b);
    EXPECT_EQ(a, c);
    EXPECT_FALSE(a.empty());
  }
  // Large coordinates with a small radius: the padded boxes must not drop near pairs.
  std::vector<Vec2> far;
  for (int k = 0; k < 200; ++k) far.emplace_back(1e9 + 1e-3 * rng.uniform(), -1e9 + 1e-3 * rng.uniform());
  box.build(far, 2e-4, a);
  brute_force_edges(far, 2e-4, b);
  EXPECT_EQ(a, b);
  EXPECT_FALSE(a.empty());
}

// The grid against CGAL's box intersection (the reference) and brute force: many seeded random sets with
// duplicates, points at exactly distance r along an axis and a diagonal (a 3-4-5 triangle), points on
// cell boundaries (multiples of r), and extents sparse enough to fall back to the boxes.
TEST(ProximityGraphMethods, GridMatchesCgalAndBruteForceIncludingDistanceExactlyR) {
  Rng rng(4242);
  ProximityGraphBuilder grid(ProximityMethod::UniformGrid), box(ProximityMethod::BoxIntersection);
  std::vector<Edge> g, b, f;
  int at_r_pairs = 0;
  for (int rep = 0; rep < 60; ++rep) {
    const double r = rep % 3 == 0 ? 1.0 : rng.uniform(0.05, 3.0);
    const int n = 2 + static_cast<int>(rng.index(600));
    const double side = rep % 10 == 9 ? 1e5 : rng.uniform(0.5, 40.0);  // rep 9, 19, ...: sparse fallback
    std::vector<Vec2> pts = rep % 2 ? clustered_points(rng, n, side) : uniform_points(rng, n, side);
    for (int k = 0; k < n / 5; ++k) {
      const Vec2 p = pts[rng.index(pts.size())];
      switch (k % 4) {
        case 0: pts.push_back(p); break;                                // duplicate
        case 1: pts.push_back(p + Vec2(r, 0.0)); break;                  // along x at r (rounding decides)
        case 2: pts.push_back(p + Vec2(0.6, 0.8) * r); break;            // diagonal at r (3-4-5)
        default: pts.emplace_back(r * std::floor(p.x() / r), r * std::floor(p.y() / r));  // cell corner
      }
    }
    pts.emplace_back(0.0, 0.0);
    pts.emplace_back(0.0, r);  // exactly r apart in both the exact and the floating-point sense
    grid.build(pts, r, g);
    box.build(pts, r, b);
    brute_force_edges(pts, r, f);
    ASSERT_EQ(g, b) << "rep " << rep << " n " << pts.size() << " r " << r;
    ASSERT_EQ(g, f) << "rep " << rep;
    const int last = static_cast<int>(pts.size()) - 1;
    EXPECT_FALSE(std::binary_search(g.begin(), g.end(), Edge{last - 1, last})) << "distance exactly r is not an edge";
    for (const Edge& e : f)
      if ((pts[e.i] - pts[e.j]).squaredNorm() >= 0.99 * r * r) ++at_r_pairs;
  }
  EXPECT_GT(at_r_pairs, 0);  // the near-boundary cases were exercised
}

TEST(Edge, OrderingIsLexicographic) {
  EXPECT_LT((Edge{0, 5}), (Edge{1, 2}));
  EXPECT_LT((Edge{1, 2}), (Edge{1, 3}));
  EXPECT_EQ((Edge{2, 3}), (Edge{2, 3}));
  EXPECT_NE((Edge{2, 3}), (Edge{2, 4}));
}

}  // namespace
}  // namespace flockbox
