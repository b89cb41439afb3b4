#pragma once
// What a scenario's simulation needs in memory, estimated at load from its agents, the edges of its
// initial graph and the per-step trace rows, so that a scenario far beyond the machine is refused by
// name before it runs (instead of ending in std::bad_alloc or the OOM killer after gigabytes).
//
// The per-item costs were measured (peak RSS of `flockbox run --no-trace --no-plots`, 1000-16000
// agents on 0.3 m grids, 34 000-1 040 000 edges, Release): about 10 KB per agent and 0.9 KB per edge
// with the flockbox or paper filter, 1.4 KB per edge with the filter off (its implicit speed solve).
// The constants below round those up: the estimate is meant to be an upper bound, within 2x.
// The radio (sim/comm_channel.hpp) is counted from its layout, not measured: it keeps d + J + 1 broadcasts
// per agent (allocated up front: n = 1000, d = J = 1000 is 122 MB) and, unless ideal, per directed link of
// the initial graph its state, 8·(J + 1) B of arrival buckets (J > 0) and J + 65 B of burst chain (bursts).
#include <cstdint>
#include <string>

#include "scenario/scenario.hpp"

namespace flockbox {

inline constexpr double kMemoryBaseMb = 64.0;          ///< the process: libraries, Box2D, OSMesa
inline constexpr double kMemoryPerAgentBytes = 12e3;   ///< body, agent state, local view, QP workspace
inline constexpr double kMemoryPerEdgeBytes = 1.5e3;   ///< both directions: rows, trace terms, solver
inline constexpr double kMemoryPerTraceRowBytes = 600; ///< one agent's row of one recorded step, buffered
inline constexpr double kMemoryPerRadioMessageBytes = 96;  ///< one kept broadcast (gradient, Hessian, v, θ, flow, hops)
inline constexpr double kMemoryPerRadioLinkBytes = 256;    ///< one directed link's state, without its buckets
/// The one line for a std::bad_alloc that reaches a command's top level.
inline constexpr const char* kOutOfMemory =
    "out of memory (std::bad_alloc): the run needed more memory than this process could get; fewer agents, a smaller "
    "graph.r or fewer recorded steps need less (docs/scenario-schema.md, memory_limit_mb)";

struct MemoryEstimate {
  long long edges = 0;     ///< undirected pairs with mu_ij < r at t = 0 (n(n-1)/2 for graph.type "complete")
  bool edges_at_least = false;  ///< counting stopped early: more edges than that, already over the limit
  double agents_mb = 0, edges_mb = 0, trace_mb = 0;
  double radio_mb = 0;  ///< comm: the broadcast history n·(d + J + 1)·64 B and the links of the initial graph
  double total_mb() const { return kMemoryBaseMb + agents_mb + edges_mb + trace_mb + radio_mb; }
};

/// The estimate for a loaded scenario (initial states resolved). Counting the edges stops once they
/// alone exceed `limit_mb`, so a dense scenario costs no more time than one at the limit.
MemoryEstimate estimate_memory(const Scenario& s, double limit_mb);

/// "" or the one-line reason a scenario needing `e` is refused under `limit_mb` (the numbers, the
/// largest part and the keys that lower it, and memory_limit_mb that raises the limit).
std::string memory_refusal(const MemoryEstimate& e, long limit_mb);

}  // namespace flockbox
