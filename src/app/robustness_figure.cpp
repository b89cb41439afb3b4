#include "app/robustness_figure.hpp"

#include <algorithm>
#include <map>

#include "app/sweep_stats.hpp"
#include "render/colormap.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"

namespace flockbox {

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
        // (level, row) of this filter on this axis, by level.
        std::vector<std::pair<double, const ScorecardRow*>> pts;
        for (const FamilyLevel& l : levels) {
          if (l.axis != axes[a]) continue;
          for (const ScorecardRow& r : rows)
            if (r.family == l.family && r.filter == filt && r.scored() > 0) pts.emplace_back(l.value, &r);
        }
        std::sort(pts.begin(), pts.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        render::Series mid, lo, hi;
        mid.label = filt;
        mid.markers = true;
        mid.width = 2.0f;
        mid.color = lo.color = hi.color = render::categorical(color++);
        lo.dashed = hi.dashed = true;
        lo.width = hi.width = 1.0f;
        for (const auto& [x, r] : pts) {
          const long n = r->scored();
          const long k = which == 0 ? r->success : r->violated;
          const WilsonInterval ci = wilson_interval(k, n);
          mid.xs.push_back(x);
          mid.ys.push_back(static_cast<double>(k) / static_cast<double>(n));
          lo.xs.push_back(x);
          lo.ys.push_back(ci.lo);
          hi.xs.push_back(x);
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
