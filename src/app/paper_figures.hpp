#pragma once
// The paper reproduction (docs/paper-reproduction.md): in-memory traces of the six paper scenarios,
// the measured quantities behind each claim of Section sec:simulation, the figure panels (PNG) and
// the claims table of REPORT.md. Shared by `flockbox reproduce` and tests/app/test_paper_claims.cpp.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "graph/edge.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_summary.hpp"
#include "sim/sim_data.hpp"

namespace flockbox {

class Simulation;

namespace paper {

/// One recorded step: agents, directed edges (both directions) and the undirected graph.
struct Sample {
  long step = 0;
  double t = 0.0;                  ///< s
  std::vector<AgentData> agents;   ///< (n)
  std::vector<EdgeData> directed;  ///< (2·|graph|)
  std::vector<Edge> graph;         ///< undirected, sorted
};

struct Trace {
  Scenario scenario;             ///< the resolved model (constants, initial state)
  std::vector<Sample> samples;   ///< every `every`-th step and the last one
  std::optional<RunSummary> summary;  ///< summary.json of the run (make_summary); none before it ends
};

/// Observer for RunOptions::observer: records into `trace` every `every` steps (and the last).
std::function<void(const Simulation&, bool)> trace_observer(Trace& trace, int every);

/// Loads `doc` with `overrides` (`key=value`), simulates it in process (no files) and records.
Trace simulate(const nlohmann::json& doc, const std::vector<std::string>& overrides = {}, int every = 1,
               const std::string& label = "<paper>");

/// Reads a scenario file of assets/scenarios/paper/ (path relative to the source tree or absolute).
nlohmann::json read_paper_scenario(const std::filesystem::path& path);

/// Life of one undirected edge over the recorded samples.
struct EdgeLife {
  Edge e{0, 0};
  bool initial = false;     ///< present at t = 0
  double first_seen = -1.0; ///< s
  double first_break = -1.0;///< first t it is absent after being present (−1: never)
  bool present_at_end = false;
};

/// Everything the claims tables and tests use, measured from a trace.
struct Metrics {
  double t_final = 0.0;
  // Edges (over all samples, undirected edges; μ is in gradient space).
  double min_mu = 1e300, max_mu = 0.0;
  double min_h = 1e300;          ///< over directed edges of all samples (ZCBF; evaluated also with the filter off)
  double min_gamma = 1e300, max_gamma = 0.0;
  long steps_mu_le_dr = 0;       ///< samples with some edge μ ≤ d_r
  long steps_h_le_0 = 0;         ///< samples with some edge h ≤ 0
  std::vector<EdgeLife> edges;   ///< every edge that ever existed
  int initial_edge_count = 0, initial_edges_broken = 0;
  int new_edges = 0, new_edges_broken = 0;
  bool initially_connected = true, initially_complete = false, always_connected = true;
  // Commands versus the admissible box (samples with the filter on).
  double max_a_violation = 0.0, max_omega_violation = 0.0;  ///< how far outside [a_min, a_max], [ω_min, ω_max]
  double max_abs_a = 0.0, max_abs_omega = 0.0;
  // Leader.
  double leader_initial_distance = 0.0, leader_final_distance = 0.0;
  double time_to_source = -1.0;  ///< first t within metrics.source_tolerance
  // Followers at the end of the run.
  double final_max_etilde = 0.0, final_min_etilde = 0.0;  ///< ‖ẽ_i‖
  double final_max_abs_eio = 0.0, final_max_flock_err = 0.0;
  double final_max_abs_omega_cmd = 0.0, final_max_abs_v = 0.0;  ///< followers
  double final_max_heading_misalignment = 0.0;  ///< rad, |∠(o_i, μ̃_i)| (orientation-based law)
  double initial_max_flock_err = 0.0;
  // Orientation-free law (Fig. 3): fitted decay rate of |e_io| and the offset measurement error.
  std::vector<double> eio_rate;                 ///< (followers) −d ln|e_io|/dt, least squares
  double min_sum_offset_error = 0.0;            ///< min over t of Σ_i |μ_i − μ_io|
  double max_sum_offset_error = 0.0;
  // Contacts (Box2D bodies).
  long contacts = 0;
  double min_surface_gap = 0.0;  ///< m
};

/// `fit_until`: the e_io fit uses samples with t ≤ fit_until and |e_io| ≥ fit_floor.
Metrics measure(const Trace& trace, double fit_until = 1.5, double fit_floor = 1e-5);

/// The life of edge (i, j) (i < j), or nullptr when it never existed.
const EdgeLife* find_edge(const Metrics& m, int i, int j);

/// One row of a claims table.
struct ClaimRow {
  std::string claim;     ///< the paper's claim
  std::string measured;  ///< what flockbox measured
  bool holds = false;
  bool applicable = true;  ///< false: the claim does not apply to this filter (e.g. γ for flockbox's filter)
};
/// The claims of figure `fig` ("fig3" … "fig8") evaluated on one trace.
std::vector<ClaimRow> evaluate_claims(const std::string& fig, const Trace& trace, const Metrics& m);

/// Renders the panels of figure `fig` for `trace`: one PNG per panel in `panel_dir`
/// (a.png, b.png, …) and the composed figure at `figure_png`. Returns the panel file names.
std::vector<std::string> render_figure(const std::string& fig, const Trace& trace, const std::filesystem::path& panel_dir,
                                       const std::filesystem::path& figure_png);

}  // namespace paper
}  // namespace flockbox
