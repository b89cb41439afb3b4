#pragma once
// summary.json as a type (keys documented in docs/outputs.md): one to-JSON, one from-JSON. Every reader
// (the text summary, sweeps, eval, Python) reads this struct, so a renamed key fails on reading with its
// name instead of filling in a default.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/mission_diagnosis.hpp"

namespace flockbox {

/// summary.json's schema_version. A summary without the key was written before it existed (the same shape
/// as version 1) and reads as version 1.
inline constexpr int kSummarySchemaVersion = 1;

/// A summary that does not read: names the key, the value found and the rule it breaks.
class SummaryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// std::nullopt is written as null (never reached, no edges, none sensed, ...).
using OptNumber = std::optional<double>;

struct RunSummary {
  int schema_version = kSummarySchemaVersion;
  std::string scenario;
  std::uint64_t seed = 0;
  long steps = 0;
  double t_final = 0.0;
  int n = 0;
  std::string filter;

  struct Leader {
    double final_distance_to_source = 0.0, source_tolerance = 0.0;
    OptNumber time_to_source;
    bool reached_source = false;
  } leader;

  /// Filter off: how the followers' implicit speeds were solved (null with a filter on).
  struct ImplicitSpeeds {
    std::string solver;
    double tolerance = 0.0, max_residual = 0.0;
    long steps_above_tolerance = 0, steps_leaderless_component = 0, steps_singular = 0;
  };
  struct Flocking {
    double final_error = 0.0, max_error = 0.0;
    long followers_without_neighbors_steps = 0, fixed_point_unconverged_steps = 0;
    std::optional<ImplicitSpeeds> implicit_speeds;
  } flocking;

  struct BandExits {
    long lower = 0, upper = 0, initial_lower = 0, initial_upper = 0, initial_edges_exited_lower = 0,
         initial_edges_exited_upper = 0, lost_line_of_sight = 0;
  };
  struct Graph {
    OptNumber min_mu;
    long steps_mu_below_d_r = 0, edges_broken = 0, initial_edges_broken = 0, initial_edge_breaks = 0,
         initial_edges = 0;
    BandExits band_exits;
    long edges_appeared = 0;
    bool stayed_connected = true;
    long steps_disconnected = 0;
  } graph;

  struct Contacts {
    long agent_agent = 0, agent_obstacle = 0;
    OptNumber first_agent_agent_time, first_agent_obstacle_time, min_surface_gap, min_obstacle_clearance;
  } contacts;

  /// The first_* are null when no command was held.
  struct StepCap {
    long held_commands = 0;
    OptNumber first_time;
    std::optional<int> first_agent;
    OptNumber first_move, first_turn;
  } step_cap;

  struct Degenerate {
    long low_speed = 0, band_edge = 0, coincident = 0, nan_input = 0, dt_guard_scaled = 0, infeasible = 0,
         band_conflict = 0, tentative_edge_steps = 0;
  };
  struct QpTime {
    double p50 = 0.0, p90 = 0.0, p99 = 0.0;
    std::uint64_t samples = 0;
  };
  /// Present only when the run has an obstacle stage.
  struct Obstacles {
    int sensed_max = 0;
    long paper_rows = 0, truncated_steps = 0, capped_steps = 0, infeasible_steps = 0, refiltered_steps = 0,
         margin_violated_steps = 0;
    OptNumber min_slack;
  };
  struct Safety {
    OptNumber min_h;
    long steps_h_nonpositive = 0;
    double max_gamma = 0.0;
    long box_violations = 0;
    Degenerate degenerate;
    QpTime qp_time_us;
    std::optional<Obstacles> obstacles;
  } safety;

  /// The mission and why it failed when not the controller's doing (sim/mission_diagnosis.hpp);
  /// MissionResult's −1 times are null in the file.
  JudgedMission mission;

  /// Every agent nearly still for deadlock_time (a diagnostic; the deadlock is mission.deadlock).
  struct AllStill {
    bool detected = false;
    OptNumber time;
  } all_still;

  struct Gate {
    bool enabled = false;
    long accepted = 0, rejected = 0, not_ready = 0, gated_outside_bound = 0;
  };
  struct RunRisk {
    OptNumber declared;
    double gaussian_k = 0.0, readings_outside_bound_expected = 0.0, run_outside_bound_predicted_at_most = 0.0;
    bool run_outside_bound = false;
    Gate gate;
  };
  /// Not relied on: held is null and start_in_room, readings_within_bound are absent.
  struct Certificate {
    bool relied_on = false;
    std::optional<bool> held, start_in_room, readings_within_bound;
    std::string reason;
  };
  /// The run judged on the true state; "graph" and "safety" are what the agents measured.
  struct Truth {
    long steps_mu_below_d_r = 0;
    OptNumber min_mu;
    long initial_edges = 0, initial_edges_exited_lower = 0, initial_edges_exited_upper = 0, initial_edges_broken = 0,
         initial_edge_breaks = 0, steps_disconnected = 0;
    bool collision_free = false, connected = false;
    long readings = 0, readings_outside_bound = 0;
    double readings_outside_bound_predicted_at_most = 0.0;
    RunRisk run_risk;
    Certificate certificate;
  } truth;

  struct Comm {
    long messages_arrived_or_lost = 0, messages_delivered = 0;
  } comm;

  struct Liveness {
    long deadlocks_detected = 0, deadlocks_resolved = 0, escape_steps = 0, restore_steps = 0, paced_steps = 0,
         steer_changed = 0, spacing_steps = 0, detour_steps = 0, follow_steps = 0, boundary_hits = 0,
         yield_steps = 0, trail_steps = 0, routed_pulls = 0;
    std::optional<long> backtracks, backtrack_steps;  ///< leader_backtrack (written only when it is on)
  } liveness;

  double wall_seconds = 0.0, steps_per_second = 0.0;
  std::vector<std::string> warnings;
  /// The trace's hash (hex); "" without a trace, absent from a summary made before the trace was finished.
  std::optional<std::string> trace_hash;
};

/// The one writer of summary.json.
nlohmann::json to_json(const RunSummary& s);
/// The one reader: every key the type has must be there with its type (SummaryError names it otherwise).
/// `where` names the document in messages (a file name).
RunSummary summary_from_json(const nlohmann::json& j, const std::string& where = "summary.json");
/// Reads and parses a summary.json file (SummaryError on an unreadable or malformed file).
RunSummary read_summary_file(const std::string& path);

}  // namespace flockbox
