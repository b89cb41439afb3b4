#pragma once
// Run one scenario to a run folder. The same entry point serves `flockbox run`, the paper
// reproduction and sweeps.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flockbox {

class Simulation;

struct RunOptions {
  std::filesystem::path out_dir;          ///< run folder (created; written atomically file by file)
  std::optional<unsigned long long> seed; ///< overrides the scenario's seed
  std::optional<long> steps;              ///< overrides the scenario's step count
  bool write_trace = true;                ///< trace/agents.csv and trace/edges.csv
  bool progress = false;                  ///< progress bar / lines on stderr
  std::string source_label;               ///< scenario file name, for messages and PNG metadata
  std::vector<std::string> overrides;     ///< `key.sub=value` assignments applied before validation
  /// Called after every step (e.g. to render frames); `last` on the final step.
  std::function<void(const Simulation&, bool last)> observer;
  /// Called once the run folder is final (summary written), e.g. for final.png and plots.
  std::function<void(const Simulation&, const std::filesystem::path& run_dir)> on_finished;
};

/// Validates the scenario (throws flockbox::ScenarioError with key, value and rule on bad input),
/// simulates it and writes the run folder. Returns the summary (also written as summary.json).
nlohmann::json run_scenario(const nlohmann::json& scenario, const RunOptions& options);

}  // namespace flockbox
