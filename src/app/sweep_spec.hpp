#pragma once
// Sweep specifications (assets/sweeps/*.json; keys in docs/sweeps.md): a base scenario, axes of
// dotted-key overrides and seeds. Cells are the cartesian product of the axes; runs are
// (cell, seed) pairs in a canonical order (cells in axis order, last axis fastest; then seeds).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace flockbox {

/// Stated limits (docs/sweeps.md): checked on the axis lengths before any cell is expanded.
inline constexpr std::size_t kMaxSweepCells = 100000;
inline constexpr std::size_t kMaxSweepRuns = 1000000;

struct SweepAxis {
  std::string key;                    ///< dotted key in the scenario, e.g. "safety.filter"
  std::string name;                   ///< short column name (last key part unless ambiguous)
  std::vector<nlohmann::json> values; ///< ≥ 1, distinct
};

struct SweepCell {
  int index = 0;
  std::string id;                     ///< "filter=paper,density=0.1" (or "base" without axes)
  std::string folder;                 ///< file-system safe and unique
  std::vector<nlohmann::json> values; ///< one per axis
};

struct SweepRun {
  long index = 0;       ///< canonical: cell.index * seeds.size() + seed_index
  int cell = 0;
  int seed_index = 0;
  std::uint64_t seed = 0;
  std::string folder;   ///< "runs/<cell folder>/<seed>" relative to the sweep output
};

struct SweepSpec {
  std::string name;
  std::string description;
  std::string source;             ///< spec file (messages)
  std::string base_label;         ///< base scenario file or "<inline>"
  nlohmann::json base;            ///< base scenario with "overrides" applied
  std::vector<SweepAxis> axes;    ///< in file order
  std::vector<std::uint64_t> seeds;
  long steps = 0;                 ///< > 0 overrides the scenario's step count ("steps" or "horizon")
  double timeout = 0.0;           ///< s per run, 0 = none
  bool keep_traces = false;       ///< write trace/*.csv in each run folder
  std::vector<SweepCell> cells;
  std::vector<SweepRun> runs;
  /// When set, the scenario document of a run (instead of cell_scenario): `flockbox eval` generates
  /// each run's scenario from a family and the seed. Called in the forked child.
  std::function<nlohmann::json(const SweepRun&)> scenario_of;
};

/// Parses and validates a spec; every problem throws std::invalid_argument naming the key, the value
/// and the rule. `source` is the spec file: a relative "base" path is tried against the working
/// directory first, then against the spec's folder. The base scenario (with overrides and steps) is
/// checked with validate_scenario(). Axis values themselves are only checked when their run loads.
SweepSpec parse_sweep_spec(const nlohmann::ordered_json& doc, const std::string& source = "<sweep>");
/// Reads a spec file (key order kept for the axes).
SweepSpec load_sweep_spec(const std::string& path);

/// The scenario document of one cell (base + the cell's axis values).
nlohmann::json cell_scenario(const SweepSpec& spec, const SweepCell& cell);

/// A value as it appears in ids and CSV cells: strings bare, numbers/bools/others as compact JSON.
std::string format_axis_value(const nlohmann::json& v);

/// The plan (name, axes, seeds, cells, runs) as JSON, written to <out>/sweep.json; plan_from_json
/// reads it back for `--merge` (base scenario not included).
nlohmann::json plan_to_json(const SweepSpec& spec);
SweepSpec plan_from_json(const nlohmann::json& plan);

}  // namespace flockbox
