#pragma once
// Proximity graph in gradient space: agent i sits at g_i = ∇J(p_i) and (i, j) is an edge iff
// ‖g_i − g_j‖ < r (strict; eq:mu_ij with μ_ij < r).
#include <cstddef>
#include <memory>
#include <span>
#include <vector>

#include "core/math_types.hpp"
#include "graph/edge.hpp"

namespace flockbox {

/// The edge test shared by every builder, so all of them agree bit for bit on boundary cases:
/// (a−b)ₓ² + (a−b)ᵧ² < r², plus coincident points whenever r > 0 (r² underflows for r < 1e-154;
/// radii are expected well inside [1e-150, 1e150]).
inline bool within_radius(const Vec2& a, const Vec2& b, double r) {
  const double dx = a.x() - b.x(), dy = a.y() - b.y();
  const double d2 = dx * dx + dy * dy;
  return d2 < r * r || (d2 == 0.0 && r > 0.0);
}

/// How ProximityGraphBuilder finds candidate pairs. All are exact and return identical edges.
enum class ProximityMethod {
  /// Uniform grid in gradient space with cells of side ≥ r (the default): a pair with μ < r lies in the
  /// same or adjacent cells, so each point is tested against its own cell and 4 forward neighbours.
  /// O(n + cells + k). Falls back to BoxIntersection when the points' extent needs more than
  /// max(4n, 4096) cells (sparse clusters far apart).
  UniformGrid,
  /// CGAL box_intersection_d (streamed segment tree) on axis-aligned squares of side r around each
  /// point, then the exact disk test. O(n log² n + k) worst case; the reference of the grid.
  BoxIntersection,
  /// CGAL Delaunay triangulation (EPICK) over merged coincident sites, then a BFS over Delaunay
  /// neighbours inside each site's disk. Exact because every site t in a disk centred at site c
  /// has a Delaunay neighbour strictly closer to c (walk segment t→c out of t's Voronoi cell).
  /// O(n log n + n·k²) for mean degree k.
  Delaunay,
};

/// Builds the r-disk graph every simulation step. Internal buffers are kept between calls; one
/// instance is not thread-safe.
class ProximityGraphBuilder {
 public:
  explicit ProximityGraphBuilder(ProximityMethod method = ProximityMethod::UniformGrid);
  ~ProximityGraphBuilder();
  ProximityGraphBuilder(ProximityGraphBuilder&&) noexcept;
  ProximityGraphBuilder& operator=(ProximityGraphBuilder&&) noexcept;

  /// points: (n) gradient-space positions. r: radius (signal/m), r ≥ 0 or +inf (r = 0 gives no
  /// edges). out: replaced by the sorted edge list. Coincident points are joined (0 < r).
  /// Throws std::invalid_argument for a non-finite point (naming its index), NaN or negative r,
  /// or n above INT_MAX.
  void build(std::span<const Vec2> points, double r, std::vector<Edge>& out);

  ProximityMethod method() const { return method_; }

 private:
  struct Impl;
  ProximityMethod method_;
  std::unique_ptr<Impl> impl_;
};

/// O(n²) reference with the same edge test and the same validation as the builder.
void brute_force_edges(std::span<const Vec2> points, double r, std::vector<Edge>& out);

/// All n(n−1)/2 edges of K_n, sorted. Throws std::invalid_argument for n < 0.
void complete_graph_edges(int n, std::vector<Edge>& out);

}  // namespace flockbox
