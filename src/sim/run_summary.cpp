#include "sim/run_summary.hpp"

#include <fstream>
#include <sstream>

namespace flockbox {
namespace {

using nlohmann::json;

// One list of the keys (fields() below) walked by a writer and by a reader, so the two cannot disagree.
struct Writer {
  json& j;
  template <class T>
  void field(const char* k, const T& v) { j[k] = v; }
  template <class T>
  void field(const char* k, const std::optional<T>& v) { j[k] = v ? json(*v) : json(); }
  // MissionResult's "never" is −1 in memory and null in the file.
  void negative_is_null(const char* k, const double& v) { j[k] = v >= 0 ? json(v) : json(); }
  template <class T>
  void omittable(const char* k, const std::optional<T>& v) {
    if (v) j[k] = *v;
  }
  template <class F>
  void object(const char* k, F&& f) {
    Writer w{j[k]};
    f(w);
  }
  template <class T, class F>
  void nullable_object(const char* k, const std::optional<T>& v, F&& f) {
    if (!v) {
      j[k] = nullptr;
      return;
    }
    Writer w{j[k]};
    f(w, *v);
  }
  template <class T, class F>
  void omittable_object(const char* k, const std::optional<T>& v, F&& f) {
    if (v) nullable_object(k, v, f);
  }
};

std::string shown(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

struct Reader {
  const json& j;
  std::string path;   // "graph.band_exits."
  const std::string& where;

  std::string key(const char* k) const { return path + k; }
  [[noreturn]] void fail(const char* k, const json& v, const std::string& rule) const {
    throw SummaryError(where + ": key '" + key(k) + "' = " + shown(v) + ": " + rule);
  }
  const json* find(const char* k) const {
    const auto it = j.find(k);
    return it == j.end() ? nullptr : &*it;
  }
  const json& need(const char* k) const {
    if (const json* v = find(k)) return *v;
    throw SummaryError(where + ": key '" + key(k) + "' is missing: every summary.json of schema_version " +
                       std::to_string(kSummarySchemaVersion) + " has it (docs/outputs.md)");
  }
  void get(const char* k, const json& v, bool& out) const {
    if (!v.is_boolean()) fail(k, v, "must be true or false");
    out = v.get<bool>();
  }
  void get(const char* k, const json& v, double& out) const {
    if (!v.is_number()) fail(k, v, "must be a number");
    out = v.get<double>();
  }
  void get(const char* k, const json& v, long& out) const {
    if (!v.is_number_integer()) fail(k, v, "must be an integer");
    out = v.get<long>();
  }
  void get(const char* k, const json& v, int& out) const {
    long x = 0;
    get(k, v, x);
    out = static_cast<int>(x);
  }
  void get(const char* k, const json& v, std::uint64_t& out) const {
    if (!v.is_number_unsigned()) fail(k, v, "must be a non-negative integer");
    out = v.get<std::uint64_t>();
  }
  void get(const char* k, const json& v, std::string& out) const {
    if (!v.is_string()) fail(k, v, "must be a string");
    out = v.get<std::string>();
  }
  void get(const char* k, const json& v, std::vector<std::string>& out) const {
    if (!v.is_array()) fail(k, v, "must be an array of strings");
    out.clear();
    for (const json& e : v) {
      if (!e.is_string()) fail(k, v, "must be an array of strings");
      out.push_back(e.get<std::string>());
    }
  }
  template <class T>
  void get(const char* k, const json& v, std::optional<T>& out) const {
    if (v.is_null()) {
      out.reset();
      return;
    }
    T x{};
    get(k, v, x);
    out = x;
  }

  template <class T>
  void field(const char* k, T& out) const { get(k, need(k), out); }
  void negative_is_null(const char* k, double& out) const {
    std::optional<double> v;
    field(k, v);
    out = v.value_or(-1.0);
  }
  template <class T>
  void omittable(const char* k, std::optional<T>& out) const {
    out.reset();
    if (const json* v = find(k)) get(k, *v, out);
  }
  Reader sub(const char* k, const json& v) const {
    if (!v.is_object()) fail(k, v, "must be an object");
    return Reader{v, key(k) + ".", where};
  }
  template <class F>
  void object(const char* k, F&& f) const {
    Reader r = sub(k, need(k));
    f(r);
  }
  template <class T, class F>
  void nullable_object(const char* k, std::optional<T>& out, F&& f) const {
    const json& v = need(k);
    read_optional(k, v, out, f);
  }
  template <class T, class F>
  void omittable_object(const char* k, std::optional<T>& out, F&& f) const {
    out.reset();
    if (const json* v = find(k)) read_optional(k, *v, out, f);
  }
  template <class T, class F>
  void read_optional(const char* k, const json& v, std::optional<T>& out, F&& f) const {
    if (v.is_null()) {
      out.reset();
      return;
    }
    Reader r = sub(k, v);
    out.emplace();
    f(r, *out);
  }
};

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
    o.object("band_exits", [&](auto& b) {
      b.field("lower", g.band_exits.lower);
      b.field("upper", g.band_exits.upper);
      b.field("initial_lower", g.band_exits.initial_lower);
      b.field("initial_upper", g.band_exits.initial_upper);
      b.field("initial_edges_exited_lower", g.band_exits.initial_edges_exited_lower);
      b.field("initial_edges_exited_upper", g.band_exits.initial_edges_exited_upper);
      b.field("lost_line_of_sight", g.band_exits.lost_line_of_sight);
    });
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
  io.object("mission", [&](auto& o) {
    auto& m = s.mission;
    o.field("success", m.success);
    o.field("reached", m.reached);
    o.field("flocked", m.flocked);
    o.field("law_flocked", m.law_flocked);
    o.field("collision_free", m.collision_free);
    o.field("connected", m.connected);
    o.field("deadlock", m.deadlock);
    o.negative_is_null("time_to_source", m.time_to_source);
    o.negative_is_null("leader_alone_time", m.leader_alone_time);
    o.negative_is_null("time_ratio", m.time_ratio);
    o.field("final_flock_error", m.final_flock_error);
    o.field("followers_not_flocked", m.followers_not_flocked);
    o.field("followers_law_not_flocked", m.followers_law_not_flocked);
    o.field("gather_radius", m.gather_radius);
    o.field("final_spread", m.final_spread);
    o.field("leader_progress_final_window", m.leader_progress_end);
    o.field("unreachable", m.unreachable);
    o.field("reachability_decided", m.reachability_decided);
    o.field("blocked_by_band", m.blocked_by_band);
  });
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
