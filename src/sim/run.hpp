#pragma once
// Run one scenario to a run folder. The same entry point serves `flockbox run`, the paper
// reproduction and sweeps.
#include <filesystem>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/run_summary.hpp"

namespace flockbox {

class Simulation;
struct Scenario;

struct RunOptions {
  /// Run folder. Built in a sibling temporary folder and swapped in only when complete (summary.json
  /// written), so an existing run there survives any failure of this one (io/staged_folder.hpp). An
  /// existing non-empty folder that is not a run folder is refused (RunFolderError).
  std::filesystem::path out_dir;
  std::optional<unsigned long long> seed; ///< overrides the scenario's seed
  std::optional<long> steps;              ///< overrides the scenario's step count
  bool write_trace = true;                ///< trace/agents.csv and trace/edges.csv
  int threads = 1;                        ///< Simulation::set_threads (the trace does not depend on it)
  bool progress = false;                  ///< progress bar / lines on stderr
  std::string source_label;               ///< scenario file name, for messages and PNG metadata
  std::vector<std::string> overrides;     ///< `key.sub=value` assignments applied before validation
  /// Called once before the first step with the folder being written (the staging folder that
  /// becomes out_dir at the end): observers that write files (frames) write there.
  std::function<void(const std::filesystem::path& work_dir)> on_started;
  /// Called after every step (e.g. to render frames); `last` on the final step.
  std::function<void(const Simulation&, bool last)> observer;
  /// Called after the last step, before summary.json, with the folder being written (e.g. for
  /// final.png and plots, read back from the finished trace; the Simulation is gone by then);
  /// `finishing_label` names what it writes for the progress line.
  std::function<void(const std::filesystem::path& run_dir)> on_finished;
  std::string finishing_label;
};

/// out_dir exists and is not a run folder (a file, or a non-empty folder without summary.json and
/// scenario.resolved.json): replacing it could destroy someone's files.
class RunFolderError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The one folder rule of every command and of Python's traced Simulation (docs/outputs.md): `out` may be
/// replaced when it does not exist, is empty, or is a finished run folder holding only what runs and renders
/// write (of the kind they write). Throws RunFolderError naming the folder and the entry otherwise.
void check_run_folder_replaceable(const std::filesystem::path& out);

/// A finished run folder: it has summary.json.
bool is_finished_run_folder(const std::filesystem::path& dir);

/// Recovers `dir` after a crash in the middle of swapping a run in (see io/staged_folder.hpp).
/// Returns one line saying what it did, or "".
std::string recover_run_folder(const std::filesystem::path& dir);

/// Validates the scenario (throws flockbox::ScenarioError with key, value and rule on bad input),
/// simulates it and writes the run folder. Returns the summary (also written as summary.json). The stages:
/// load, resolve, reachability, main simulation, reference simulation (the leader alone), judge, write.
/// SIGINT/SIGTERM stop the run at a step boundary: the temporary folder is removed, out_dir is left
/// as it was and flockbox::Interrupted is thrown (sim/interrupt.hpp).
RunSummary run_scenario(const nlohmann::json& scenario, const RunOptions& options);
/// The same for a scenario already loaded (options.seed, steps and overrides are not applied again):
/// a caller that needed the scenario first (e.g. for its name) does not load it twice.
RunSummary run_scenario(const Scenario& scenario, const RunOptions& options);

}  // namespace flockbox
