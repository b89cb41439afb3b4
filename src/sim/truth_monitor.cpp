#include "sim/truth_monitor.hpp"

#include <algorithm>

#include "graph/graph_analysis.hpp"

namespace flockbox {

void TruthMonitor::update(long step, std::span<const Edge> edges, std::span<const Vec2> grads, bool connected, double r,
                          double d_r) {
  if (step == 0) {
    exits_.start(edges, grads, d_r, exit_stats_);
    st_.initial_edges = static_cast<long>(edges.size());
  } else {
    broken_.clear();
    std::set_difference(prev_.begin(), prev_.end(), edges.begin(), edges.end(), std::back_inserter(broken_));
    exits_.update(edges, broken_, grads, r, d_r, exit_stats_);
    for (const Edge& e : broken_)
      if (const auto it = std::lower_bound(initial_.begin(), initial_.end(), e); it != initial_.end() && *it == e) {
        ++st_.initial_edge_breaks;
        char& once = initial_broke_[static_cast<std::size_t>(it - initial_.begin())];
        if (!once) once = 1, ++st_.initial_edges_broken;
      }
  }
  if (step == 0) {
    initial_.assign(edges.begin(), edges.end());
    initial_broke_.assign(initial_.size(), 0);
  }
  prev_.assign(edges.begin(), edges.end());
  st_.initial_edges_exited_lower = exit_stats_.initial_edges_exited_lower;
  st_.initial_edges_exited_upper = exit_stats_.initial_edges_exited_upper;
  bool below = false;
  for (const Edge& e : edges) {
    // Both directions, as the measured figure takes them from the directed rows (‖a − b‖ = ‖b − a‖ bitwise).
    const double mu = (grads[static_cast<std::size_t>(e.j)] - grads[static_cast<std::size_t>(e.i)]).norm();
    st_.min_mu = std::min(st_.min_mu, mu);
    if (mu <= d_r) below = true;
  }
  if (below) ++st_.steps_mu_below_d_r;
  if (!connected) {
    st_.stayed_connected = false;
    ++st_.steps_disconnected;
  }
}

void TruthMonitor::count_readings(long readings, long outside) {
  st_.readings += readings;
  st_.readings_outside_bound += outside;
}

void TruthMonitor::count_gate(long accepted, long rejected, long not_ready, long gated_outside, double risk) {
  st_.gated_outside_bound += gated_outside;
  st_.gate_risk += risk;
  st_.gate_accepted += accepted;
  st_.gate_rejected += rejected;
  st_.gate_not_ready += not_ready;
}

}  // namespace flockbox
