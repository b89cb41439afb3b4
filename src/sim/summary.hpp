#pragma once
#include <string>
#include <vector>

#include "sim/run_summary.hpp"

namespace flockbox {
class Simulation;
/// summary.json of a finished run (keys documented in docs/outputs.md) from the main simulation and the
/// judged mission (judge_mission: the reference run and reachability are stages of their own).
RunSummary make_summary(const Simulation& sim, const JudgedMission& mission, const std::vector<std::string>& warnings);
/// The one-screen text summary printed at the end of `flockbox run`.
std::string format_summary(const RunSummary& summary);
}  // namespace flockbox
