#pragma once
// Run one scenario to a run folder. The same entry point serves `flockbox run`, the paper
// reproduction and sweeps.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

namespace flockbox {

struct RunOptions {
  std::filesystem::path out_dir;          ///< run folder (created; written atomically file by file)
  std::optional<unsigned long long> seed; ///< overrides the scenario's seed
  std::optional<long> steps;              ///< overrides the scenario's step count
  bool write_trace = true;                ///< trace/agents.csv and trace/edges.csv
  bool progress = false;                  ///< progress bar / lines on stderr
  std::string source_label;               ///< scenario file name, for messages and PNG metadata
};

/// Validates the scenario (throws flockbox::ScenarioError with key, value and rule on bad input),
/// simulates it and writes the run folder. Returns the summary (also written as summary.json).
nlohmann::json run_scenario(const nlohmann::json& scenario, const RunOptions& options);

}  // namespace flockbox
