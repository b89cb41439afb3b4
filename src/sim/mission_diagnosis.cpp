#include "sim/mission_diagnosis.hpp"

#include "sim/simulation.hpp"

namespace flockbox {

MissionDiagnosis diagnose_mission(const Simulation& sim, const MissionResult& m, const Reachability& r) {
  const Scenario& s = sim.scenario();
  MissionDiagnosis d;
  d.reachability_decided = r.decided;
  d.unreachable = r.decided && !r.reachable;
  if (m.deadlock && !m.reached && m.leader_alone_time > 0 && !d.unreachable) {
    const double taut = s.r - kTautFraction * (s.r - s.safety.d_r);
    for (const EdgeData& e : sim.data().directed)
      if (e.i == s.leader && e.mu >= taut) d.blocked_by_band = true;
  }
  return d;
}

JudgedMission judge_mission(const Simulation& sim, double leader_alone_time, const Reachability& reach) {
  JudgedMission j;
  static_cast<MissionResult&>(j) = evaluate_mission(sim, leader_alone_time);
  static_cast<MissionDiagnosis&>(j) = diagnose_mission(sim, j, reach);
  return j;
}

}  // namespace flockbox
