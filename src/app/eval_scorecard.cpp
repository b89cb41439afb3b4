#include "app/eval_scorecard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "io/csv.hpp"

namespace flockbox {
namespace {

using nlohmann::json;

const json* field(const json& j, const char* pointer) {
  const json::json_pointer p(pointer);
  return j.is_object() && j.contains(p) && !j[p].is_null() ? &j[p] : nullptr;
}
bool flag(const json& j, const char* pointer) {
  const json* v = field(j, pointer);
  return v && v->is_boolean() && v->get<bool>();
}
double number(const json& j, const char* pointer) {
  const json* v = field(j, pointer);
  return v && v->is_number() ? v->get<double>() : std::numeric_limits<double>::quiet_NaN();
}
long count(const json& j, const char* pointer) {
  const json* v = field(j, pointer);
  return v && v->is_number() ? v->get<long>() : 0;
}

std::string fmt(double x) { return csv_number(x); }
std::string fmt(long x) { return csv_number(x); }
void col(std::string& out, const std::string& f) {
  out.push_back(',');
  out.append(f);
}
std::string pct(long k, long n) {
  if (n == 0) return "–";
  char b[16];
  std::snprintf(b, sizeof b, "%.0f%%", 100.0 * static_cast<double>(k) / static_cast<double>(n));
  return b;
}

void add(ScorecardRow& row, const RunRecord& r, std::vector<double>& ratios, double& steps, double& wall) {
  ++row.runs;
  if (!r.ok) {
    ++row.failed;
    return;
  }
  ++row.ok;
  const json& m = r.mission;
  if (flag(m, "/unreachable")) {  // no test of the controller: counted on its own
    ++row.unreachable;
    return;
  }
  row.blocked_by_band += flag(m, "/blocked_by_band");
  row.success += flag(m, "/success");
  row.reached += flag(m, "/reached");
  row.flocked += flag(m, "/flocked");
  row.law_flocked += flag(m, "/law_flocked");
  row.collision_free += flag(m, "/collision_free");
  row.connected += flag(m, "/connected");
  row.deadlock += flag(m, "/deadlock");
  row.violated += !(flag(m, "/collision_free") && flag(m, "/connected"));
  row.agent_contact += count(m, "/agent_agent_contacts") > 0;
  row.obstacle_contact += count(m, "/agent_obstacle_contacts") > 0;
  row.mu_below_d_r += count(m, "/steps_mu_below_d_r") > 0;
  row.initial_exit_lower += count(m, "/band_exits/initial_edges_exited_lower") > 0;
  row.initial_exit_upper += count(m, "/band_exits/initial_edges_exited_upper") > 0;
  row.disconnected += count(m, "/steps_disconnected") > 0;
  row.infeasible += count(m, "/infeasible") > 0;
  row.measured_violation += count(m, "/measured/steps_mu_below_d_r") + count(m, "/measured/initial_edges_exited_lower") +
                                count(m, "/measured/initial_edges_exited_upper") >
                            0;
  const double tr = number(m, "/time_ratio");
  if (std::isfinite(tr)) ratios.push_back(tr);
  steps += static_cast<double>(r.steps);
  wall += r.wall_seconds;
}

void finish(ScorecardRow& row, std::vector<double>& ratios, double steps, double wall) {
  // A failed run (error, crash, timeout) is a mission not achieved: every rate is over all runs.
  row.success_ci = wilson_interval(row.success, row.scored());
  row.median_time_ratio = median(ratios);
  if (wall > 0) row.steps_per_second = steps / wall;
}

}  // namespace

std::vector<ScorecardRow> scorecard_rows(const SweepSpec& plan, const std::vector<RunRecord>& records) {
  std::vector<ScorecardRow> rows(plan.cells.size());
  std::vector<std::vector<double>> ratios(plan.cells.size());
  std::vector<double> steps(plan.cells.size(), 0.0), wall(plan.cells.size(), 0.0);
  std::vector<std::string> filters;
  for (std::size_t c = 0; c < plan.cells.size(); ++c) {
    rows[c].family = format_axis_value(plan.cells[c].values.at(0));
    rows[c].filter = format_axis_value(plan.cells[c].values.at(1));
    if (std::find(filters.begin(), filters.end(), rows[c].filter) == filters.end()) filters.push_back(rows[c].filter);
  }
  std::vector<ScorecardRow> pooled(filters.size());
  std::vector<std::vector<double>> pooled_ratios(filters.size());
  std::vector<double> pooled_steps(filters.size(), 0.0), pooled_wall(filters.size(), 0.0);
  for (std::size_t k = 0; k < filters.size(); ++k) {
    pooled[k].family = "all";
    pooled[k].filter = filters[k];
  }
  for (const RunRecord& r : records) {
    if (r.cell < 0 || static_cast<std::size_t>(r.cell) >= rows.size()) continue;
    const std::size_t c = static_cast<std::size_t>(r.cell);
    add(rows[c], r, ratios[c], steps[c], wall[c]);
    const std::size_t k = static_cast<std::size_t>(std::find(filters.begin(), filters.end(), rows[c].filter) - filters.begin());
    add(pooled[k], r, pooled_ratios[k], pooled_steps[k], pooled_wall[k]);
  }
  for (std::size_t c = 0; c < rows.size(); ++c) finish(rows[c], ratios[c], steps[c], wall[c]);
  for (std::size_t k = 0; k < pooled.size(); ++k) finish(pooled[k], pooled_ratios[k], pooled_steps[k], pooled_wall[k]);
  if (plan.axes.at(0).values.size() > 1) rows.insert(rows.end(), pooled.begin(), pooled.end());
  return rows;
}

std::string eval_results_csv(const SweepSpec& plan, const std::vector<RunRecord>& records) {
  std::string out =
      "run,family,filter,seed,status,error,success,reached,flocked,collision_free,connected,deadlock,time_to_source,"
      "leader_alone_time,time_ratio,final_flock_error,followers_not_flocked,agent_agent_contacts,"
      "agent_obstacle_contacts,steps_mu_below_d_r,initial_edges,initial_edges_exited_lower,"
      "initial_edges_exited_upper,band_exits_lower,band_exits_upper,steps_disconnected,steps,law_flocked,final_spread,"
      "infeasible,measured_steps_mu_below_d_r,unreachable,blocked_by_band\n";
  for (const RunRecord& r : records) {
    const auto& cell = plan.cells.at(static_cast<std::size_t>(r.cell));
    out.append(fmt(r.run));
    col(out, csv_field(format_axis_value(cell.values.at(0))));
    col(out, csv_field(format_axis_value(cell.values.at(1))));
    col(out, std::to_string(r.seed));
    col(out, r.ok ? "ok" : "failed");
    col(out, csv_field(r.error));
    if (r.ok) {
      const json& m = r.mission;
      for (const char* k : {"/success", "/reached", "/flocked", "/collision_free", "/connected", "/deadlock"})
        col(out, flag(m, k) ? "1" : "0");
      for (const char* k : {"/time_to_source", "/leader_alone_time", "/time_ratio", "/final_flock_error"})
        col(out, fmt(number(m, k)));
      for (const char* k : {"/followers_not_flocked", "/agent_agent_contacts", "/agent_obstacle_contacts",
                            "/steps_mu_below_d_r", "/initial_edges", "/band_exits/initial_edges_exited_lower",
                            "/band_exits/initial_edges_exited_upper", "/band_exits/lower", "/band_exits/upper",
                            "/steps_disconnected"})
        col(out, fmt(count(m, k)));
      col(out, fmt(r.steps));
      col(out, flag(m, "/law_flocked") ? "1" : "0");
      col(out, fmt(number(m, "/final_spread")));
      col(out, fmt(count(m, "/infeasible")));
      col(out, fmt(count(m, "/measured/steps_mu_below_d_r")));
      col(out, flag(m, "/unreachable") ? "1" : "0");
      col(out, flag(m, "/blocked_by_band") ? "1" : "0");
    } else {
      out.append(std::string(27, ','));
    }
    out.push_back('\n');
  }
  return out;
}

std::string scorecard_csv(const std::vector<ScorecardRow>& rows) {
  std::string out =
      "family,filter,runs,failed,ok,success,success_rate,success_lo,success_hi,reached,flocked,collision_free,connected,"
      "deadlock,runs_agent_contact,runs_mu_below_d_r,runs_initial_exit_lower,runs_initial_exit_upper,runs_disconnected,"
      "runs_obstacle_contact,median_time_ratio,steps_per_second,law_flocked,runs_infeasible,runs_measured_violation,unreachable,blocked_by_band\n";
  for (const ScorecardRow& r : rows) {
    out.append(csv_field(r.family));
    col(out, csv_field(r.filter));
    for (long v : {r.runs, r.failed, r.ok, r.success}) col(out, fmt(v));
    col(out, fmt(r.scored() > 0 ? static_cast<double>(r.success) / static_cast<double>(r.scored()) : std::nan("")));
    col(out, fmt(r.success_ci.lo));
    col(out, fmt(r.success_ci.hi));
    for (long v : {r.reached, r.flocked, r.collision_free, r.connected, r.deadlock, r.agent_contact, r.mu_below_d_r,
                   r.initial_exit_lower, r.initial_exit_upper, r.disconnected, r.obstacle_contact})
      col(out, fmt(v));
    col(out, fmt(r.median_time_ratio));
    col(out, fmt(r.steps_per_second));
    col(out, fmt(r.law_flocked));
    col(out, fmt(r.infeasible));
    col(out, fmt(r.measured_violation));
    col(out, fmt(r.unreachable));
    col(out, fmt(r.blocked_by_band));
    out.push_back('\n');
  }
  return out;
}

std::string scorecard_table_md(const std::vector<ScorecardRow>& rows) {
  std::string out =
      "| family | filter | runs | success [95 % CI] | reached | flocked | law-flocked | collision-free | connected | "
      "deadlock | contact | mu<=d_r | init. exit lo/up | disconn. | obst. contact | infeasible | measured viol. | median time ratio | steps/s |\n"
      "| --- | --- | ---: | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |\n";
  for (const ScorecardRow& r : rows) {
    char buf[512];
    const long n = r.scored();  // unreachable runs are excluded from every rate
    const double rate = n > 0 ? static_cast<double>(r.success) / static_cast<double>(n) : 0.0;
    std::snprintf(buf, sizeof buf, "%s%ld/%ld = %.0f%% [%.0f, %.0f]", r.family == "all" ? "**" : "", r.success, n,
                  100.0 * rate, 100.0 * r.success_ci.lo, 100.0 * r.success_ci.hi);
    std::string success = buf;
    if (r.family == "all") success += "**";
    std::string ratio = std::isnan(r.median_time_ratio) ? "–" : [&] {
      char b[32];
      std::snprintf(b, sizeof b, "%.2f", r.median_time_ratio);
      return std::string(b);
    }();
    std::string sps = std::isnan(r.steps_per_second) ? "–" : std::to_string(std::lround(r.steps_per_second));
    std::string runs = std::to_string(r.runs) + (r.failed ? " (" + std::to_string(r.failed) + " failed)" : "") +
                       (r.unreachable ? " (" + std::to_string(r.unreachable) + " unreachable)" : "");
    out += "| " + r.family + " | " + r.filter + " | " + runs + " | " + success + " | " + pct(r.reached, n) + " | " +
           pct(r.flocked, n) + " | " + pct(r.law_flocked, n) + " | " + pct(r.collision_free, n) + " | " + pct(r.connected, n) + " | " +
           pct(r.deadlock, n) + " | " + pct(r.agent_contact, n) + " | " + pct(r.mu_below_d_r, n) + " | " +
           pct(r.initial_exit_lower, n) + " / " + pct(r.initial_exit_upper, n) + " | " + pct(r.disconnected, n) +
           " | " + pct(r.obstacle_contact, n) + " | " + pct(r.infeasible, n) + " | " +
           pct(r.measured_violation, n) + " | " + ratio + " | " + sps + " |\n";
  }
  return out;
}

}  // namespace flockbox
