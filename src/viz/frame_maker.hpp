#pragma once
// Turns recorded (or live) steps into render::FrameData: agents at their true radius, trails,
// edges (CBF-active ones highlighted), headings, gradient-difference arrows, obstacles, the source
// and the field's heat map. The only place where simulation data meets the renderer.
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "render/frame.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"
#include "sim/sim_data.hpp"
#include "viz/recorded_run.hpp"

namespace flockbox {
class SignalField;
}

namespace flockbox::viz {

/// Scenario key "render" (all optional): {"heatmap": bool, "contours": bool, "camera": [xmin, ymin,
/// xmax, ymax] (m), "trail_steps": int, "gradient_arrows": bool, "gradient_scale": m per unit}.
struct FrameOptions {
  int width = 800, height = 800;
  bool heatmap = true;
  bool contours = true;
  bool gradient_arrows = true;
  double gradient_scale = 0.0;          ///< 0 = auto (longest arrow ≈ 8 % of the view)
  std::optional<render::Rect> camera;   ///< unset = fit
  int trail_steps = 100000;             ///< recorded steps kept in trails
};

/// Copies the scenario's "render" block (RenderSpec, validated at load) into `opt`.
void read_render_options(const Scenario& s, FrameOptions& opt);

/// The recorded form of one live step (so live frames and re-rendered frames share one path).
RecordedStep step_of(const SimData& data);

class FrameMaker {
 public:
  FrameMaker(const Scenario& scenario, FrameOptions options);
  ~FrameMaker();
  /// Appends the step's positions to the trails.
  void push(const RecordedStep& step);
  /// Fixes the camera to fit these steps (trajectories) plus obstacles and source.
  void fit_camera(const std::vector<RecordedStep>& steps);
  /// The same from the bounding box (lo, hi) of every recorded position (a streamed run); none: no positions.
  void fit_camera(const std::optional<std::pair<Vec2, Vec2>>& positions);
  render::FrameData frame(const RecordedStep& step, const std::string& title = "") const;
  /// Renders the frame (RGBA8); width/height 0 = the options' size.
  render::Image image(const RecordedStep& step, render::Renderer& renderer, const std::string& title = "",
                      int width = 0, int height = 0) const;
  /// Renders and writes a PNG with metadata (scenario, seed, step, t, version) atomically.
  void write(const RecordedStep& step, const std::filesystem::path& path, render::Renderer& renderer,
             const std::string& title = "") const;
  render::PngMetadata metadata(const RecordedStep& step) const;
  const FrameOptions& options() const { return opt_; }

 private:
  const Scenario& s_;
  FrameOptions opt_;
  std::unique_ptr<SignalField> field_;
  // (n x k) trail i is trails_[i][trail_start_[i]..]: dropping the oldest point is an index step, the
  // storage is compacted once it holds twice the kept length (erase(begin) per step was quadratic).
  std::vector<std::vector<Vec2>> trails_;
  std::vector<std::size_t> trail_start_;
  std::vector<Vec2> initial_;
  render::Rect camera_;
  // Heat maps (caches): over the camera rect (frame()) and over the last fitted view drawn (image()).
  mutable std::optional<render::FieldGrid> camera_grid_, view_grid_;
  mutable std::optional<Vec2> legend_hint_, scale_bar_hint_;  // last frame's overlay corners (px)
  std::optional<render::FieldGrid> sample_field(const render::Rect& rect) const;  // none with the heat map off
  const std::optional<render::FieldGrid>& grid_for(const render::Rect& rect, std::optional<render::FieldGrid>& cache) const;
};

}  // namespace flockbox::viz
