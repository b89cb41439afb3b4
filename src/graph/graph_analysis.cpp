#include "graph/graph_analysis.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace flockbox {

namespace {

void validate(int n, std::span<const Edge> edges, const char* who) {
  if (n < 0) throw std::invalid_argument(std::string(who) + ": n must be >= 0, got " + std::to_string(n));
  for (std::size_t k = 0; k < edges.size(); ++k) {
    const Edge& e = edges[k];
    if (e.i < 0 || e.j >= n || e.i >= e.j)
      throw std::invalid_argument(std::string(who) + ": edge " + std::to_string(k) + " = (" + std::to_string(e.i) +
                                  ", " + std::to_string(e.j) + ") needs 0 <= i < j < n = " + std::to_string(n));
  }
}

void check_sorted(std::span<const Edge> edges, const char* name) {
  for (std::size_t k = 1; k < edges.size(); ++k)
    if (!(edges[k - 1] < edges[k]))
      throw std::invalid_argument(std::string("diff_edges: ") + name + " is not strictly sorted at position " +
                                  std::to_string(k));
}

}  // namespace

void build_adjacency(int n, std::span<const Edge> edges, Adjacency& adj) {
  validate(n, edges, "build_adjacency");
  adj.offsets.assign(static_cast<std::size_t>(n) + 1, 0);
  for (const Edge& e : edges) {
    ++adj.offsets[e.i + 1];
    ++adj.offsets[e.j + 1];
  }
  std::partial_sum(adj.offsets.begin(), adj.offsets.end(), adj.offsets.begin());
  adj.neighbors.resize(adj.offsets[n]);
  // Counting-sort fill: j-side entries come in ascending i, i-side entries in ascending j, and every
  // neighbour of v added as "i < v" precedes those added as "j > v" — provided the list is sorted.
  std::vector<int> fill(adj.offsets.begin(), adj.offsets.end() - 1);
  for (const Edge& e : edges) adj.neighbors[fill[e.j]++] = e.i;
  for (const Edge& e : edges) adj.neighbors[fill[e.i]++] = e.j;
  // Fallback for unsorted input: sort each row (no-op cost when already sorted).
  for (int v = 0; v < n; ++v) {
    auto b = adj.neighbors.begin() + adj.offsets[v], en = adj.neighbors.begin() + adj.offsets[v + 1];
    if (!std::is_sorted(b, en)) std::sort(b, en);
  }
}

Connectivity analyze_connectivity(int n, std::span<const Edge> edges) {
  validate(n, edges, "analyze_connectivity");
  std::vector<int> parent(n), size(n, 1);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) {
      parent[x] = parent[parent[x]];
      x = parent[x];
    }
    return x;
  };
  int components = n;
  for (const Edge& e : edges) {
    int a = find(e.i), b = find(e.j);
    if (a == b) continue;
    if (size[a] < size[b]) std::swap(a, b);
    parent[b] = a;
    size[a] += size[b];
    --components;
  }
  return {components <= 1, components};
}

void diff_edges(std::span<const Edge> prev, std::span<const Edge> cur, EdgeDiff& out) {
  check_sorted(prev, "prev");
  check_sorted(cur, "cur");
  out.appeared.clear();
  out.broken.clear();
  std::size_t a = 0, b = 0;
  while (a < prev.size() && b < cur.size()) {
    if (prev[a] < cur[b]) {
      out.broken.push_back(prev[a++]);
    } else if (cur[b] < prev[a]) {
      out.appeared.push_back(cur[b++]);
    } else {
      ++a;
      ++b;
    }
  }
  out.broken.insert(out.broken.end(), prev.begin() + static_cast<std::ptrdiff_t>(a), prev.end());
  out.appeared.insert(out.appeared.end(), cur.begin() + static_cast<std::ptrdiff_t>(b), cur.end());
}

double algebraic_connectivity(int n, std::span<const Edge> edges) {
  validate(n, edges, "algebraic_connectivity");
  if (n <= 1) return 0.0;
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(n, n);
  for (const Edge& e : edges) {
    L(e.i, e.i) += 1.0;
    L(e.j, e.j) += 1.0;
    L(e.i, e.j) -= 1.0;
    L(e.j, e.i) -= 1.0;
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(L, Eigen::EigenvaluesOnly);
  if (es.info() != Eigen::Success) throw std::runtime_error("algebraic_connectivity: eigen solver failed");
  return es.eigenvalues()[1];  // ascending; eigenvalues()[0] ≈ 0
}

}  // namespace flockbox
