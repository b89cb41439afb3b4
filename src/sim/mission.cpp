#include "sim/mission.hpp"

#include <algorithm>
#include <cmath>

#include "field/signal_field.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace flockbox {

MissionDef DefaultMissionDef() { return MissionDef{0.25, 1.0}; }

MissionResult evaluate_mission(const Simulation& sim, double leader_alone_time, const MissionDef& def) {
  const Scenario& s = sim.scenario();
  const RunStats& st = sim.stats();
  const SimData& d = sim.data();
  MissionResult m;
  m.time_to_source = st.time_to_source;
  m.leader_alone_time = leader_alone_time;
  const bool at_end = st.leader_final_distance <= s.source_tolerance;
  m.reached = st.time_to_source >= 0 && at_end;
  if (m.reached && leader_alone_time > 0) m.time_ratio = st.time_to_source / leader_alone_time;

  double fe = 0.0;
  m.gather_radius = def.gather_factor * (1.0 + std::sqrt(static_cast<double>(s.n))) * s.d_star;
  // Judged on the truth: the noise-free ∇J at the true positions (the measured one when readings are exact).
  const SignalField& field = sim.field();
  const Vec2 g_leader = field.gradient(d.agents[static_cast<std::size_t>(s.leader)].p);
  for (int i = 0; i < s.n; ++i) {
    if (i == s.leader) continue;
    const AgentData& a = d.agents[static_cast<std::size_t>(i)];
    const bool alone = a.no_neighbors || a.n_neighbors == 0;
    fe = std::max(fe, a.flock_err);
    const double spread = (field.gradient(a.p) - g_leader).norm();
    m.final_spread = std::max(m.final_spread, spread);
    if (alone || !(a.flock_err <= def.flock_tolerance * s.d_star)) ++m.followers_law_not_flocked;
    if (alone || !(spread <= m.gather_radius)) ++m.followers_not_flocked;
  }
  m.final_flock_error = fe;
  m.flocked = d.connected && m.followers_not_flocked == 0;
  m.law_flocked = d.connected && m.followers_law_not_flocked == 0;

  const TruthStats& tr = sim.truth();
  m.collision_free = sim.world().contacts().agent_agent_begins == 0 && tr.steps_mu_below_d_r == 0;
  m.connected = tr.initial_edges_exited_lower == 0 && tr.initial_edges_broken == 0 && tr.stayed_connected;
  m.success = m.reached && m.flocked && m.collision_free && m.connected;

  const double start = st.leader_distance_window_start >= 0 ? st.leader_distance_window_start : st.leader_final_distance;
  m.leader_progress_end = start - st.leader_final_distance;
  const double still = s.deadlock_speed * std::min(s.deadlock_time, static_cast<double>(st.steps) * s.dt);
  m.deadlock = !at_end && m.leader_progress_end < still;
  return m;
}

}  // namespace flockbox
