#include "sim/summary.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "safety/obstacle_guard.hpp"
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
                   {"fixed_point_unconverged_steps", st.fixed_point_unconverged}};
  j["graph"] = {{"min_mu", finite_or_null(st.min_mu)},
                {"steps_mu_below_d_r", st.steps_mu_below_dr},
                {"edges_broken", st.edges_broken},
                {"initial_edges_broken", st.initial_edges_broken},
                {"edges_appeared", st.edges_appeared},
                {"stayed_connected", st.stayed_connected},
                {"steps_disconnected", st.steps_disconnected}};
  j["contacts"] = {{"agent_agent", c.agent_agent_begins},
                   {"agent_obstacle", c.agent_obstacle_begins},
                   {"first_agent_agent_time", finite_or_null(c.first_agent_agent_time)},
                   {"first_agent_obstacle_time", finite_or_null(c.first_agent_obstacle_time)},
                   {"min_surface_gap", finite_or_null(st.min_gap)},
                   {"min_obstacle_clearance", finite_or_null(st.min_obstacle_clearance)}};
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
  j["deadlock"] = {{"detected", st.deadlock}, {"time", st.deadlock ? nlohmann::json(st.deadlock_time) : nlohmann::json()}};
  j["wall_seconds"] = st.wall_seconds;
  j["steps_per_second"] = st.wall_seconds > 0 ? static_cast<double>(st.steps) / st.wall_seconds : 0.0;
  j["warnings"] = warnings;
  return j;
}

std::string format_summary(const nlohmann::json& j) {
  std::ostringstream o;
  auto num = [](const nlohmann::json& v) {
    if (v.is_null()) return std::string("-");
    std::ostringstream s;
    s.precision(4);
    s << v.get<double>();
    return s.str();
  };
  o << "scenario " << j["scenario"].get<std::string>() << "  seed " << j["seed"] << "  n " << j["n"] << "  filter "
    << j["filter"].get<std::string>() << "\n";
  o << "  steps            " << j["steps"] << " (t = " << num(j["t_final"]) << " s) in " << num(j["wall_seconds"])
    << " s, " << num(j["steps_per_second"]) << " steps/s\n";
  o << "  leader           distance to source " << num(j["leader"]["final_distance_to_source"]) << " m, reached at t = "
    << num(j["leader"]["time_to_source"]) << " s\n";
  o << "  flocking error   final " << num(j["flocking"]["final_error"]) << ", max " << num(j["flocking"]["max_error"])
    << "\n";
  o << "  graph            min mu " << num(j["graph"]["min_mu"]) << ", edges broken " << j["graph"]["edges_broken"]
    << " (initial " << j["graph"]["initial_edges_broken"] << "), stayed connected "
    << (j["graph"]["stayed_connected"].get<bool>() ? "yes" : "NO") << "\n";
  o << "  contacts         agent-agent " << j["contacts"]["agent_agent"] << ", agent-obstacle "
    << j["contacts"]["agent_obstacle"] << ", min surface gap " << num(j["contacts"]["min_surface_gap"]) << " m\n";
  if (j["filter"] != "off")
    o << "  safety           min h " << num(j["safety"]["min_h"]) << ", steps with h <= 0 "
      << j["safety"]["steps_h_nonpositive"] << ", max gamma " << num(j["safety"]["max_gamma"]) << ", QP p50 "
      << num(j["safety"]["qp_time_us"]["p50"]) << " us\n";
  for (const auto& w : j["warnings"]) o << "  warning: " << w.get<std::string>() << "\n";
  return o.str();
}

}  // namespace flockbox
