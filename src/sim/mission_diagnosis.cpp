#include "sim/mission_diagnosis.hpp"

#include "scenario/reachability.hpp"
#include "sim/simulation.hpp"

namespace flockbox {

MissionDiagnosis diagnose_mission(const Simulation& sim, const MissionResult& m) {
  const Scenario& s = sim.scenario();
  MissionDiagnosis d;
  const Vec2 start = s.initial.at(static_cast<std::size_t>(s.leader)).p;
  const Reachability r = disc_reachable(s.obstacles, s.arena, s.radius, start, s.field.center, s.source_tolerance);
  d.reachability_decided = r.decided;
  d.unreachable = r.decided && !r.reachable;
  if (m.deadlock && !m.reached && m.leader_alone_time > 0 && !d.unreachable) {
    const double taut = s.r - kTautFraction * (s.r - s.safety.d_r);
    for (const EdgeData& e : sim.data().directed)
      if (e.i == s.leader && e.mu >= taut) d.blocked_by_band = true;
  }
  return d;
}

void add_mission_diagnosis(nlohmann::json& mission, const MissionDiagnosis& d) {
  mission["unreachable"] = d.unreachable;
  mission["reachability_decided"] = d.reachability_decided;
  mission["blocked_by_band"] = d.blocked_by_band;
}

}  // namespace flockbox
