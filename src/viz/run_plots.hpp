#pragma once
// Paper-style time-series panels of one run, written to <run>/plots/*.png.
#include <filesystem>
#include <string>
#include <vector>

#include "render/plot.hpp"
#include "render/renderer.hpp"
#include "viz/recorded_run.hpp"
#include "viz/run_series.hpp"

namespace flockbox::viz {

/// The panels as specs (also used by the paper reproduction to lay out figures), from streamed series
/// (RunSeries) or from a run read back whole (the same panels).
render::PlotSpec plot_flocking_error(const RunSeries& run);
render::PlotSpec plot_e_io(const RunSeries& run);
render::PlotSpec plot_offset_error(const RunSeries& run);      ///< μ_i − μ_io (Fig. 3c)
render::PlotSpec plot_offset_error_sum(const RunSeries& run);  ///< Σ|μ_i − μ_io| (Fig. 3d)
render::PlotSpec plot_mu_tilde(const RunSeries& run);          ///< ‖μ̃_i‖ (Fig. 6e)
render::PlotSpec plot_mu_ij(const RunSeries& run);
render::PlotSpec plot_h_ij(const RunSeries& run);
render::PlotSpec plot_gamma(const RunSeries& run);
render::PlotSpec plot_accel(const RunSeries& run);
render::PlotSpec plot_omega(const RunSeries& run);
render::PlotSpec plot_leader_distance(const RunSeries& run);
render::PlotSpec plot_connectivity(const RunSeries& run);      ///< components and λ₂

render::PlotSpec plot_flocking_error(const RecordedRun& run);
render::PlotSpec plot_e_io(const RecordedRun& run);
render::PlotSpec plot_offset_error(const RecordedRun& run);
render::PlotSpec plot_offset_error_sum(const RecordedRun& run);
render::PlotSpec plot_mu_tilde(const RecordedRun& run);
render::PlotSpec plot_mu_ij(const RecordedRun& run);
render::PlotSpec plot_h_ij(const RecordedRun& run);
render::PlotSpec plot_gamma(const RecordedRun& run);
render::PlotSpec plot_accel(const RecordedRun& run);
render::PlotSpec plot_omega(const RecordedRun& run);
render::PlotSpec plot_leader_distance(const RecordedRun& run);
render::PlotSpec plot_connectivity(const RecordedRun& run);

/// Writes every applicable panel to `dir` (created). Returns the file names written.
std::vector<std::string> write_run_plots(const RunSeries& run, const std::filesystem::path& dir,
                                         render::Renderer& renderer, int width = 800, int height = 600);
std::vector<std::string> write_run_plots(const RecordedRun& run, const std::filesystem::path& dir,
                                         render::Renderer& renderer, int width = 800, int height = 600);

}  // namespace flockbox::viz
