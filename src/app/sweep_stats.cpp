#include "app/sweep_stats.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "io/csv.hpp"
#include "sim/summary_io.hpp"

namespace flockbox {
namespace {

using nlohmann::json;

json num_json(double x) { return std::isfinite(x) ? json(x) : json(); }

std::string fmt(double x) { return csv_number(x); }
std::string fmt(long x) { return csv_number(x); }

}  // namespace

WilsonInterval wilson_interval(long k, long n, double z) {
  if (n < 0 || k < 0 || k > n)
    throw std::invalid_argument("wilson_interval: need 0 <= k <= n, got k = " + std::to_string(k) + ", n = " + std::to_string(n));
  if (n == 0) return {0.0, 1.0};
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2.0 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1.0 - p) / nn + z2 / (4.0 * nn * nn));
  WilsonInterval w{std::max(0.0, centre - half), std::min(1.0, centre + half)};
  if (k == 0) w.lo = 0.0;  // exact at the ends
  if (k == n) w.hi = 1.0;
  return w;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

void fill_metrics(RunRecord& r, const RunSummary& s) {
  const double none = std::nan("");
  r.agent_agent_contacts = s.contacts.agent_agent;
  r.agent_obstacle_contacts = s.contacts.agent_obstacle;
  r.collided = r.agent_agent_contacts > 0;
  r.connected = s.graph.stayed_connected;
  r.deadlock = s.mission.deadlock;  // the one deadlock definition (docs/mission.md)
  r.final_distance = s.leader.final_distance_to_source;
  r.min_surface_gap = s.contacts.min_surface_gap.value_or(none);
  r.min_h = s.safety.min_h.value_or(none);
  r.steps = s.steps;
  r.wall_seconds = s.wall_seconds;
  r.time_to_source = s.leader.reached_source ? s.leader.time_to_source.value_or(none) : none;
  // The mission (sim/mission.hpp) is the one definition of success.
  r.success = s.mission.success;
  r.reached = s.mission.reached;
  r.mission = mission_record_of(s);
}

json record_to_json(const RunRecord& r, const SweepSpec& spec) {
  json axes = json::object();
  for (std::size_t k = 0; k < spec.axes.size() && k < r.axis_values.size(); ++k) axes[spec.axes[k].key] = r.axis_values[k];
  json j = {{"run", r.run},
            {"cell", r.cell_id},
            {"cell_index", r.cell},
            {"seed", r.seed},
            {"seed_index", r.seed_index},
            {"axes", axes},
            {"axis_values", r.axis_values},
            {"status", r.ok ? "ok" : "failed"},
            {"error", r.error},
            {"wall_seconds", r.wall_seconds}};
  if (!r.ok) j["failure"] = r.failure;
  if (r.ok)
    j["metrics"] = {{"reached", r.reached},
                    {"time_to_source", num_json(r.time_to_source)},
                    {"agent_agent_contacts", r.agent_agent_contacts},
                    {"agent_obstacle_contacts", r.agent_obstacle_contacts},
                    {"collided", r.collided},
                    {"stayed_connected", r.connected},
                    {"deadlock", r.deadlock},
                    {"final_distance", num_json(r.final_distance)},
                    {"min_surface_gap", num_json(r.min_surface_gap)},
                    {"min_h", num_json(r.min_h)},
                    {"steps", r.steps},
                    {"success", r.success}};
  if (r.ok && r.mission) j["mission"] = to_json(*r.mission);
  return j;
}

RunRecord record_from_json(const json& j) {
  RunRecord r;
  try {
    r.run = j.at("run").get<long>();
    r.cell_id = j.at("cell").get<std::string>();
    r.cell = j.at("cell_index").get<int>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.seed_index = j.at("seed_index").get<int>();
    for (const auto& v : j.at("axis_values")) r.axis_values.push_back(v);
    r.ok = j.at("status").get<std::string>() == "ok";
    r.error = j.value("error", "");
    r.failure = r.ok ? std::string() : j.value("failure", std::string(kFailureCrash));
    r.wall_seconds = j.value("wall_seconds", 0.0);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("result.json: malformed record: ") + e.what());
  }
  if (r.ok && j.contains("metrics")) {
    // Every key is read strictly (summary_io::Reader): a renamed one is an error naming it, not a default.
    const std::string where = "result.json: record of run " + std::to_string(r.run);
    const summary_io::Reader m{j["metrics"], "metrics.", where};
    if (!j["metrics"].is_object()) m.fail("", j["metrics"], "must be an object");
    auto number = [&](const char* k) {
      std::optional<double> v;  // null: not available
      m.field(k, v);
      return v.value_or(std::nan(""));
    };
    m.field("reached", r.reached);
    r.time_to_source = number("time_to_source");
    m.field("agent_agent_contacts", r.agent_agent_contacts);
    m.field("agent_obstacle_contacts", r.agent_obstacle_contacts);
    m.field("collided", r.collided);
    m.field("stayed_connected", r.connected);
    m.field("deadlock", r.deadlock);
    r.final_distance = number("final_distance");
    r.min_surface_gap = number("min_surface_gap");
    r.min_h = number("min_h");
    m.field("steps", r.steps);
    m.field("success", r.success);
    if (j.contains("mission"))
      r.mission = mission_record_from_json(j["mission"], where);
  }
  return r;
}

std::vector<CellAggregate> aggregate_records(const SweepSpec& spec, const std::vector<RunRecord>& records) {
  std::vector<CellAggregate> cells(spec.cells.size());
  std::vector<std::vector<double>> tts(spec.cells.size()), wall(spec.cells.size());
  for (const RunRecord& r : records) {
    if (r.cell < 0 || static_cast<std::size_t>(r.cell) >= cells.size()) continue;
    CellAggregate& c = cells[static_cast<std::size_t>(r.cell)];
    ++c.n;
    if (!r.ok) {
      ++c.failed;
      continue;
    }
    ++c.ok;
    c.successes += r.success;
    c.collisions += r.collided;
    c.reached += r.reached;
    if (r.reached && std::isfinite(r.time_to_source)) tts[static_cast<std::size_t>(r.cell)].push_back(r.time_to_source);
    wall[static_cast<std::size_t>(r.cell)].push_back(r.wall_seconds);
  }
  std::vector<CellAggregate> out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    CellAggregate& c = cells[i];
    if (c.n == 0) continue;
    c.cell = spec.cells[i].index;
    c.cell_id = spec.cells[i].id;
    c.axis_values = spec.cells[i].values;
    if (c.ok > 0) {
      c.success_rate = static_cast<double>(c.successes) / static_cast<double>(c.ok);
      c.collision_rate = static_cast<double>(c.collisions) / static_cast<double>(c.ok);
    }
    c.success_ci = wilson_interval(c.successes, c.ok);
    c.collision_ci = wilson_interval(c.collisions, c.ok);
    c.median_time_to_source = median(tts[i]);
    c.median_wall_seconds = median(wall[i]);
    out.push_back(c);
  }
  return out;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

namespace {
// Appends ",field" (avoids operator+ chains: GCC 12 -Wrestrict false positive).
void col(std::string& out, const std::string& field) {
  out.push_back(',');
  out.append(field);
}
}  // namespace

std::string results_csv(const SweepSpec& spec, const std::vector<RunRecord>& records) {
  std::string out = "run,cell";
  for (const auto& a : spec.axes) col(out, csv_field(a.name));
  out.append(",seed,status,failure,error,success,reached,time_to_source,collided,agent_agent_contacts,agent_obstacle_contacts,"
             "stayed_connected,deadlock,final_distance,min_surface_gap,min_h,steps\n");
  for (const RunRecord& r : records) {
    out.append(fmt(r.run));
    col(out, csv_field(r.cell_id));
    for (std::size_t k = 0; k < spec.axes.size(); ++k)
      col(out, csv_field(k < r.axis_values.size() ? format_axis_value(r.axis_values[k]) : std::string()));
    col(out, std::to_string(r.seed));
    col(out, r.ok ? "ok" : "failed");
    col(out, r.ok ? std::string() : csv_field(r.failure));
    col(out, csv_field(r.error));
    if (r.ok) {
      for (long v : {static_cast<long>(r.success), static_cast<long>(r.reached)}) col(out, fmt(v));
      col(out, fmt(r.time_to_source));
      for (long v : {static_cast<long>(r.collided), r.agent_agent_contacts, r.agent_obstacle_contacts,
                     static_cast<long>(r.connected), static_cast<long>(r.deadlock)})
        col(out, fmt(v));
      for (double v : {r.final_distance, r.min_surface_gap, r.min_h}) col(out, fmt(v));
      col(out, fmt(r.steps));
    } else {
      out.append(",,,,,,,,,,,,");
    }
    out.push_back('\n');
  }
  return out;
}

std::string aggregate_csv(const SweepSpec& spec, const std::vector<CellAggregate>& cells) {
  std::string out = "cell";
  for (const auto& a : spec.axes) col(out, csv_field(a.name));
  out.append(",n,ok,failed,successes,success_rate,success_lo,success_hi,collisions,collision_rate,collision_lo,"
             "collision_hi,reached,median_time_to_source,median_wall_seconds\n");
  for (const CellAggregate& c : cells) {
    out.append(csv_field(c.cell_id));
    for (std::size_t k = 0; k < spec.axes.size(); ++k)
      col(out, csv_field(k < c.axis_values.size() ? format_axis_value(c.axis_values[k]) : std::string()));
    for (long v : {c.n, c.ok, c.failed, c.successes}) col(out, fmt(v));
    for (double v : {c.success_rate, c.success_ci.lo, c.success_ci.hi}) col(out, fmt(v));
    col(out, fmt(c.collisions));
    for (double v : {c.collision_rate, c.collision_ci.lo, c.collision_ci.hi}) col(out, fmt(v));
    col(out, fmt(c.reached));
    for (double v : {c.median_time_to_source, c.median_wall_seconds}) col(out, fmt(v));
    out.push_back('\n');
  }
  return out;
}

}  // namespace flockbox
