#pragma once
// The run judged on the true state (issue: sensors and radios). Under gradient noise or an imperfect
// radio the agents' own figures (μ from measured gradients and old messages) judge themselves; these are
// computed from the noise-free ∇J at the true positions, on the graph those gradients make, with the
// same rules as the measured figures. With every model off the two agree exactly (tests/sim).
#include <span>
#include <vector>

#include "core/math_types.hpp"
#include "graph/edge.hpp"
#include "sim/band_exits.hpp"
#include "sim/run_stats.hpp"

namespace flockbox {

struct TruthStats {
  long steps_mu_below_d_r = 0;           ///< steps with a true edge at μ ≤ d_r
  double min_mu = 1e300;                 ///< over true edges and steps
  long initial_edges = 0;                ///< true edges at t = 0
  long initial_edges_exited_lower = 0;   ///< distinct initial edges that reached μ ≤ d_r
  long initial_edges_exited_upper = 0;   ///< distinct initial edges that reached μ ≥ r
  long initial_edges_broken = 0;         ///< initial edges that left the true graph at least once (distinct edges)
  long initial_edge_breaks = 0;          ///< break events of those edges (an edge that broke twice counts 2)
  long steps_disconnected = 0;           ///< steps whose true graph is disconnected
  bool stayed_connected = true;
  long readings = 0;                     ///< gradient readings taken (centres and offset points)
  long readings_outside_bound = 0;       ///< of them, with ‖estimate − ∇J‖ > the certified E (Gaussian tails)
  long gate_accepted = 0;                ///< sensing.gate: readings within the gate (used as read)
  long gate_rejected = 0;                ///< readings beyond it, replaced by the prediction
  long gate_not_ready = 0;               ///< readings used ungated: the prediction's bound was not below E
  long gated_outside_bound = 0;          ///< accepted or rejected readings whose estimate left E (G2 failed)
  double gate_risk = 0.0;                ///< Σ over readings of P(estimate outside its bound) (GateStep::risk)
};

class TruthMonitor {
 public:
  /// Step `step` (0, 1, ...): `edges` the graph of the true gradients `grads` (n), sorted; `connected`
  /// whether that graph is connected.
  void update(long step, std::span<const Edge> edges, std::span<const Vec2> grads, bool connected, double r,
              double d_r);
  void count_readings(long readings, long outside);
  void count_gate(long accepted, long rejected, long not_ready, long gated_outside, double risk);
  const TruthStats& stats() const { return st_; }

 private:
  TruthStats st_;
  BandExitCounter exits_;
  RunStats exit_stats_;  // BandExitCounter's counters (only its band-exit fields are used)
  std::vector<Edge> initial_, prev_, broken_;  // sorted
  std::vector<char> initial_broke_;            // (initial_) whether that initial edge has broken once
};

}  // namespace flockbox
