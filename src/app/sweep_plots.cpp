#include "app/sweep_plots.hpp"

#include <algorithm>
#include <fstream>
#include <map>

#include "app/sweep_runner.hpp"
#include "app/sweep_spec.hpp"
#include "app/sweep_stats.hpp"
#include "render/colormap.hpp"
#include "render/plot.hpp"
#include "render/png_writer.hpp"
#include "render/renderer.hpp"

namespace flockbox {

std::vector<std::string> write_sweep_plots(const std::filesystem::path& out) {
  std::ifstream in(out / "sweep.json");
  if (!in) return {};
  const SweepSpec spec = plan_from_json(nlohmann::json::parse(in));
  const auto cells = load_sweep_aggregates(out);
  int xa = -1;
  for (size_t a = 0; a < spec.axes.size() && xa < 0; ++a) {
    bool numeric = spec.axes[a].values.size() > 1;
    for (const auto& v : spec.axes[a].values) numeric = numeric && v.is_number();
    if (numeric) xa = static_cast<int>(a);
  }
  if (xa < 0 || cells.empty()) return {};
  // Group cells by the values of the other axes.
  std::map<std::string, std::vector<const CellAggregate*>> groups;
  for (const auto& c : cells) {
    std::string key;
    for (size_t a = 0; a < spec.axes.size(); ++a)
      if (static_cast<int>(a) != xa)
        key += (key.empty() ? "" : ", ") + spec.axes[a].name + "=" + format_axis_value(c.axis_values[a]);
    groups[key.empty() ? "all" : key].push_back(&c);
  }
  render::Renderer renderer;
  std::filesystem::create_directories(out / "plots");
  std::vector<std::string> written;
  for (int which = 0; which < 2; ++which) {
    render::PlotSpec p;
    p.title = std::string(which == 0 ? "Success rate" : "Collision rate") + " vs " + spec.axes[xa].name +
              " (95 % Wilson interval dashed)";
    p.x_label = spec.axes[xa].key;
    p.y_label = which == 0 ? "success rate" : "agent-agent collision rate";
    // Padded so a rate of exactly 0 or 1 (flockbox's 0 % collisions) is a visible line off the axes.
    p.y_range = std::make_pair(-0.08, 1.08);
    {  // and the first and last cells' markers sit inside the axes, not on them
      double xlo = 1e300, xhi = -1e300;
      for (const auto& c : cells) {
        const double x = c.axis_values[static_cast<size_t>(xa)].get<double>();
        xlo = std::min(xlo, x);
        xhi = std::max(xhi, x);
      }
      const double pad = 0.04 * std::max(xhi - xlo, 1e-12);
      p.x_range = std::make_pair(xlo - pad, xhi + pad);
    }
    int color = 0;
    for (const auto& [label, members] : groups) {
      render::Series mid, lo, hi;
      mid.label = label;
      mid.markers = true;  // one marker per sweep cell: the line only joins measured points
      mid.width = 2.0f;
      mid.color = lo.color = hi.color = render::categorical(color++);
      lo.dashed = hi.dashed = true;
      lo.width = hi.width = 1.0f;
      for (const CellAggregate* c : members) {
        const double x = c->axis_values[static_cast<size_t>(xa)].get<double>();
        const double rate = which == 0 ? c->success_rate : c->collision_rate;
        const WilsonInterval ci = which == 0 ? c->success_ci : c->collision_ci;
        mid.xs.push_back(x);
        mid.ys.push_back(rate);
        lo.xs.push_back(x);
        lo.ys.push_back(ci.lo);
        hi.xs.push_back(x);
        hi.ys.push_back(ci.hi);
      }
      p.series.push_back(mid);
      p.series.push_back(lo);
      p.series.push_back(hi);
    }
    const std::string name = which == 0 ? "success_rate.png" : "collision_rate.png";
    render::write_png((out / "plots" / name).string(), renderer.render(render::build_plot_scene(p, 900, 600)),
                      {{"Software", std::string("flockbox ") + FLOCKBOX_VERSION}, {"flockbox.sweep", spec.name}});
    written.push_back(name);
  }
  return written;
}

}  // namespace flockbox
