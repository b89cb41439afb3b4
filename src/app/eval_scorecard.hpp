#pragma once
// `flockbox eval`'s tables (docs/mission.md): per run (results.csv) and per family × filter
// (scorecard.csv, scorecard.md), from the sweep records whose "mission" block came from summary.json.
#include <limits>
#include <string>
#include <vector>

#include "app/sweep_spec.hpp"
#include "app/sweep_stats.hpp"

namespace flockbox {

/// One family × filter cell (family "all": every family pooled, one row per filter).
struct ScorecardRow {
  std::string family, filter;
  long runs = 0, failed = 0, ok = 0;
  long success = 0, reached = 0, flocked = 0, collision_free = 0, connected = 0, deadlock = 0;
  long law_flocked = 0;  ///< runs whose followers also met their own law's error tolerance (diagnostic)
  /// Runs whose source no agent-sized disc can reach (mission.unreachable): counted here only, excluded from
  /// every rate; scored() = runs − unreachable is the denominator.
  long unreachable = 0;
  long blocked_by_band = 0;  ///< scored runs diagnosed mission.blocked_by_band
  long scored() const { return runs - unreachable; }
  WilsonInterval success_ci;
  // Violations by kind: runs with at least one.
  long infeasible = 0;  ///< runs with at least one infeasible filter call (the filter braked)
  long measured_violation = 0;  ///< runs whose *measured* μ or initial edges left the band (the agents' own view)
  long violated = 0;  ///< runs not collision-free or not connected (the safety parts)
  long agent_contact = 0, mu_below_d_r = 0, initial_exit_lower = 0, initial_exit_upper = 0, disconnected = 0,
       obstacle_contact = 0;
  double median_time_ratio = std::numeric_limits<double>::quiet_NaN();  ///< over runs that reached the source
  double steps_per_second = std::numeric_limits<double>::quiet_NaN();   ///< Σ steps / Σ wall time (not reproducible)
};

/// Rows in plan order (family outer, filter inner), then the pooled rows. The plan's axes must be
/// family and filter (eval_plan()).
std::vector<ScorecardRow> scorecard_rows(const SweepSpec& plan, const std::vector<RunRecord>& records);

/// results.csv: one row per recorded run, no wall time (byte-identical after a resume or a merge).
std::string eval_results_csv(const SweepSpec& plan, const std::vector<RunRecord>& records);
std::string scorecard_csv(const std::vector<ScorecardRow>& rows);
/// The markdown table printed by `flockbox eval` and written to scorecard.md.
std::string scorecard_table_md(const std::vector<ScorecardRow>& rows);

}  // namespace flockbox
