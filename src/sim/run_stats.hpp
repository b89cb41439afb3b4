#pragma once
// Whole-run aggregates for summary.json, updated every step.
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

namespace flockbox {

struct RunStats {
  long steps = 0;
  double leader_final_distance = 0.0;
  double time_to_source = -1.0;       ///< first t with leader within source_tolerance (−1: never)
  double final_flock_error = 0.0, max_flock_error = 0.0;  ///< max over followers
  double min_mu = 1e300;              ///< over edges and steps
  double min_gap = 1e300;             ///< min surface gap between agents (m)
  double min_obstacle_clearance = 1e300;
  long edges_broken = 0, edges_appeared = 0;
  long initial_edges_broken = 0;      ///< edges present at t = 0 that broke at least once (distinct edges)
  long initial_edge_breaks = 0;       ///< break events of those edges (an edge that broke twice counts 2)
  long steps_disconnected = 0;
  bool stayed_connected = true;
  long steps_mu_below_dr = 0;         ///< steps with any edge μ ≤ d_r
  // Band exits, every filter mode (sim/band_exits.hpp). Events count each departure once.
  long initial_edges = 0;             ///< edges at t = 0
  long band_exits_lower = 0, band_exits_upper = 0;                  ///< events, all edges
  long initial_band_exits_lower = 0, initial_band_exits_upper = 0;  ///< events, initial edges
  long initial_edges_exited_lower = 0, initial_edges_exited_upper = 0;  ///< distinct initial edges
  long edges_lost_other = 0;          ///< edges gone while μ < r (line of sight blocked)
  // Mission (sim/mission.hpp): the leader's distance to the source deadlock_time before the end.
  double leader_distance_window_start = -1.0;
  // Safety.
  double min_h = 1e300;
  long steps_h_nonpositive = 0;
  double max_gamma = 0.0;
  long degenerate_speed = 0, band_edge = 0, coincident = 0, nan_input = 0, dt_guard_scaled = 0, infeasible = 0,
       band_conflict = 0, tentative_edge_steps = 0, no_neighbor_followers = 0, fixed_point_unconverged = 0;
  // Implicit speeds (filter off): residual max_i |b_i + Σ c v − v_i|, steps with a component cut off
  // from the leader, steps with a singular I − C there (speeds not unique; Jacobi fallback).
  double max_fixed_point_residual = 0.0;
  long implicit_leaderless_steps = 0, implicit_singular_steps = 0;
  long box_violations = 0;            ///< commands outside U_adm (must stay 0)
  std::vector<float> qp_time_us;      ///< sampled per-agent filter times
  // Deadlock (issue: obstacle clutter).
  double slow_since = -1.0;
  bool deadlock = false;
  double deadlock_time = -1.0;
  // flockbox liveness additions (LivenessCounters; docs/safety.md §Liveness).
  long deadlocks_detected = 0, deadlocks_resolved = 0, escape_steps = 0, restore_steps = 0, paced_steps = 0,
       spacing_steps = 0, detour_steps = 0;
  long follow_steps = 0, boundary_hits = 0, yield_steps = 0;  ///< boundary_following, right_of_way
  long trail_steps = 0;  ///< trail_following
  long routed_pulls = 0;  ///< routed_pulls
  long backtracks = 0, backtrack_steps = 0;  ///< leader_backtrack
  long steer_changed = 0;             ///< filter calls whose ω differs from clamp(ω_nom)
  double wall_seconds = 0.0;
};

}  // namespace flockbox
