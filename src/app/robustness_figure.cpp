#include "app/robustness_figure.hpp"

#include <algorithm>
#include <map>

#include "app/sweep_stats.hpp"
#include "render/colormap.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"

namespace flockbox {

std::vector<LevelPoint> robustness_points(const std::vector<ScorecardRow>& rows, const std::vector<FamilyLevel>& levels,
                                          const std::string& axis, const std::string& filter, int which) {
  std::map<double, LevelPoint> by_level;
  for (const FamilyLevel& l : levels) {
    if (l.axis != axis) continue;
    for (const ScorecardRow& r : rows) {
      if (r.family != l.family || r.filter != filter || r.scored() <= 0) continue;
      LevelPoint& p = by_level[l.value];
      p.level = l.value;
      p.runs += r.scored();
      p.count += which == 0 ? r.success : r.violated;
    }
  }
  std::vector<LevelPoint> out;
  for (const auto& [level, p] : by_level) out.push_back(p);
  return out;
}

std::string write_robustness_figure(const std::filesystem::path& out, const std::vector<ScorecardRow>& rows,
                                    const std::vector<FamilyLevel>& levels) {
  std::vector<std::string> axes, filters;
  for (const FamilyLevel& l : levels)
    if (std::find(axes.begin(), axes.end(), l.axis) == axes.end()) axes.push_back(l.axis);
  for (const ScorecardRow& r : rows)
    if (r.family != "all" && std::find(filters.begin(), filters.end(), r.filter) == filters.end()) filters.push_back(r.filter);
  if (axes.empty() || filters.empty()) return {};
  std::vector<render::PlotSpec> panels(2 * axes.size());
  for (std::size_t a = 0; a < axes.size(); ++a) {
    for (int which = 0; which < 2; ++which) {
      render::PlotSpec& p = panels[static_cast<std::size_t>(which) * axes.size() + a];
      p.title = which == 0 ? "mission success rate" : "violation rate (true state)";
      p.x_label = axes[a];
      p.y_label = which == 0 ? "success rate" : "runs with a violation";
      p.y_range = std::make_pair(-0.05, 1.05);
      p.legend = which == 0 && a == 0;
      int color = 0;
      // Coinciding series (several filters at 0 or 1) stay visible: each filter's points are dodged by a
      // small fraction of the axis span, and its 95 % Wilson interval is a shaded band, not two more lines.
      double lo_x = 0.0, hi_x = 0.0;
      for (const FamilyLevel& l : levels)
        if (l.axis == axes[a]) lo_x = std::min(lo_x, l.value), hi_x = std::max(hi_x, l.value);
      const double dodge = 0.012 * std::max(hi_x - lo_x, 1e-9);
      for (std::size_t f = 0; f < filters.size(); ++f) {
        const double dx = (static_cast<double>(f) - 0.5 * static_cast<double>(filters.size() - 1)) * dodge;
        render::Series mid;
        render::Band band;
        mid.label = filters[f];
        mid.markers = true;
        mid.width = 2.0f;
        mid.color = render::categorical(color++);
        band.color = *mid.color;
        band.opacity = 0.10f;  // five filters overlap: light enough that every line stays readable
        for (const LevelPoint& q : robustness_points(rows, levels, axes[a], filters[f], which)) {
          const WilsonInterval ci = wilson_interval(q.count, q.runs);
          mid.xs.push_back(q.level + dx);
          mid.ys.push_back(static_cast<double>(q.count) / static_cast<double>(q.runs));
          band.xs.push_back(q.level + dx);
          band.lo.push_back(ci.lo);
          band.hi.push_back(ci.hi);
        }
        p.series.push_back(mid);
        p.bands.push_back(band);
      }
    }
  }
  render::Renderer renderer;
  std::filesystem::create_directories(out / "plots");
  const int cols = static_cast<int>(axes.size());
  render::write_png((out / "plots" / "robustness.png").string(),
                    renderer.render(render::build_figure(panels, cols, 480 * cols, 760)),
                    {{"Software", std::string("flockbox ") + FLOCKBOX_VERSION}});
  return "robustness.png";
}

}  // namespace flockbox
