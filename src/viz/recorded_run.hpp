#pragma once
// A finished (or live) run as plain arrays, read back from a run folder's trace: the input of
// `flockbox render`, final.png and the plots.
#include <filesystem>
#include <memory>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "core/math_types.hpp"
#include "scenario/scenario.hpp"

namespace flockbox::viz {

/// One recorded step.
struct RecordedStep {
  long step = 0;
  double t = 0.0;
  // (n) per agent
  std::vector<Vec2> p;
  std::vector<double> theta, v, a_cmd, omega_cmd, flock_err, min_h, e_io, mu_io, mu_i;
  std::vector<Vec2> grad_diff, mu_tilde;
  // directed edges (i's view of j)
  struct Edge {
    int i, j;
    double mu, d, h, gamma;
    bool active;
  };
  std::vector<Edge> edges;
};

struct RecordedRun {
  Scenario scenario;                 ///< reloaded from scenario.resolved.json
  std::vector<RecordedStep> steps;   ///< recorded rows, in order
  std::filesystem::path dir;
};

/// Streams a run folder's recorded steps in order, one at a time: the memory of one step, whatever the
/// length of the run (the plots and frames of a 10 000-agent run read it this way). Throws
/// std::runtime_error naming the missing or malformed file.
class RecordedStepReader {
 public:
  /// Reads <dir>/scenario.resolved.json and opens <dir>/trace/agents.csv and edges.csv, or trace/trace.h5.
  explicit RecordedStepReader(const std::filesystem::path& dir);
  ~RecordedStepReader();
  RecordedStepReader(const RecordedStepReader&) = delete;
  RecordedStepReader& operator=(const RecordedStepReader&) = delete;
  const Scenario& scenario() const { return scenario_; }
  /// The next recorded step (agents and its directed edges); false after the last.
  bool next(RecordedStep& step);

 private:
  struct Files;
  Scenario scenario_;
  std::unique_ptr<Files> files_;
};

/// What a first pass over the whole trace tells: the bounding box (lo, hi) of every recorded position, for
/// the camera, and the last recorded step (-1 if none).
struct RecordedExtent {
  std::optional<std::pair<Vec2, Vec2>> box;
  long last_step = -1;
};
/// The same from a cheap pass over the agents table (only x, y and step are parsed), for a trace this process
/// has just written (the end of `flockbox run`); a trace from disk is read with check_recorded_trace.
RecordedExtent read_recorded_extent(const std::filesystem::path& dir);
/// Reads every recorded step as RecordedStepReader does, so that a trace that would fail halfway through a
/// render (a row missing or out of order, a cut file, an edge of a step agents.csv lacks) fails here, before
/// anything is drawn or written. Throws std::runtime_error naming the file (and the step).
RecordedExtent check_recorded_trace(const std::filesystem::path& dir);

/// Reads <dir>/scenario.resolved.json and <dir>/trace/ (either format) whole (small runs and tests; the run's
/// outputs stream with RecordedStepReader). Throws std::runtime_error naming the missing or malformed file.
RecordedRun load_recorded_run(const std::filesystem::path& dir);

}  // namespace flockbox::viz
