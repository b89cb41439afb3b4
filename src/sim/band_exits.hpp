#pragma once
// Band exits of the proximity graph, counted in every filter mode (docs/mission.md). An edge leaves
// the band d_r < μ_ij < r at the lower edge (μ ≤ d_r: the pair is too close, it stays in the graph)
// or at the upper edge (μ ≥ r: the graph builder drops it, so no trace row ever shows its h ≤ 0).
// Counted here from the graph itself, independently of any filter's own diagnostics.
#include <span>
#include <vector>

#include "core/math_types.hpp"
#include "graph/edge.hpp"

namespace flockbox {

struct RunStats;

/// What happened to the edges in one step.
struct BandExitStep {
  int lower = 0;           ///< edges that entered μ ≤ d_r this step
  int upper = 0;           ///< edges of the previous step gone with μ ≥ r now
  int other_breaks = 0;    ///< edges gone with μ < r (line of sight blocked)
  std::vector<Edge> upper_edges;  ///< the upper exits of this step (sorted), for their h
};

class BandExitCounter {
 public:
  /// The graph at t = 0 (sorted edges); its edges are the "initial edges". Edges already at
  /// μ ≤ d_r at t = 0 count as lower exits (a filter is refused such a start at load).
  void start(std::span<const Edge> edges, std::span<const Vec2> grads, double d_r, RunStats& st);
  /// One later step: `edges` the current graph, `broken` the edges of the previous step that are
  /// gone, `grads` the measured ∇J of every agent (n). Updates the counters in `st`.
  const BandExitStep& update(std::span<const Edge> edges, std::span<const Edge> broken, std::span<const Vec2> grads,
                             double r, double d_r, RunStats& st);

 private:
  void lower_exits(std::span<const Edge> edges, std::span<const Vec2> grads, double d_r, RunStats& st);

  std::vector<Edge> initial_;        // sorted
  std::vector<char> initial_lower_, initial_upper_;  // (|initial_|) ever exited
  std::vector<Edge> below_, below_next_;  // edges at μ ≤ d_r now (sorted)
  BandExitStep step_;
};

}  // namespace flockbox
