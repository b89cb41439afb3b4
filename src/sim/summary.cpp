#include "sim/summary.hpp"

#include "safety/safety_filter_registry.hpp"
#include "scenario/certificate_room.hpp"
#include "scenario/key_table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "field/reading_gate.hpp"
#include "safety/obstacle_guard.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

// Null for what never happened (1e300 sentinels, NaN times).
OptNumber finite_or_null(double x) { return std::isfinite(x) && std::abs(x) < 1e299 ? OptNumber(x) : std::nullopt; }

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// Filter off: how the followers' implicit speeds were solved and how well (null with a filter on).
std::optional<RunSummary::ImplicitSpeeds> implicit_speeds_summary(const Scenario& s, const RunStats& st) {
  if (s.safety.traits().filters) return std::nullopt;
  return RunSummary::ImplicitSpeeds{s.implicit_solver == ImplicitSolverChoice::kDirect ? "direct" : "jacobi",
                                    s.implicit_tol,
                                    st.max_fixed_point_residual,
                                    st.fixed_point_unconverged,
                                    st.implicit_leaderless_steps,
                                    st.implicit_singular_steps};
}

}  // namespace

namespace {

// Whether the robust certificate's assumptions held for this run (docs/outputs.md, truth.certificate): the
// start inside R5's room and every reading inside the declared bound E. Not relied on: no robust margins.
RunSummary::Certificate certificate_block(const Scenario& s, const TruthStats& tr) {
  const CertificateRoom room = certificate_room(s);
  if (!room.certified) return {false, std::nullopt, std::nullopt, std::nullopt, "no robust margins in this run"};
  const bool start_ok = s.certificate_start.empty();
  const bool readings_ok = tr.readings_outside_bound == 0;
  std::string reason;
  if (!start_ok) reason = "start outside R5's room: " + s.certificate_start;
  if (!readings_ok)
    reason += std::string(reason.empty() ? "" : "; ") + std::to_string(tr.readings_outside_bound) +
              " readings outside the bound E = " + format_number(room.E) + " (assumption R2)";
  return {true, start_ok && readings_ok, start_ok, readings_ok, reason};
}

// The run-level view of the Gaussian readings (docs/outputs.md, truth.run_risk): the k in use, the union bound
// on the run's probability of any estimate outside E (eq. T2; a gated reading fails only with its reference,
// GateStep::risk), the expected count, and what was measured.
RunSummary::RunRisk run_risk_block(const Scenario& s, const TruthStats& tr) {
  const double k = s.safety.flockbox.robust.gaussian_k;
  const bool gauss = s.sensing.noise_std > 0.0;
  const double expected = !gauss ? 0.0 : s.sensing.gate ? tr.gate_risk : static_cast<double>(tr.readings) * GaussianTail::beyond(k);
  RunSummary::RunRisk j;
  j.declared = s.sensing.run_risk ? OptNumber(*s.sensing.run_risk) : std::nullopt;
  j.gaussian_k = k;
  j.readings_outside_bound_expected = expected;
  j.run_outside_bound_predicted_at_most = std::min(1.0, expected);
  j.run_outside_bound = tr.readings_outside_bound > 0;
  j.gate = {s.sensing.gate, tr.gate_accepted, tr.gate_rejected, tr.gate_not_ready, tr.gated_outside_bound};
  return j;
}

}  // namespace

RunSummary make_summary(const Simulation& sim, const JudgedMission& mission, const std::vector<std::string>& warnings) {
  const Scenario& s = sim.scenario();
  const RunStats& st = sim.stats();
  const ContactStats c = sim.world().contacts();
  RunSummary j;
  j.scenario = s.name;
  j.seed = s.seed;
  j.steps = st.steps;
  j.t_final = static_cast<double>(st.steps) * s.dt;
  j.n = s.n;
  j.filter = s.safety.filter;
  j.leader = {st.leader_final_distance, s.source_tolerance,
              st.time_to_source >= 0 ? OptNumber(st.time_to_source) : std::nullopt, st.time_to_source >= 0};
  j.flocking = {st.final_flock_error, st.max_flock_error, st.no_neighbor_followers, st.fixed_point_unconverged,
                implicit_speeds_summary(s, st)};
  j.graph.min_mu = finite_or_null(st.min_mu);
  j.graph.steps_mu_below_d_r = st.steps_mu_below_dr;
  j.graph.edges_broken = st.edges_broken;
  j.graph.initial_edges_broken = st.initial_edges_broken;
  j.graph.initial_edge_breaks = st.initial_edge_breaks;
  j.graph.initial_edges = st.initial_edges;
  j.graph.band_exits = {st.band_exits_lower,           st.band_exits_upper,           st.initial_band_exits_lower,
                        st.initial_band_exits_upper,   st.initial_edges_exited_lower, st.initial_edges_exited_upper,
                        st.edges_lost_other};
  j.graph.edges_appeared = st.edges_appeared;
  j.graph.stayed_connected = st.stayed_connected;
  j.graph.steps_disconnected = st.steps_disconnected;
  j.contacts = {c.agent_agent_begins,
                c.agent_obstacle_begins,
                finite_or_null(c.first_agent_agent_time),
                finite_or_null(c.first_agent_obstacle_time),
                finite_or_null(st.min_gap),
                finite_or_null(st.min_obstacle_clearance)};
  const StepCapStats cap = sim.world().step_cap();
  j.step_cap.held_commands = cap.held_commands;
  j.step_cap.first_time = finite_or_null(cap.first_time);
  if (cap.held_commands) {
    j.step_cap.first_agent = cap.first_agent;
    j.step_cap.first_move = cap.first_move;
    j.step_cap.first_turn = cap.first_turn;
  }
  j.safety.min_h = finite_or_null(st.min_h);
  j.safety.steps_h_nonpositive = st.steps_h_nonpositive;
  j.safety.max_gamma = st.max_gamma;
  j.safety.box_violations = st.box_violations;
  j.safety.degenerate = {st.degenerate_speed, st.band_edge,      st.coincident,    st.nan_input,
                         st.dt_guard_scaled,  st.infeasible,     st.band_conflict, st.tentative_edge_steps};
  j.safety.qp_time_us = {percentile(st.qp_time_us, 0.5), percentile(st.qp_time_us, 0.9),
                         percentile(st.qp_time_us, 0.99), st.qp_time_us.size()};
  if (const ObstacleStageStats* o = sim.obstacle_stats())
    j.safety.obstacles = RunSummary::Obstacles{o->max_sensed, o->paper_rows, o->truncated, o->capped,
                                               o->infeasible, o->refiltered, o->violated, finite_or_null(o->min_slack)};
  j.mission = mission;
  j.all_still = {st.deadlock, st.deadlock ? OptNumber(st.deadlock_time) : std::nullopt};
  // The run judged on the true state (the mission's success is computed from it); "graph" and "safety"
  // above are what the agents measured. Equal when every sensing and radio model is off.
  const TruthStats& tr = sim.truth();
  j.truth.steps_mu_below_d_r = tr.steps_mu_below_d_r;
  j.truth.min_mu = finite_or_null(tr.min_mu);
  j.truth.initial_edges = tr.initial_edges;
  j.truth.initial_edges_exited_lower = tr.initial_edges_exited_lower;
  j.truth.initial_edges_exited_upper = tr.initial_edges_exited_upper;
  j.truth.initial_edges_broken = tr.initial_edges_broken;
  j.truth.initial_edge_breaks = tr.initial_edge_breaks;
  j.truth.steps_disconnected = tr.steps_disconnected;
  j.truth.collision_free = mission.collision_free;
  j.truth.connected = mission.connected;
  j.truth.readings = tr.readings;
  j.truth.readings_outside_bound = tr.readings_outside_bound;
  // Gaussian σ certified at kσ: a reading leaves the bound with probability at most exp(−k²/2)
  // (the norm of a 2-D Gaussian is Rayleigh; ε + β only widen the bound); 0 without σ.
  j.truth.readings_outside_bound_predicted_at_most =
      s.sensing.noise_std > 0.0 ? std::exp(-0.5 * s.safety.flockbox.robust.gaussian_k * s.safety.flockbox.robust.gaussian_k) : 0.0;
  j.truth.run_risk = run_risk_block(s, tr);
  j.truth.certificate = certificate_block(s, tr);
  j.comm = {sim.messages_offered(), sim.messages_delivered()};
  j.liveness = {st.deadlocks_detected, st.deadlocks_resolved, st.escape_steps,  st.restore_steps,
                st.paced_steps,        st.steer_changed,      st.spacing_steps, st.detour_steps,
                st.follow_steps,       st.boundary_hits,      st.yield_steps,   st.trail_steps,
                st.routed_pulls,       {},                    {}};
  if (s.safety.liveness.leader_backtrack) {
    j.liveness.backtracks = st.backtracks;
    j.liveness.backtrack_steps = st.backtrack_steps;
  }
  j.wall_seconds = st.wall_seconds;
  j.steps_per_second = st.wall_seconds > 0 ? static_cast<double>(st.steps) / st.wall_seconds : 0.0;
  j.warnings = warnings;
  return j;
}

namespace {

// Empty for a missing value, so it is never printed as a number.
std::string num(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v;
  return s.str();
}
std::string num(const OptNumber& v) { return v ? num(*v) : std::string(); }

std::string plural(long n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::vector<std::string> summary_problems(const RunSummary& v) {
  std::vector<std::string> problems;
  const long contacts = v.contacts.agent_agent, initial_broken = v.graph.initial_edges_broken;
  if (!v.leader.reached_source) problems.push_back("the leader did NOT reach the source");
  if (!v.mission.flocked) problems.push_back("the followers did NOT end as a flock");
  if (v.mission.deadlock) problems.push_back("DEADLOCK");
  if (contacts > 0) problems.push_back(plural(contacts, "agent-agent CONTACT", "agent-agent CONTACTS"));
  if (initial_broken > 0) problems.push_back(plural(initial_broken, "initial edge BROKE", "initial edges BROKE"));
  if (!v.graph.stayed_connected) problems.push_back("the graph DISCONNECTED");
  const long held = v.step_cap.held_commands;
  if (held > 0) problems.push_back(plural(held, "command HELD", "commands HELD") + " at Box2D's per-step cap");
  if (problems.empty() && !v.mission.success) problems.push_back("the mission FAILED (see the mission line)");
  return problems;
}

void write_result_and_leader(std::ostream& o, const RunSummary& v) {
  const std::vector<std::string> problems = summary_problems(v);
  o << "scenario " << v.scenario << "  seed " << v.seed << "  n " << v.n << "  filter " << v.filter << "\n";
  if (problems.empty()) {
    o << "  result           mission success: the leader reached the source, the followers flocked, no contact, no initial edge broke\n";
  } else {
    o << "  result           ";
    for (std::size_t k = 0; k < problems.size(); ++k) o << (k ? "; " : "") << problems[k];
    o << "\n";
  }
  o << "  steps            " << v.steps << " (t = " << num(v.t_final) << " s) in " << num(v.wall_seconds) << " s, "
    << std::lround(v.steps_per_second) << " steps/s\n";
  const std::string dist = num(v.leader.final_distance_to_source);
  if (v.leader.reached_source)
    o << "  leader           reached the source at t = " << num(v.leader.time_to_source) << " s; final distance " << dist
      << " m\n";
  else
    o << "  leader           did not reach the source: final distance " << dist << " m (tolerance "
      << num(v.leader.source_tolerance) << " m)\n";
  o << "  flocking error   final " << num(v.flocking.final_error) << ", max " << num(v.flocking.max_error) << "\n";
}

void write_graph_and_contacts(std::ostream& o, const RunSummary& v) {
  const long broken = v.graph.edges_broken, initial_broken = v.graph.initial_edges_broken;
  const long contacts = v.contacts.agent_agent, obstacle_contacts = v.contacts.agent_obstacle;
  const bool connected = v.graph.stayed_connected;
  const std::string min_mu = v.graph.min_mu ? ", min mu " + num(v.graph.min_mu) : ", no edges";
  if (broken == 0 && connected) {
    o << "  graph            no edge broke, stayed connected" << min_mu << "\n";
  } else {
    o << "  graph            WARNING: " << plural(broken, "edge broke", "edges broke") << " ("
      << initial_broken << " of them initial)";
    if (!connected) o << ", disconnected for " << plural(v.graph.steps_disconnected, "step", "steps");
    o << min_mu << "\n";
  }
  const std::string gap =
      v.contacts.min_surface_gap ? ", min surface gap " + num(v.contacts.min_surface_gap) + " m" : std::string();
  if (contacts == 0) {
    o << "  contacts         no two agents touched" << gap;
  } else {
    o << "  contacts         WARNING: " << plural(contacts, "agent-agent contact", "agent-agent contacts");
    if (v.contacts.first_agent_agent_time) o << ", the first at t = " << num(v.contacts.first_agent_agent_time) << " s";
  }
  if (obstacle_contacts > 0)
    o << "; WARNING: " << plural(obstacle_contacts, "agent-obstacle contact", "agent-obstacle contacts");
  o << "\n";
}

void write_mission_and_band(std::ostream& o, const RunSummary& v) {
  const JudgedMission& m = v.mission;
  const auto yes = [](bool b) { return b ? "yes" : "no"; };
  o << "  mission          " << (m.success ? "SUCCESS" : "FAILED") << " (reached " << yes(m.reached) << ", flocked "
    << yes(m.flocked) << ", collision-free " << yes(m.collision_free) << ", connected " << yes(m.connected) << ")";
  if (m.time_ratio >= 0) o << ", time ratio " << num(m.time_ratio);
  o << "\n";
  const RunSummary::BandExits& be = v.graph.band_exits;
  o << "  band exits       lower " << be.lower << ", upper " << be.upper << " (initial edges: lower "
    << be.initial_edges_exited_lower << ", upper " << be.initial_edges_exited_upper << " of " << v.graph.initial_edges
    << ")\n";
}

void write_step_cap_and_deadlock(std::ostream& o, const RunSummary& v) {
  const RunSummary::StepCap& cap = v.step_cap;
  if (cap.held_commands > 0)
    o << "  step cap         WARNING: " << plural(cap.held_commands, "agent-step", "agent-steps")
      << " moved less than commanded; the first: agent " << cap.first_agent.value_or(-1) << " at t = "
      << num(cap.first_time) << " s asked for " << num(cap.first_move) << " m and " << num(cap.first_turn)
      << " rad in one step (Box2D's cap: 2 m, 1.571 rad)\n";
  if (v.mission.deadlock) {
    o << "  deadlock         WARNING: the leader stalled away from the source (progress over the final window "
      << num(v.mission.leader_progress_end) << " m)";
    if (v.all_still.detected) o << "; from t = " << num(v.all_still.time) << " s every agent stayed nearly still";
    o << "\n";
  } else {
    o << "  deadlock         none\n";
  }
  if (v.mission.unreachable) o << "  reachability     the source is UNREACHABLE for one agent-sized disc\n";
  if (v.mission.blocked_by_band) o << "  band             BLOCKED: a taut edge of the leader holds the flock\n";
}

void write_safety_and_warnings(std::ostream& o, const RunSummary& v) {
  const bool known = is_safety_filter(v.filter);
  if (!known || safety_filter_traits(v.filter).filters) {
    const long hneg = v.safety.steps_h_nonpositive;
    o << "  safety           " << (hneg > 0 ? "WARNING: h <= 0 on " + plural(hneg, "step", "steps") : "h > 0 throughout");
    if (v.safety.min_h) o << ", min h " << num(v.safety.min_h);
    if (known && safety_filter_traits(v.filter).reports_gamma) o << ", max gamma " << num(v.safety.max_gamma);
    o << ", QP p50 " << num(v.safety.qp_time_us.p50) << " us\n";
  }
  for (const auto& w : v.warnings) o << "  warning: " << w << "\n";
}

}  // namespace

// The text summary says what happened in words; a missing value is never printed as a number.
std::string format_summary(const RunSummary& v) {
  std::ostringstream o;
  write_result_and_leader(o, v);
  write_graph_and_contacts(o, v);
  write_mission_and_band(o, v);
  write_step_cap_and_deadlock(o, v);
  write_safety_and_warnings(o, v);
  return o.str();
}

}  // namespace flockbox
