#pragma once
// What a sweep or `flockbox eval` keeps of a run for scoring (results.csv, the scorecard, the robustness
// figure): summary.json's mission and the violation counters judged on the true state, as a type with one
// to-JSON and one from-JSON (the "mission" object of a sweep record), so that a renamed key fails on reading.
#include <string>

#include <nlohmann/json.hpp>

#include "sim/run_summary.hpp"

namespace flockbox {

struct MissionRecord {
  JudgedMission judged;                  ///< summary.json "mission"
  long agent_agent_contacts = 0;         ///< contacts.agent_agent
  long agent_obstacle_contacts = 0;      ///< contacts.agent_obstacle
  // The true state (summary "truth").
  long steps_mu_below_d_r = 0;
  long steps_disconnected = 0;
  long initial_edges = 0;
  /// graph.band_exits with its initial_edges_exited_{lower,upper} from the truth.
  RunSummary::BandExits band_exits;
  /// What the agents measured (summary "graph"), beside the truth.
  struct Measured {
    long steps_mu_below_d_r = 0, initial_edges_exited_lower = 0, initial_edges_exited_upper = 0;
  } measured;
  long infeasible = 0;                   ///< safety.degenerate.infeasible
};

MissionRecord mission_record_of(const RunSummary& s);
nlohmann::json to_json(const MissionRecord& m);
/// Throws SummaryError naming the key ("<where>: key 'mission.band_exits.lower' is missing", ...).
MissionRecord mission_record_from_json(const nlohmann::json& j, const std::string& where);

}  // namespace flockbox
