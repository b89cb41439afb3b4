#pragma once
// Tests read summaries as documents: the summary.json a run writes (to_json of RunSummary).
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "scenario/reachability.hpp"
#include "sim/mission_diagnosis.hpp"
#include "sim/reference_run.hpp"
#include "sim/simulation.hpp"
#include "sim/summary.hpp"

namespace flockbox {

// The stages run_scenario() runs after the main simulation: reference, judge, summary.
inline nlohmann::json judged_summary(const Simulation& sim, const std::vector<std::string>& warnings) {
  const Scenario& s = sim.scenario();
  return to_json(make_summary(sim, judge_mission(sim, leader_alone_time_to_source(s), source_reachability(s)), warnings));
}

inline std::string format_summary(const nlohmann::json& j) { return format_summary(summary_from_json(j)); }

}  // namespace flockbox
