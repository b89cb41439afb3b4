#pragma once
// `flockbox eval FAMILIES.json`: every family × seed × filter from the same generated scenario
// (scenario/scenario_family.hpp), run by the sweep machinery (fork isolation, --jobs, resume, MPI,
// --shard, --merge), scored by the mission (sim/mission.hpp). Output folder:
//   sweep.json, runs/family=<f>,filter=<k>/<seed>/{summary.json,result.json,...}
//   results.csv, scorecard.csv, scorecard.md, plots/{success_rate,violation_rate,time_ratio}.png, and for
//   families with robustness levels levels.json (kept for --merge) and plots/robustness.png
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "app/eval_scorecard.hpp"
#include "app/sweep_runner.hpp"
#include "scenario/scenario_family.hpp"

namespace flockbox {

struct EvalOptions {
  std::string families;          ///< family file; with merge, the output folder may be given here
  std::string filters;           ///< "off,paper,..." (any safety.filter the loader accepts); empty = the file's
  std::string seeds;             ///< "1-50", "1,4,9"; empty = the file's
  std::filesystem::path out;     ///< empty = renders/eval/<name>
  int jobs = 1;
  std::string shard;             ///< "i/N"
  bool merge = false;
  bool plots = true;
  bool progress = true;
  double timeout = -1.0;         ///< s per run; < 0 = none
};

/// The plan: axes family (values: names) and filter (key safety.filter), the seeds, and the generator.
SweepSpec eval_plan(const FamilySet& set, const std::vector<std::string>& filters, const std::vector<std::uint64_t>& seeds);

/// The scenario of one (family, seed, filter): family_scenario() with safety.filter set.
nlohmann::json eval_scenario(const FamilyDef& family, std::uint64_t seed, const std::string& filter);

/// Writes results.csv, scorecard.csv and scorecard.md (atomically); returns the scorecard rows.
std::vector<ScorecardRow> write_eval_tables(const SweepSpec& plan, const std::vector<RunRecord>& records,
                                            const std::filesystem::path& out);

/// plots/success_rate.png, violation_rate.png, time_ratio.png; returns the files written.
std::vector<std::string> write_eval_plots(const std::filesystem::path& out, const std::vector<ScorecardRow>& rows);

/// Validates the family file, filters and seeds before anything is written (exit 2 and one line on
/// bad input), runs, prints the scorecard. 0 ok, 1 runtime error, 2 bad input.
int eval_main(const EvalOptions& opts);

}  // namespace flockbox
