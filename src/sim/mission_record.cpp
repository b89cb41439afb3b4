#include "sim/mission_record.hpp"

#include "sim/summary_io.hpp"

namespace flockbox {
namespace {

// Every key of the record, once. `R` is MissionRecord or const MissionRecord.
template <class IO, class R>
void fields(IO& io, R& r) {
  summary_io::mission_fields(io, r.judged);
  io.field("agent_agent_contacts", r.agent_agent_contacts);
  io.field("agent_obstacle_contacts", r.agent_obstacle_contacts);
  io.field("steps_mu_below_d_r", r.steps_mu_below_d_r);
  io.field("steps_disconnected", r.steps_disconnected);
  io.field("initial_edges", r.initial_edges);
  io.object("band_exits", [&](auto& b) { summary_io::band_exits_fields(b, r.band_exits); });
  io.object("measured", [&](auto& m) {
    m.field("steps_mu_below_d_r", r.measured.steps_mu_below_d_r);
    m.field("initial_edges_exited_lower", r.measured.initial_edges_exited_lower);
    m.field("initial_edges_exited_upper", r.measured.initial_edges_exited_upper);
  });
  io.field("infeasible", r.infeasible);
}

}  // namespace

MissionRecord mission_record_of(const RunSummary& s) {
  MissionRecord r;
  r.judged = s.mission;
  r.agent_agent_contacts = s.contacts.agent_agent;
  r.agent_obstacle_contacts = s.contacts.agent_obstacle;
  // Violations are judged on the truth (noise-free gradients at the true positions).
  r.steps_mu_below_d_r = s.truth.steps_mu_below_d_r;
  r.steps_disconnected = s.truth.steps_disconnected;
  r.initial_edges = s.truth.initial_edges;
  r.band_exits = s.graph.band_exits;
  r.band_exits.initial_edges_exited_lower = s.truth.initial_edges_exited_lower;
  r.band_exits.initial_edges_exited_upper = s.truth.initial_edges_exited_upper;
  r.measured = {s.graph.steps_mu_below_d_r, s.graph.band_exits.initial_edges_exited_lower,
                s.graph.band_exits.initial_edges_exited_upper};
  r.infeasible = s.safety.degenerate.infeasible;
  return r;
}

nlohmann::json to_json(const MissionRecord& m) {
  nlohmann::json j = nlohmann::json::object();
  summary_io::Writer w{j};
  fields(w, m);
  return j;
}

MissionRecord mission_record_from_json(const nlohmann::json& j, const std::string& where) {
  MissionRecord m;
  const std::string at = where;
  const summary_io::Reader r{j, "mission.", at};
  if (!j.is_object()) r.fail("", j, "must be an object");
  fields(r, m);
  return m;
}

}  // namespace flockbox
