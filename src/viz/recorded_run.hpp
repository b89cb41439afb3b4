#pragma once
// A finished (or live) run as plain arrays, read back from a run folder's trace: the input of
// `flockbox render`, final.png and the plots.
#include <filesystem>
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

/// Reads <dir>/scenario.resolved.json and <dir>/trace/*.csv. Throws std::runtime_error naming the
/// missing or malformed file.
RecordedRun load_recorded_run(const std::filesystem::path& dir);

}  // namespace flockbox::viz
