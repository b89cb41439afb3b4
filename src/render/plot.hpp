#pragma once
// Paper-style time-series panels built as Scenes (rendered by Renderer).
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "render/scene.hpp"

namespace flockbox::render {

struct Series {
  std::string label;           ///< empty → not in the legend
  std::optional<Color> color;  ///< unset → categorical(index)
  std::vector<double> xs, ys;  ///< same length; NaN breaks the line
  bool dashed = false;
  float width = 1.5f;  ///< px
  bool markers = false;    ///< a disc at every data point (sparse data such as sweep cells)
  float marker_px = 3.5f;  ///< marker radius, px
};

/// A shaded band between two curves (e.g. a confidence interval), drawn under the series; it does not set
/// the data extent (draw it with the series it surrounds). Points with a non-finite value break it.
struct Band {
  std::vector<double> xs, lo, hi;  ///< same length
  Color color{0, 0, 0, 255};
  float opacity = 0.18f;  ///< (0, 1]: the fill's alpha is color.a × opacity
};

/// Horizontal reference line (e.g. a safety distance), shown in the legend if labelled.
struct HLine {
  double y = 0.0;
  std::string label;
  Color color{110, 110, 110, 255};
  bool dashed = true;
};

struct PlotSpec {
  std::string title;
  std::string x_label;  ///< with units, e.g. "t [s]"
  std::string y_label;  ///< with units, e.g. "min distance [m]"
  std::vector<Series> series;
  std::vector<Band> bands;
  std::vector<HLine> hlines;
  bool log_y = false;                             ///< non-positive values are dropped
  std::optional<std::pair<double, double>> x_range;  ///< unset → data extent
  std::optional<std::pair<double, double>> y_range;  ///< unset → data extent (and hlines) + 5 % padding
  int legend_max_entries = 10;  ///< more labelled series → one entry "<legend_group> (N)" with a colour scale
  std::string legend_group = "series";  ///< what the series are, plural: "edges", "followers", …
  bool legend = true;
  std::string panel;  ///< panel tag drawn top left, e.g. "(a)"; build_figure fills "(a)", "(b)", … when empty
};

struct PlotStyle {
  float font_px = 0.0f;  ///< 0 → scales with panel height (10..16 px)
  Color axis{0, 0, 0, 255};
  Color grid{225, 225, 225, 255};
  Color background{255, 255, 255, 255};
  float tick_px = 5.0f;
};
PlotStyle DefaultPlotStyle();

/// Step 1, 2 or 5 × 10^k giving about `target` intervals over [lo, hi].
double nice_step(double lo, double hi, int target = 6);
/// Multiples of nice_step inside [lo, hi] (first tick < lo + step, last > hi - step).
std::vector<double> nice_ticks(double lo, double hi, int target = 6);
/// Tick label with as many decimals as the step needs ("0.25", "1500", "1e-06").
std::string format_tick(double value, double step);

/// Appends one panel to `scene` inside pixel rect `area`.
void append_plot(Scene& scene, const PlotSpec& spec, const Rect& area, const PlotStyle& style = DefaultPlotStyle());
Scene build_plot_scene(const PlotSpec& spec, int width, int height);
/// "(a)" … "(z)", "(aa)" …: the tag of panel `index` (0-based).
std::string panel_tag(std::size_t index);
/// Grid of panels, row-major, `cols` per row; panels without a tag get "(a)", "(b)", … (more than one panel).
Scene build_figure(std::span<const PlotSpec> panels, int cols, int width, int height);

}  // namespace flockbox::render
