#include "app/eval_scorecard.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "io/csv.hpp"

namespace flockbox {
namespace {

using nlohmann::json;

// A record's "never" (time_to_source and the ratios, −1 in memory) is NaN in results.csv (an empty cell).
double or_nan(double v) { return v >= 0.0 ? v : std::numeric_limits<double>::quiet_NaN(); }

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
  const MissionRecord m = r.mission.value_or(MissionRecord{});
  const JudgedMission& j = m.judged;
  if (j.unreachable) {  // no test of the controller: counted on its own
    ++row.unreachable;
    return;
  }
  row.blocked_by_band += j.blocked_by_band;
  row.success += j.success;
  row.reached += j.reached;
  row.flocked += j.flocked;
  row.law_flocked += j.law_flocked;
  row.collision_free += j.collision_free;
  row.connected += j.connected;
  row.deadlock += j.deadlock;
  row.violated += !(j.collision_free && j.connected);
  row.agent_contact += m.agent_agent_contacts > 0;
  row.obstacle_contact += m.agent_obstacle_contacts > 0;
  row.mu_below_d_r += m.steps_mu_below_d_r > 0;
  row.initial_exit_lower += m.band_exits.initial_edges_exited_lower > 0;
  row.initial_exit_upper += m.band_exits.initial_edges_exited_upper > 0;
  row.disconnected += m.steps_disconnected > 0;
  row.infeasible += m.infeasible > 0;
  row.measured_violation += m.measured.steps_mu_below_d_r + m.measured.initial_edges_exited_lower +
                                m.measured.initial_edges_exited_upper >
                            0;
  const double tr = or_nan(j.time_ratio);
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

namespace {

// results.csv's columns: the header and every row come from this one list, so they cannot slip.
// A failed run fills the run columns and leaves the metric columns (from summary.json) empty.
enum class Kind { kRun, kFlag, kNumber, kCount, kSteps };
struct ResultColumn {
  const char* name;
  Kind kind;
  double (*value)(const MissionRecord&);  ///< the run's value (kFlag, kNumber, kCount)
};
const ResultColumn kResultColumns[] = {
    {"run", Kind::kRun, nullptr},
    {"family", Kind::kRun, nullptr},
    {"filter", Kind::kRun, nullptr},
    {"seed", Kind::kRun, nullptr},
    {"status", Kind::kRun, nullptr},
    {"error", Kind::kRun, nullptr},
    {"success", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.success); }},
    {"reached", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.reached); }},
    {"flocked", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.flocked); }},
    {"collision_free", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.collision_free); }},
    {"connected", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.connected); }},
    {"deadlock", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.deadlock); }},
    {"time_to_source", Kind::kNumber, [](const MissionRecord& m) { return static_cast<double>(or_nan(m.judged.time_to_source)); }},
    {"leader_alone_time", Kind::kNumber, [](const MissionRecord& m) { return static_cast<double>(or_nan(m.judged.leader_alone_time)); }},
    {"time_ratio", Kind::kNumber, [](const MissionRecord& m) { return static_cast<double>(or_nan(m.judged.time_ratio)); }},
    {"final_flock_error", Kind::kNumber, [](const MissionRecord& m) { return static_cast<double>(m.judged.final_flock_error); }},
    {"followers_not_flocked", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.judged.followers_not_flocked); }},
    {"agent_agent_contacts", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.agent_agent_contacts); }},
    {"agent_obstacle_contacts", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.agent_obstacle_contacts); }},
    {"steps_mu_below_d_r", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.steps_mu_below_d_r); }},
    {"initial_edges", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.initial_edges); }},
    {"initial_edges_exited_lower", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.band_exits.initial_edges_exited_lower); }},
    {"initial_edges_exited_upper", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.band_exits.initial_edges_exited_upper); }},
    {"band_exits_lower", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.band_exits.lower); }},
    {"band_exits_upper", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.band_exits.upper); }},
    {"steps_disconnected", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.steps_disconnected); }},
    {"steps", Kind::kSteps, nullptr},
    {"law_flocked", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.law_flocked); }},
    {"final_spread", Kind::kNumber, [](const MissionRecord& m) { return static_cast<double>(m.judged.final_spread); }},
    {"infeasible", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.infeasible); }},
    {"measured_steps_mu_below_d_r", Kind::kCount, [](const MissionRecord& m) { return static_cast<double>(m.measured.steps_mu_below_d_r); }},
    {"unreachable", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.unreachable); }},
    {"blocked_by_band", Kind::kFlag, [](const MissionRecord& m) { return static_cast<double>(m.judged.blocked_by_band); }},
};

std::string run_cell(const std::string& name, const SweepCell& cell, const RunRecord& r) {
  if (name == "run") return fmt(r.run);
  if (name == "family") return csv_field(format_axis_value(cell.values.at(0)));
  if (name == "filter") return csv_field(format_axis_value(cell.values.at(1)));
  if (name == "seed") return std::to_string(r.seed);
  if (name == "status") return r.ok ? "ok" : "failed";
  return csv_field(r.error);
}

// `m`: the run's mission record (an empty one for a run without it).
std::string result_cell(const ResultColumn& c, const SweepCell& cell, const RunRecord& r, const MissionRecord& m) {
  switch (c.kind) {
    case Kind::kRun: return run_cell(c.name, cell, r);
    case Kind::kFlag: return c.value(m) != 0.0 ? "1" : "0";
    case Kind::kNumber: return fmt(c.value(m));
    case Kind::kCount: return fmt(static_cast<long>(c.value(m)));
    case Kind::kSteps: return fmt(r.steps);
  }
  return {};
}

}  // namespace

std::string eval_results_csv(const SweepSpec& plan, const std::vector<RunRecord>& records) {
  std::string out;
  for (const ResultColumn& c : kResultColumns) {
    if (&c != kResultColumns) out.push_back(',');
    out.append(c.name);
  }
  out.push_back('\n');
  for (const RunRecord& r : records) {
    const auto& cell = plan.cells.at(static_cast<std::size_t>(r.cell));
    const MissionRecord m = r.mission.value_or(MissionRecord{});
    for (const ResultColumn& c : kResultColumns) {
      if (&c != kResultColumns) out.push_back(',');
      if (r.ok || c.kind == Kind::kRun) out.append(result_cell(c, cell, r, m));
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
