#pragma once
// One simulation as the Python API drives it: the C++ Simulation plus what a Python session adds
// around the step loop — an optional trace (the CLI's TraceRecorder, so the hash matches
// `flockbox run`), trails for render(), a per-call nominal override — and flat array exports.
// No pybind11 here: BatchSimulation runs these on worker threads without the GIL.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>

#include <nlohmann/json.hpp>

#include "render/image.hpp"
#include "scenario/reachability.hpp"
#include "scenario/scenario.hpp"
#include "sim/simulation.hpp"

namespace flockbox {
class TraceRecorder;
class StagedFolder;
namespace render { class Renderer; }
namespace viz {
class FrameMaker;
struct RecordedStep;
}  // namespace viz
}  // namespace flockbox

namespace flockbox::python {

class SimHandle {
 public:
  /// trace_dir: make it a run folder as `flockbox run` does, under the same folder rule (RunFolderError for a
  /// folder that is not a run's or holds a user's file): built beside it (scenario.resolved.json now, the trace
  /// rows while stepping) and swapped in, with summary.json, by finish_trace(); until then a run already there
  /// stays whole. The trace finishes by itself at the horizon and when the handle is destroyed.
  /// trails: keep every step's positions for render() (n x steps memory).
  SimHandle(const Scenario& scenario, std::optional<std::filesystem::path> trace_dir, bool trails);
  ~SimHandle();

  /// k steps. nominal (n x 2 row-major v m/s, ω rad/s), if non-empty, replaces the paper's laws in each;
  /// else controller, if set, is asked for it in each step (after the laws, before the filter).
  void step(long k, std::span<const double> nominal = {}, const Simulation::NominalOverride& controller = {});

  const Simulation& sim() const { return *sim_; }
  int n() const { return sim_->scenario().n; }
  long steps_done() const { return sim_->steps_done(); }
  /// Directed edges of the last step (i's view of j).
  int edge_count() const;

  // Exports into caller-owned memory. Current state: the bodies now (before the first step: the
  // initial state); ∇J is the field's, noise-free, at those positions.
  void positions(double* out) const;         ///< (n x 2) m
  void headings(double* out) const;          ///< (n) rad
  void speeds(double* out) const;            ///< (n) m/s
  void gradients(double* out) const;         ///< (n x 2) signal/m
  // The last step's decisions.
  void nominal_commands(double* out) const;  ///< (n x 2) v_nom m/s, ω_nom rad/s
  void nominal_accel(double* out) const;     ///< (n) a_nom = k_a (v_nom − v), m/s²
  void filtered_commands(double* out) const; ///< (n x 2) a_cmd m/s², ω_cmd rad/s
  void filter_status(std::int32_t* out) const;  ///< (n) QpStatus
  void filter_active(std::int32_t* out) const;  ///< (n) binding rows
  void filter_slack(double* out) const;         ///< (n) largest row violation the filter allowed (dcbf's slack)
  void certificate(bool* out) const;            ///< (n) certificate_holds (safety/filter_types.hpp)
  /// The largest filter_slack of any agent and step so far (0: no row was relaxed).
  double max_slack() const { return max_slack_; }
  void edges(std::int32_t* ij, double* mu, double* h) const;  ///< (E x 2), (E), (E)
  /// (E) per directed edge: μ_ij from the true ∇J at both sensed-time positions (no noise, no delay).
  void true_mu(double* out) const;
  /// (E) per directed edge: steps since j broadcast the message i used (0 fresh; -1 nothing arrived yet).
  void message_ages(std::int32_t* out) const;

  /// summary.json of the run so far (trace_hash once finish_trace() ran, else "").
  nlohmann::json summary();
  /// Records the last step if the trace has not, renames the trace files into place, writes
  /// summary.json, swaps the folder in and returns the trace hash as 16 hex digits (its trace_hash); once
  /// finished (also by itself at the horizon), returns the same hash again. Throws without a trace_dir.
  std::string finish_trace();
  bool has_trace() const { return rec_ != nullptr || !trace_hash_.empty(); }

  /// The frame `flockbox run --frames` draws for the last step (RGBA8, width x height px); before the
  /// first step, the initial state (no edges, no commands yet).
  render::Image render(int width, int height, const std::string& title);

 private:
  viz::RecordedStep initial_step() const;
  std::unique_ptr<Simulation> sim_;
  std::filesystem::path run_dir_;  // the staging folder while tracing, then the run folder
  std::unique_ptr<StagedFolder> staged_;
  std::unique_ptr<TraceRecorder> rec_;
  long last_recorded_ = -1;
  std::string trace_hash_;
  std::unique_ptr<viz::FrameMaker> maker_;
  bool trails_;
  double wall_seconds_ = 0.0;
  double max_slack_ = 0.0;
  // The reachability and reference-run stages of summary(), computed on its first call.
  struct Reference {
    Reachability reach;
    double leader_alone_time = -1.0;
  };
  std::optional<Reference> reference_;
};

/// Renderers are costly (GL context, font atlas): one per size, kept for the process.
render::Renderer& cached_renderer(int width, int height);

}  // namespace flockbox::python
