#pragma once
// Analysis of undirected graphs on agents 0..n−1 given as sorted edge lists (graph/edge.hpp).
#include <span>
#include <vector>

#include "graph/edge.hpp"

namespace flockbox {

/// CSR adjacency: neighbours of i are neighbors[offsets[i] .. offsets[i+1]), ascending.
struct Adjacency {
  std::vector<int> offsets;    ///< (n+1)
  std::vector<int> neighbors;  ///< (2·|E|)
  int size() const { return offsets.empty() ? 0 : static_cast<int>(offsets.size()) - 1; }
  std::span<const int> of(int i) const {
    return {neighbors.data() + offsets[i], static_cast<std::size_t>(offsets[i + 1] - offsets[i])};
  }
};

/// Fills adj for n vertices (reusing its storage). Throws std::invalid_argument for n < 0 or an
/// edge with i ≥ j or an endpoint outside [0, n).
void build_adjacency(int n, std::span<const Edge> edges, Adjacency& adj);

struct Connectivity {
  bool connected;  ///< true iff components ≤ 1 (the empty graph, n = 0, counts as connected)
  int components;  ///< number of connected components (isolated vertices count)
};

/// Union-find (path halving, union by size). Same validation as build_adjacency.
Connectivity analyze_connectivity(int n, std::span<const Edge> edges);

struct EdgeDiff {
  std::vector<Edge> appeared;  ///< in cur, not in prev (sorted)
  std::vector<Edge> broken;    ///< in prev, not in cur (sorted)
};

/// Sorted merge of two sorted, duplicate-free edge lists. Throws std::invalid_argument if either
/// list is not strictly increasing (naming the position).
void diff_edges(std::span<const Edge> prev, std::span<const Edge> cur, EdgeDiff& out);

/// λ₂ of the Laplacian L = D − A (Fiedler value): > 0 iff connected, 0 for n ≤ 1.
/// Dense O(n³) Eigen::SelfAdjointEigenSolver: meant for analysis with n up to a few hundred.
double algebraic_connectivity(int n, std::span<const Edge> edges);

}  // namespace flockbox
