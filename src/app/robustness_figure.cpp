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
      for (const std::string& filt : filters) {
        render::Series mid, lo, hi;
        mid.label = filt;
        mid.markers = true;
        mid.width = 2.0f;
        mid.color = lo.color = hi.color = render::categorical(color++);
        lo.dashed = hi.dashed = true;
        lo.width = hi.width = 1.0f;
        for (const LevelPoint& q : robustness_points(rows, levels, axes[a], filt, which)) {
          const WilsonInterval ci = wilson_interval(q.count, q.runs);
          mid.xs.push_back(q.level);
          mid.ys.push_back(static_cast<double>(q.count) / static_cast<double>(q.runs));
          lo.xs.push_back(q.level);
          lo.ys.push_back(ci.lo);
          hi.xs.push_back(q.level);
          hi.ys.push_back(ci.hi);
        }
        p.series.push_back(mid);
        p.series.push_back(lo);
        p.series.push_back(hi);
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
