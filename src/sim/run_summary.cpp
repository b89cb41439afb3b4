#include "sim/run_summary.hpp"

#include "sim/summary_io.hpp"

#include <fstream>
#include <sstream>

namespace flockbox {
namespace {

using nlohmann::json;
using summary_io::Reader;
using summary_io::shown;
using summary_io::Writer;

// Every key of summary.json, once. `S` is RunSummary or const RunSummary.
template <class IO, class S>
void fields(IO& io, S& s) {
  io.field("schema_version", s.schema_version);
  io.field("scenario", s.scenario);
  io.field("seed", s.seed);
  io.field("steps", s.steps);
  io.field("t_final", s.t_final);
  io.field("n", s.n);
  io.field("filter", s.filter);
  io.object("leader", [&](auto& o) {
    o.field("final_distance_to_source", s.leader.final_distance_to_source);
    o.field("source_tolerance", s.leader.source_tolerance);
    o.field("time_to_source", s.leader.time_to_source);
    o.field("reached_source", s.leader.reached_source);
  });
  io.object("flocking", [&](auto& o) {
    o.field("final_error", s.flocking.final_error);
    o.field("max_error", s.flocking.max_error);
    o.field("followers_without_neighbors_steps", s.flocking.followers_without_neighbors_steps);
    o.field("fixed_point_unconverged_steps", s.flocking.fixed_point_unconverged_steps);
    o.nullable_object("implicit_speeds", s.flocking.implicit_speeds, [](auto& p, auto& v) {
      p.field("solver", v.solver);
      p.field("tolerance", v.tolerance);
      p.field("max_residual", v.max_residual);
      p.field("steps_above_tolerance", v.steps_above_tolerance);
      p.field("steps_leaderless_component", v.steps_leaderless_component);
      p.field("steps_singular", v.steps_singular);
    });
  });
  io.object("graph", [&](auto& o) {
    auto& g = s.graph;
    o.field("min_mu", g.min_mu);
    o.field("steps_mu_below_d_r", g.steps_mu_below_d_r);
    o.field("edges_broken", g.edges_broken);
    o.field("initial_edges_broken", g.initial_edges_broken);
    o.field("initial_edge_breaks", g.initial_edge_breaks);
    o.field("initial_edges", g.initial_edges);
    o.object("band_exits", [&](auto& b) { band_exits_fields(b, g.band_exits); });
    o.field("edges_appeared", g.edges_appeared);
    o.field("stayed_connected", g.stayed_connected);
    o.field("steps_disconnected", g.steps_disconnected);
  });
  io.object("contacts", [&](auto& o) {
    o.field("agent_agent", s.contacts.agent_agent);
    o.field("agent_obstacle", s.contacts.agent_obstacle);
    o.field("first_agent_agent_time", s.contacts.first_agent_agent_time);
    o.field("first_agent_obstacle_time", s.contacts.first_agent_obstacle_time);
    o.field("min_surface_gap", s.contacts.min_surface_gap);
    o.field("min_obstacle_clearance", s.contacts.min_obstacle_clearance);
  });
  io.object("step_cap", [&](auto& o) {
    o.field("held_commands", s.step_cap.held_commands);
    o.field("first_time", s.step_cap.first_time);
    o.field("first_agent", s.step_cap.first_agent);
    o.field("first_move", s.step_cap.first_move);
    o.field("first_turn", s.step_cap.first_turn);
  });
  io.object("safety", [&](auto& o) {
    auto& f = s.safety;
    o.field("min_h", f.min_h);
    o.field("steps_h_nonpositive", f.steps_h_nonpositive);
    o.field("max_gamma", f.max_gamma);
    o.field("box_violations", f.box_violations);
    o.object("degenerate", [&](auto& d) {
      d.field("low_speed", f.degenerate.low_speed);
      d.field("band_edge", f.degenerate.band_edge);
      d.field("coincident", f.degenerate.coincident);
      d.field("nan_input", f.degenerate.nan_input);
      d.field("dt_guard_scaled", f.degenerate.dt_guard_scaled);
      d.field("infeasible", f.degenerate.infeasible);
      d.field("band_conflict", f.degenerate.band_conflict);
      d.field("tentative_edge_steps", f.degenerate.tentative_edge_steps);
    });
    o.object("qp_time_us", [&](auto& q) {
      q.field("p50", f.qp_time_us.p50);
      q.field("p90", f.qp_time_us.p90);
      q.field("p99", f.qp_time_us.p99);
      q.field("samples", f.qp_time_us.samples);
    });
    o.omittable_object("obstacles", f.obstacles, [](auto& p, auto& v) {
      p.field("sensed_max", v.sensed_max);
      p.field("paper_rows", v.paper_rows);
      p.field("truncated_steps", v.truncated_steps);
      p.field("capped_steps", v.capped_steps);
      p.field("infeasible_steps", v.infeasible_steps);
      p.field("refiltered_steps", v.refiltered_steps);
      p.field("margin_violated_steps", v.margin_violated_steps);
      p.field("min_slack", v.min_slack);
    });
  });
  io.object("mission", [&](auto& o) { mission_fields(o, s.mission); });
  io.object("all_still", [&](auto& o) {
    o.field("detected", s.all_still.detected);
    o.field("time", s.all_still.time);
  });
  io.object("truth", [&](auto& o) {
    auto& t = s.truth;
    o.field("steps_mu_below_d_r", t.steps_mu_below_d_r);
    o.field("min_mu", t.min_mu);
    o.field("initial_edges", t.initial_edges);
    o.field("initial_edges_exited_lower", t.initial_edges_exited_lower);
    o.field("initial_edges_exited_upper", t.initial_edges_exited_upper);
    o.field("initial_edges_broken", t.initial_edges_broken);
    o.field("initial_edge_breaks", t.initial_edge_breaks);
    o.field("steps_disconnected", t.steps_disconnected);
    o.field("collision_free", t.collision_free);
    o.field("connected", t.connected);
    o.field("readings", t.readings);
    o.field("readings_outside_bound", t.readings_outside_bound);
    o.field("readings_outside_bound_predicted_at_most", t.readings_outside_bound_predicted_at_most);
    o.object("run_risk", [&](auto& r) {
      r.field("declared", t.run_risk.declared);
      r.field("gaussian_k", t.run_risk.gaussian_k);
      r.field("readings_outside_bound_expected", t.run_risk.readings_outside_bound_expected);
      r.field("run_outside_bound_predicted_at_most", t.run_risk.run_outside_bound_predicted_at_most);
      r.field("run_outside_bound", t.run_risk.run_outside_bound);
      r.object("gate", [&](auto& g) {
        g.field("enabled", t.run_risk.gate.enabled);
        g.field("accepted", t.run_risk.gate.accepted);
        g.field("rejected", t.run_risk.gate.rejected);
        g.field("not_ready", t.run_risk.gate.not_ready);
        g.field("gated_outside_bound", t.run_risk.gate.gated_outside_bound);
      });
    });
    o.object("certificate", [&](auto& c) {
      c.field("relied_on", t.certificate.relied_on);
      c.field("held", t.certificate.held);
      c.omittable("start_in_room", t.certificate.start_in_room);
      c.omittable("readings_within_bound", t.certificate.readings_within_bound);
      c.field("reason", t.certificate.reason);
    });
  });
  io.object("comm", [&](auto& o) {
    o.field("messages_arrived_or_lost", s.comm.messages_arrived_or_lost);
    o.field("messages_delivered", s.comm.messages_delivered);
  });
  io.object("liveness", [&](auto& o) {
    auto& l = s.liveness;
    o.field("deadlocks_detected", l.deadlocks_detected);
    o.field("deadlocks_resolved", l.deadlocks_resolved);
    o.field("escape_steps", l.escape_steps);
    o.field("restore_steps", l.restore_steps);
    o.field("paced_steps", l.paced_steps);
    o.field("steer_changed", l.steer_changed);
    o.field("spacing_steps", l.spacing_steps);
    o.field("detour_steps", l.detour_steps);
    o.field("follow_steps", l.follow_steps);
    o.field("boundary_hits", l.boundary_hits);
    o.field("yield_steps", l.yield_steps);
    o.field("trail_steps", l.trail_steps);
    o.field("routed_pulls", l.routed_pulls);
    o.omittable("backtracks", l.backtracks);
    o.omittable("backtrack_steps", l.backtrack_steps);
  });
  io.field("wall_seconds", s.wall_seconds);
  io.field("steps_per_second", s.steps_per_second);
  io.field("warnings", s.warnings);
  io.omittable("trace_hash", s.trace_hash);
}

}  // namespace

json to_json(const RunSummary& s) {
  json j = json::object();
  Writer w{j};
  fields(w, s);
  return j;
}

RunSummary summary_from_json(const json& j, const std::string& where) {
  if (!j.is_object()) throw SummaryError(where + ": " + shown(j) + ": a summary must be a JSON object");
  json doc = j;
  // Written before schema_version existed: the shape of version 1.
  if (!doc.contains("schema_version")) doc["schema_version"] = 1;
  const Reader r{doc, "", where};
  RunSummary s;
  r.field("schema_version", s.schema_version);
  if (s.schema_version != kSummarySchemaVersion)
    r.fail("schema_version", doc["schema_version"],
           "this flockbox reads schema_version " + std::to_string(kSummarySchemaVersion) + " only");
  fields(r, s);
  return s;
}

RunSummary read_summary_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw SummaryError(path + ": cannot be read");
  std::stringstream text;
  text << in.rdbuf();
  json j;
  try {
    j = json::parse(text.str());
  } catch (const json::parse_error& e) {
    throw SummaryError(path + ": not JSON (" + e.what() + ")");
  }
  return summary_from_json(j, path);
}

}  // namespace flockbox
