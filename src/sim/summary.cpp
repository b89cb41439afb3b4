#include "sim/summary.hpp"

#include "safety/safety_filter_registry.hpp"
#include "scenario/certificate_room.hpp"
#include "scenario/key_table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "field/reading_gate.hpp"
#include "safety/obstacle_guard.hpp"
#include "sim/mission.hpp"
#include "sim/mission_diagnosis.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

nlohmann::json finite_or_null(double x) { return std::isfinite(x) && std::abs(x) < 1e299 ? nlohmann::json(x) : nlohmann::json(); }

double percentile(std::vector<float> v, double q) {
  if (v.empty()) return 0.0;
  const size_t k = static_cast<size_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// Filter off: how the followers' implicit speeds were solved and how well (null with a filter on).
nlohmann::json implicit_speeds_summary(const Scenario& s, const RunStats& st) {
  if (s.safety.traits().filters) return nlohmann::json();
  return {{"solver", s.implicit_solver == ImplicitSolverChoice::kDirect ? "direct" : "jacobi"},
          {"tolerance", s.implicit_tol},
          {"max_residual", st.max_fixed_point_residual},
          {"steps_above_tolerance", st.fixed_point_unconverged},
          {"steps_leaderless_component", st.implicit_leaderless_steps},
          {"steps_singular", st.implicit_singular_steps}};
}

}  // namespace

namespace {

// Whether the robust certificate's assumptions held for this run (docs/outputs.md, truth.certificate): the
// start inside R5's room and every reading inside the declared bound E. Not relied on: no robust margins.
nlohmann::json certificate_block(const Scenario& s, const TruthStats& tr) {
  const CertificateRoom room = certificate_room(s);
  if (!room.certified) return {{"relied_on", false}, {"held", nullptr}, {"reason", "no robust margins in this run"}};
  const bool start_ok = s.certificate_start.empty();
  const bool readings_ok = tr.readings_outside_bound == 0;
  std::string reason;
  if (!start_ok) reason = "start outside R5's room: " + s.certificate_start;
  if (!readings_ok)
    reason += std::string(reason.empty() ? "" : "; ") + std::to_string(tr.readings_outside_bound) +
              " readings outside the bound E = " + format_number(room.E) + " (assumption R2)";
  return {{"relied_on", true}, {"held", start_ok && readings_ok}, {"start_in_room", start_ok},
          {"readings_within_bound", readings_ok}, {"reason", reason}};
}

// The run-level view of the Gaussian readings (docs/outputs.md, truth.run_risk): the k in use, the union bound
// on the run's probability of any estimate outside E (eq. T2; a gated reading fails only with its reference,
// GateStep::risk), the expected count, and what was measured.
nlohmann::json run_risk_block(const Scenario& s, const TruthStats& tr) {
  const double k = s.safety.flockbox.robust.gaussian_k;
  const bool gauss = s.sensing.noise_std > 0.0;
  const double expected = !gauss ? 0.0 : s.sensing.gate ? tr.gate_risk : static_cast<double>(tr.readings) * GaussianTail::beyond(k);
  nlohmann::json j = {{"declared", s.sensing.run_risk ? nlohmann::json(*s.sensing.run_risk) : nlohmann::json()},
                      {"gaussian_k", k},
                      {"readings_outside_bound_expected", expected},
                      {"run_outside_bound_predicted_at_most", std::min(1.0, expected)},
                      {"run_outside_bound", tr.readings_outside_bound > 0}};
  j["gate"] = {{"enabled", s.sensing.gate}, {"accepted", tr.gate_accepted}, {"rejected", tr.gate_rejected},
               {"not_ready", tr.gate_not_ready}, {"gated_outside_bound", tr.gated_outside_bound}};
  return j;
}

}  // namespace

nlohmann::json make_summary(const Simulation& sim, const std::vector<std::string>& warnings) {
  const Scenario& s = sim.scenario();
  const RunStats& st = sim.stats();
  const ContactStats c = sim.world().contacts();
  nlohmann::json j;
  j["scenario"] = s.name;
  j["seed"] = s.seed;
  j["steps"] = st.steps;
  j["t_final"] = static_cast<double>(st.steps) * s.dt;
  j["n"] = s.n;
  j["filter"] = s.safety.filter;
  j["leader"] = {{"final_distance_to_source", st.leader_final_distance},
                 {"source_tolerance", s.source_tolerance},
                 {"time_to_source", st.time_to_source >= 0 ? nlohmann::json(st.time_to_source) : nlohmann::json()},
                 {"reached_source", st.time_to_source >= 0}};
  j["flocking"] = {{"final_error", st.final_flock_error},
                   {"max_error", st.max_flock_error},
                   {"followers_without_neighbors_steps", st.no_neighbor_followers},
                   {"fixed_point_unconverged_steps", st.fixed_point_unconverged},
                   {"implicit_speeds", implicit_speeds_summary(s, st)}};
  j["graph"] = {{"min_mu", finite_or_null(st.min_mu)},
                {"steps_mu_below_d_r", st.steps_mu_below_dr},
                {"edges_broken", st.edges_broken},
                {"initial_edges_broken", st.initial_edges_broken},
                {"initial_edge_breaks", st.initial_edge_breaks},
                {"initial_edges", st.initial_edges},
                {"band_exits", {{"lower", st.band_exits_lower},
                                {"upper", st.band_exits_upper},
                                {"initial_lower", st.initial_band_exits_lower},
                                {"initial_upper", st.initial_band_exits_upper},
                                {"initial_edges_exited_lower", st.initial_edges_exited_lower},
                                {"initial_edges_exited_upper", st.initial_edges_exited_upper},
                                {"lost_line_of_sight", st.edges_lost_other}}},
                {"edges_appeared", st.edges_appeared},
                {"stayed_connected", st.stayed_connected},
                {"steps_disconnected", st.steps_disconnected}};
  j["contacts"] = {{"agent_agent", c.agent_agent_begins},
                   {"agent_obstacle", c.agent_obstacle_begins},
                   {"first_agent_agent_time", finite_or_null(c.first_agent_agent_time)},
                   {"first_agent_obstacle_time", finite_or_null(c.first_agent_obstacle_time)},
                   {"min_surface_gap", finite_or_null(st.min_gap)},
                   {"min_obstacle_clearance", finite_or_null(st.min_obstacle_clearance)}};
  const StepCapStats cap = sim.world().step_cap();
  j["step_cap"] = {{"held_commands", cap.held_commands},
                   {"first_time", finite_or_null(cap.first_time)},
                   {"first_agent", cap.held_commands ? nlohmann::json(cap.first_agent) : nlohmann::json()},
                   {"first_move", cap.held_commands ? nlohmann::json(cap.first_move) : nlohmann::json()},
                   {"first_turn", cap.held_commands ? nlohmann::json(cap.first_turn) : nlohmann::json()}};
  j["safety"] = {{"min_h", finite_or_null(st.min_h)},
                 {"steps_h_nonpositive", st.steps_h_nonpositive},
                 {"max_gamma", st.max_gamma},
                 {"box_violations", st.box_violations},
                 {"degenerate", {{"low_speed", st.degenerate_speed},
                                 {"band_edge", st.band_edge},
                                 {"coincident", st.coincident},
                                 {"nan_input", st.nan_input},
                                 {"dt_guard_scaled", st.dt_guard_scaled},
                                 {"infeasible", st.infeasible},
                                 {"band_conflict", st.band_conflict},
                                 {"tentative_edge_steps", st.tentative_edge_steps}}},
                 {"qp_time_us", {{"p50", percentile(st.qp_time_us, 0.5)},
                                 {"p90", percentile(st.qp_time_us, 0.9)},
                                 {"p99", percentile(st.qp_time_us, 0.99)},
                                 {"samples", st.qp_time_us.size()}}}};
  if (const ObstacleStageStats* o = sim.obstacle_stats())
    j["safety"]["obstacles"] = {{"sensed_max", o->max_sensed},
                                {"paper_rows", o->paper_rows},
                                {"truncated_steps", o->truncated},
                                {"capped_steps", o->capped},
                                {"infeasible_steps", o->infeasible},
                                {"refiltered_steps", o->refiltered},
                                {"margin_violated_steps", o->violated},
                                {"min_slack", finite_or_null(o->min_slack)}};
  const MissionResult mission = evaluate_mission(sim, leader_alone_time_to_source(s));
  j["mission"] = mission_json(mission);
  add_mission_diagnosis(j["mission"], diagnose_mission(sim, mission));
  // Every agent nearly still for deadlock_time (a diagnostic; the deadlock is mission.deadlock).
  j["all_still"] = {{"detected", st.deadlock}, {"time", st.deadlock ? nlohmann::json(st.deadlock_time) : nlohmann::json()}};
  // The run judged on the true state (the mission's success is computed from it); "graph" and "safety"
  // above are what the agents measured. Equal when every sensing and radio model is off.
  const TruthStats& tr = sim.truth();
  j["truth"] = {{"steps_mu_below_d_r", tr.steps_mu_below_d_r},
                {"min_mu", finite_or_null(tr.min_mu)},
                {"initial_edges", tr.initial_edges},
                {"initial_edges_exited_lower", tr.initial_edges_exited_lower},
                {"initial_edges_exited_upper", tr.initial_edges_exited_upper},
                {"initial_edges_broken", tr.initial_edges_broken},
                {"initial_edge_breaks", tr.initial_edge_breaks},
                {"steps_disconnected", tr.steps_disconnected},
                {"collision_free", mission.collision_free},
                {"connected", mission.connected},
                {"readings", tr.readings},
                {"readings_outside_bound", tr.readings_outside_bound},
                // Gaussian σ certified at kσ: a reading leaves the bound with probability at most exp(−k²/2)
                // (the norm of a 2-D Gaussian is Rayleigh; ε + β only widen the bound); 0 without σ.
                {"readings_outside_bound_predicted_at_most",
                 s.sensing.noise_std > 0.0 ? std::exp(-0.5 * s.safety.flockbox.robust.gaussian_k * s.safety.flockbox.robust.gaussian_k) : 0.0}};
  j["truth"]["run_risk"] = run_risk_block(s, tr);
  j["truth"]["certificate"] = certificate_block(s, tr);
  j["comm"] = {{"messages_arrived_or_lost", sim.messages_offered()}, {"messages_delivered", sim.messages_delivered()}};
  j["liveness"] = {{"deadlocks_detected", st.deadlocks_detected}, {"deadlocks_resolved", st.deadlocks_resolved},
                   {"escape_steps", st.escape_steps},             {"restore_steps", st.restore_steps},
                   {"paced_steps", st.paced_steps},               {"steer_changed", st.steer_changed},
                   {"spacing_steps", st.spacing_steps},           {"detour_steps", st.detour_steps},
                   {"follow_steps", st.follow_steps},             {"boundary_hits", st.boundary_hits},
                   {"yield_steps", st.yield_steps}, {"trail_steps", st.trail_steps},
                   {"routed_pulls", st.routed_pulls}};
  j["wall_seconds"] = st.wall_seconds;
  j["steps_per_second"] = st.wall_seconds > 0 ? static_cast<double>(st.steps) / st.wall_seconds : 0.0;
  j["warnings"] = warnings;
  return j;
}

namespace {

using nlohmann::json;

// Null-safe reads of a summary document by JSON pointer.
struct SummaryView {
  const json& j;
  const json& at(const char* ptr) const {
    static const json null;
    const json::json_pointer p(ptr);
    return j.contains(p) ? j.at(p) : null;
  }
  long count(const char* ptr) const { return at(ptr).is_number() ? at(ptr).get<long>() : 0L; }
  bool flag(const char* ptr) const { return at(ptr).is_boolean() && at(ptr).get<bool>(); }
  bool connected() const { return !at("/graph/stayed_connected").is_boolean() || at("/graph/stayed_connected").get<bool>(); }
};

// Empty for a missing value, so it is never printed as a number.
std::string num(const json& v) {
  std::ostringstream s;
  s.precision(4);
  if (v.is_number()) s << v.get<double>();
  return s.str();
}

std::string plural(long n, const std::string& one, const std::string& many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::vector<std::string> summary_problems(const SummaryView& v) {
  std::vector<std::string> problems;
  const long contacts = v.count("/contacts/agent_agent"), initial_broken = v.count("/graph/initial_edges_broken");
  if (!v.flag("/leader/reached_source")) problems.push_back("the leader did NOT reach the source");
  if (v.at("/mission/flocked").is_boolean() && !v.at("/mission/flocked").get<bool>())
    problems.push_back("the followers did NOT end as a flock");
  if (v.flag("/mission/deadlock")) problems.push_back("DEADLOCK");
  if (contacts > 0) problems.push_back(plural(contacts, "agent-agent CONTACT", "agent-agent CONTACTS"));
  if (initial_broken > 0) problems.push_back(plural(initial_broken, "initial edge BROKE", "initial edges BROKE"));
  if (!v.connected()) problems.push_back("the graph DISCONNECTED");
  const long held = v.count("/step_cap/held_commands");
  if (held > 0) problems.push_back(plural(held, "command HELD", "commands HELD") + " at Box2D's per-step cap");
  if (problems.empty() && v.at("/mission/success").is_boolean() && !v.at("/mission/success").get<bool>())
    problems.push_back("the mission FAILED (see the mission line)");
  return problems;
}

void write_result_and_leader(std::ostream& o, const SummaryView& v) {
  const std::vector<std::string> problems = summary_problems(v);
  o << "scenario " << v.at("/scenario").get<std::string>() << "  seed " << v.at("/seed") << "  n " << v.at("/n")
    << "  filter " << v.at("/filter").get<std::string>() << "\n";
  if (problems.empty()) {
    o << "  result           mission success: the leader reached the source, the followers flocked, no contact, no initial edge broke\n";
  } else {
    o << "  result           ";
    for (std::size_t k = 0; k < problems.size(); ++k) o << (k ? "; " : "") << problems[k];
    o << "\n";
  }
  o << "  steps            " << v.at("/steps") << " (t = " << num(v.at("/t_final")) << " s) in " << num(v.at("/wall_seconds"))
    << " s, " << (v.at("/steps_per_second").is_number() ? std::to_string(std::lround(v.at("/steps_per_second").get<double>())) : "?")
    << " steps/s\n";
  const std::string dist = num(v.at("/leader/final_distance_to_source"));
  if (v.flag("/leader/reached_source"))
    o << "  leader           reached the source at t = " << num(v.at("/leader/time_to_source"))
      << " s; final distance " << dist << " m\n";
  else
    o << "  leader           did not reach the source: final distance " << (dist.empty() ? "unknown" : dist + " m")
      << " (tolerance " << num(v.at("/leader/source_tolerance")) << " m)\n";
  o << "  flocking error   final " << num(v.at("/flocking/final_error")) << ", max " << num(v.at("/flocking/max_error"))
    << "\n";
}

void write_graph_and_contacts(std::ostream& o, const SummaryView& v) {
  const long broken = v.count("/graph/edges_broken"), initial_broken = v.count("/graph/initial_edges_broken");
  const long contacts = v.count("/contacts/agent_agent"), obstacle_contacts = v.count("/contacts/agent_obstacle");
  const bool connected = v.connected();
  const std::string min_mu = v.at("/graph/min_mu").is_number() ? ", min mu " + num(v.at("/graph/min_mu")) : ", no edges";
  if (broken == 0 && connected) {
    o << "  graph            no edge broke, stayed connected" << min_mu << "\n";
  } else {
    o << "  graph            WARNING: " << plural(broken, "edge broke", "edges broke") << " ("
      << initial_broken << " of them initial)";
    if (!connected) o << ", disconnected for " << plural(v.count("/graph/steps_disconnected"), "step", "steps");
    o << min_mu << "\n";
  }
  const std::string gap = v.at("/contacts/min_surface_gap").is_number()
                              ? ", min surface gap " + num(v.at("/contacts/min_surface_gap")) + " m"
                              : std::string();
  if (contacts == 0) {
    o << "  contacts         no two agents touched" << gap;
  } else {
    o << "  contacts         WARNING: " << plural(contacts, "agent-agent contact", "agent-agent contacts");
    if (v.at("/contacts/first_agent_agent_time").is_number())
      o << ", the first at t = " << num(v.at("/contacts/first_agent_agent_time")) << " s";
  }
  if (obstacle_contacts > 0)
    o << "; WARNING: " << plural(obstacle_contacts, "agent-obstacle contact", "agent-obstacle contacts");
  o << "\n";
}

void write_mission_and_band(std::ostream& o, const SummaryView& v) {
  if (const json& m = v.at("/mission"); m.is_object()) {
    const auto yes = [&](const char* k) { return m.contains(k) && m[k].is_boolean() && m[k].get<bool>(); };
    o << "  mission          " << (yes("success") ? "SUCCESS" : "FAILED") << " (reached " << (yes("reached") ? "yes" : "no")
      << ", flocked " << (yes("flocked") ? "yes" : "no") << ", collision-free " << (yes("collision_free") ? "yes" : "no")
      << ", connected " << (yes("connected") ? "yes" : "no") << ")";
    if (m.contains("time_ratio") && m["time_ratio"].is_number()) o << ", time ratio " << num(m["time_ratio"]);
    o << "\n";
  }
  if (const json& be = v.at("/graph/band_exits"); be.is_object()) {
    o << "  band exits       lower " << be.value("lower", 0L) << ", upper " << be.value("upper", 0L)
      << " (initial edges: lower " << be.value("initial_edges_exited_lower", 0L) << ", upper "
      << be.value("initial_edges_exited_upper", 0L) << " of " << v.count("/graph/initial_edges") << ")\n";
  }
}

void write_step_cap_and_deadlock(std::ostream& o, const SummaryView& v) {
  const long held = v.count("/step_cap/held_commands");
  if (held > 0)
    o << "  step cap         WARNING: " << plural(held, "agent-step", "agent-steps")
      << " moved less than commanded; the first: agent " << v.at("/step_cap/first_agent") << " at t = "
      << num(v.at("/step_cap/first_time")) << " s asked for " << num(v.at("/step_cap/first_move")) << " m and "
      << num(v.at("/step_cap/first_turn")) << " rad in one step (Box2D's cap: 2 m, 1.571 rad)\n";
  if (v.flag("/mission/deadlock")) {
    o << "  deadlock         WARNING: the leader stalled away from the source (progress over the final window "
      << num(v.at("/mission/leader_progress_final_window")) << " m)";
    if (v.flag("/all_still/detected")) o << "; from t = " << num(v.at("/all_still/time")) << " s every agent stayed nearly still";
    o << "\n";
  } else {
    o << "  deadlock         none\n";
  }
  if (v.flag("/mission/unreachable")) o << "  reachability     the source is UNREACHABLE for one agent-sized disc\n";
  if (v.flag("/mission/blocked_by_band")) o << "  band             BLOCKED: a taut edge of the leader holds the flock\n";
}

void write_safety_and_warnings(std::ostream& o, const SummaryView& v) {
  const std::string filter = v.at("/filter").is_string() ? v.at("/filter").get<std::string>() : "";
  const bool known = is_safety_filter(filter);
  if (!known || safety_filter_traits(filter).filters) {
    const long hneg = v.count("/safety/steps_h_nonpositive");
    o << "  safety           " << (hneg > 0 ? "WARNING: h <= 0 on " + plural(hneg, "step", "steps") : "h > 0 throughout");
    if (v.at("/safety/min_h").is_number()) o << ", min h " << num(v.at("/safety/min_h"));
    if (known && safety_filter_traits(filter).reports_gamma) o << ", max gamma " << num(v.at("/safety/max_gamma"));
    o << ", QP p50 " << num(v.at("/safety/qp_time_us/p50")) << " us\n";
  }
  for (const auto& w : v.at("/warnings").is_array() ? v.at("/warnings") : json::array())
    o << "  warning: " << w.get<std::string>() << "\n";
}

}  // namespace

// The text summary says what happened in words; a missing value is never printed as a number.
std::string format_summary(const nlohmann::json& j) {
  const SummaryView v{j};
  std::ostringstream o;
  write_result_and_leader(o, v);
  write_graph_and_contacts(o, v);
  write_mission_and_band(o, v);
  write_step_cap_and_deadlock(o, v);
  write_safety_and_warnings(o, v);
  return o.str();
}

}  // namespace flockbox
