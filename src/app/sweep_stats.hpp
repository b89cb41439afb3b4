#pragma once
// Per-run records (result.json), per-cell aggregates with Wilson intervals, and the two CSVs.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/sweep_spec.hpp"
#include "sim/mission_record.hpp"
#include "sim/run_summary.hpp"

namespace flockbox {

/// Wilson score interval for k successes in n trials (n = 0: [0, 1]). z = 1.96 → 95 %.
struct WilsonInterval {
  double lo = 0.0;
  double hi = 1.0;
};
WilsonInterval wilson_interval(long successes, long n, double z = 1.959963984540054);

/// Median (mean of the middle two for even sizes); NaN when empty.
double median(std::vector<double> v);

/// One run. Metrics are meaningful when ok; NaN = not available (e.g. the source was never reached).
struct RunRecord {
  long run = 0;
  int cell = 0;
  int seed_index = 0;
  std::uint64_t seed = 0;
  std::string cell_id;
  std::vector<nlohmann::json> axis_values;
  bool ok = false;
  std::string error;  ///< failed runs: scenario error, exit code or signal
  /// Failed runs: why, as one of the kFailure* kinds; environment failures are retried on resume.
  std::string failure;
  double wall_seconds = 0.0;  ///< not in results.csv (not reproducible)
  // Metrics from summary.json.
  bool reached = false;    ///< leader.reached_source
  double time_to_source = std::numeric_limits<double>::quiet_NaN();
  long agent_agent_contacts = 0;
  long agent_obstacle_contacts = 0;
  bool collided = false;   ///< agent_agent_contacts > 0
  bool connected = false;  ///< graph.stayed_connected
  bool deadlock = false;
  double final_distance = std::numeric_limits<double>::quiet_NaN();
  double min_surface_gap = std::numeric_limits<double>::quiet_NaN();
  double min_h = std::numeric_limits<double>::quiet_NaN();
  long steps = 0;
  bool success = false;    ///< summary.json mission.success
  /// summary.json's mission plus the violation counters `flockbox eval` reports (none for a failed run).
  std::optional<MissionRecord> mission;
};

/// Failure kinds of RunRecord::failure.
inline constexpr const char* kFailureScenario = "scenario";        ///< the cell's scenario was refused at load
inline constexpr const char* kFailureCrash = "crash";              ///< a signal such as SIGSEGV, or an exception
inline constexpr const char* kFailureTimeout = "timeout";          ///< killed by the sweep after its timeout
inline constexpr const char* kFailureEnvironment = "environment";  ///< disk full, out of memory, killed from outside

/// Metrics from a run's summary.json.
void fill_metrics(RunRecord& r, const RunSummary& summary);
nlohmann::json record_to_json(const RunRecord& r, const SweepSpec& spec);
RunRecord record_from_json(const nlohmann::json& j);

struct CellAggregate {
  int cell = 0;
  std::string cell_id;
  std::vector<nlohmann::json> axis_values;
  long n = 0;       ///< runs with a result
  long ok = 0;      ///< rates are over ok runs; failed runs are counted apart
  long failed = 0;
  long successes = 0;
  double success_rate = std::numeric_limits<double>::quiet_NaN();
  WilsonInterval success_ci;
  long collisions = 0;
  double collision_rate = std::numeric_limits<double>::quiet_NaN();
  WilsonInterval collision_ci;
  long reached = 0;
  double median_time_to_source = std::numeric_limits<double>::quiet_NaN();  ///< over runs that reached it
  double median_wall_seconds = std::numeric_limits<double>::quiet_NaN();
};

/// One aggregate per cell that has at least one record, in cell order.
std::vector<CellAggregate> aggregate_records(const SweepSpec& spec, const std::vector<RunRecord>& records);

/// results.csv: one row per record in the given order (sort by run index first); no wall time, so an
/// interrupted and resumed sweep gives the same bytes as an uninterrupted one.
std::string results_csv(const SweepSpec& spec, const std::vector<RunRecord>& records);
std::string aggregate_csv(const SweepSpec& spec, const std::vector<CellAggregate>& cells);

/// CSV field quoting (RFC 4180) for cells with ',', '"' or newlines.
std::string csv_field(const std::string& s);

}  // namespace flockbox
