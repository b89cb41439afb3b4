#pragma once
// Runs a sweep: every (cell, seed) in its own forked process (a crash or a hang fails that run
// only), resumable (runs with a result.json are skipped), --jobs K local parallelism, --shard i/N,
// MPI master/worker when launched under mpirun, and results.csv / aggregate.csv rebuilt from the
// runs folder (so --merge, resumed and uninterrupted sweeps give the same results.csv).
//
// Output folder:
//   sweep.json                      the plan (axes, seeds, cells), read by --merge
//   runs/<cell folder>/<seed>/      run_scenario's folder (summary.json, ...) + result.json
//   results.csv, aggregate.csv      written atomically after every session (a shard writes only
//                                   results.shard-i-of-N.csv; --merge writes the two tables)
//   .flockbox.lock[.shard-i-of-N]   the lock of the session running in it (io/folder_lock.hpp)
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "app/sweep_spec.hpp"
#include "app/sweep_stats.hpp"

namespace flockbox {

struct SweepOptions {
  std::string spec;               ///< sweep JSON file; with merge, the output folder may be given here instead
  std::filesystem::path out;      ///< output folder; empty = renders/sweeps/<name>
  int jobs = 1;                   ///< local parallel runs (processes), >= 1; ignored under MPI (one per worker rank)
  std::string shard;              ///< "i/N" (0 <= i < N): only runs with index % N == i; empty = all
  bool merge = false;             ///< only rebuild results.csv / aggregate.csv from <out>/runs
  bool progress = true;           ///< progress lines on stderr (done/total, failures, ETA)
  std::string command = "sweep";  ///< the progress lines' first word ("eval" for flockbox eval)
  double timeout = -1.0;          ///< s per run; < 0 = the spec's "timeout" (0 = none)
  bool use_mpi = true;            ///< MPI master/worker when built with MPI and launched with size > 1
  /// Test hook, called in the forked child before the run (e.g. to crash on purpose).
  std::function<void(const SweepRun&)> before_run;
  /// When set, writes the tables from the records (plan order) instead of results.csv/aggregate.csv
  /// (`flockbox eval`'s results.csv, scorecard.csv, scorecard.md).
  std::function<void(const SweepSpec& plan, const std::vector<RunRecord>& records, const std::filesystem::path& out)>
      write_tables;
};

struct SweepReport {
  std::filesystem::path out;
  long total = 0;     ///< runs in the plan
  long selected = 0;  ///< runs in this shard
  long skipped = 0;   ///< already had a result.json
  long executed = 0;  ///< run in this session
  long failed = 0;    ///< failed among all recorded runs of the shard
  std::vector<CellAggregate> aggregates;  ///< over every recorded run (all shards present on disk)
};

/// Parses "i/N"; throws std::invalid_argument naming the value.
std::pair<int, int> parse_shard(const std::string& shard);
/// "results.shard-i-of-N.csv": a shard's own table (results.csv is written by --merge).
std::string shard_results_name(const std::string& shard);

/// Loads every cell's scenario (first seed); throws ScenarioError naming the cell and the key, so a
/// typo in an axis key stops the sweep before its first run instead of failing every run.
void validate_sweep_cells(const SweepSpec& spec);

/// Validates every cell, locks `opts.out` (must be set; docs/sweeps.md "One session per folder"), runs
/// the selected runs of `spec` into it, then writes the CSVs (a shard: its own results.shard-i-of-N.csv
/// only). Runs without a result.json and runs that crashed or failed for an environmental reason are run
/// (again). Throws std::invalid_argument on bad options, a folder another session holds (naming it) or
/// one flockbox did not make, ScenarioError for an invalid cell, Interrupted after SIGINT/SIGTERM (runs
/// in flight are stopped and not recorded). Under MPI, call on every rank (rank 0 locks and reports).
SweepReport run_sweep(const SweepSpec& spec, const SweepOptions& opts);

/// Rebuilds results.csv and aggregate.csv (or `write_tables`' files) from <out>/sweep.json and
/// <out>/runs/**/result.json, holding the folder's lock (refused while a session or a shard runs in it).
SweepReport merge_sweep(const std::filesystem::path& out, const SweepOptions& opts = {});

/// The recorded runs of a sweep folder, in plan order.
std::vector<RunRecord> load_sweep_records(const std::filesystem::path& out);

/// What `flockbox sweep` and `flockbox eval` share around their work: MPI initialisation when
/// launched by mpirun (unless `merge`), std::invalid_argument / ScenarioError → one line and 2, other
/// errors → 1, MPI_Abort on failure. `body(rank)` does the work. Returns the exit code.
int sweep_session(const std::string& command, bool use_mpi, const std::function<void(int rank)>& body);

/// Per-cell aggregates of a sweep folder (for plots), from its result.json files.
std::vector<CellAggregate> load_sweep_aggregates(const std::filesystem::path& out);

/// `flockbox sweep`: returns 0 when every selected run has a result (failed runs included),
/// 1 on a runtime error, 2 on bad input (spec, options or an invalid cell), 128 + signal when
/// interrupted, with one line on stderr.
int sweep_main(const SweepOptions& opts);

}  // namespace flockbox
