#include "viz/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "graph/edge.hpp"
#include "graph/graph_analysis.hpp"
#include "render/png_writer.hpp"
#include "scenario/field_factory.hpp"

namespace flockbox::viz {
namespace {

using render::HLine;
using render::PlotSpec;
using render::Series;

constexpr size_t kMaxEdgeSeries = 60;

std::vector<double> times(const RecordedRun& run) {
  std::vector<double> t;
  for (const auto& s : run.steps) t.push_back(s.t);
  return t;
}

// One series per follower (the leader has no flocking error), coloured by agent index.
template <class F>
PlotSpec per_agent(const RecordedRun& run, bool followers_only, F value) {
  PlotSpec p;
  p.x_label = "t [s]";
  p.legend_group = followers_only ? "followers" : "agents";
  const auto t = times(run);
  for (int i = 0; i < run.scenario.n; ++i) {
    if (followers_only && i == run.scenario.leader) continue;
    Series s;
    s.label = (i == run.scenario.leader ? "leader " : "agent ") + std::to_string(i);
    s.color = render::categorical(i);
    s.xs = t;
    for (const auto& st : run.steps) s.ys.push_back(value(st, i));
    p.series.push_back(std::move(s));
  }
  return p;
}

// One series per undirected edge (i < j), NaN while the edge does not exist. With many edges the
// panel shows the minimum and maximum over edges instead.
template <class F>
PlotSpec per_edge(const RecordedRun& run, F value, bool directed = false) {
  PlotSpec p;
  p.x_label = "t [s]";
  p.legend_group = directed ? "directed edges" : "edges";
  const auto t = times(run);
  std::map<std::pair<int, int>, std::vector<double>> by_edge;
  size_t k = 0;
  for (const auto& st : run.steps) {
    for (const auto& e : st.edges) {
      if (!directed && e.i > e.j) continue;
      auto& ys = by_edge[{e.i, e.j}];
      if (ys.empty()) ys.assign(run.steps.size(), std::nan(""));
      ys[k] = value(e);
    }
    ++k;
  }
  if (by_edge.size() <= kMaxEdgeSeries) {
    int c = 0;
    for (auto& [key, ys] : by_edge) {
      Series s;
      s.label = "edge (" + std::to_string(key.first) + "," + std::to_string(key.second) + ")";  // directed: i's view of j
      s.color = render::categorical(c++);
      s.xs = t;
      s.ys = std::move(ys);
      p.series.push_back(std::move(s));
    }
  } else {
    Series lo, hi;
    lo.label = "min over edges";
    hi.label = "max over edges";
    lo.color = render::rgba(30, 80, 230);
    hi.color = render::rgba(230, 90, 30);
    lo.xs = hi.xs = t;
    lo.ys.assign(t.size(), std::nan(""));
    hi.ys.assign(t.size(), std::nan(""));
    for (auto& [key, ys] : by_edge)
      for (size_t q = 0; q < ys.size(); ++q)
        if (!std::isnan(ys[q])) {
          lo.ys[q] = std::isnan(lo.ys[q]) ? ys[q] : std::min(lo.ys[q], ys[q]);
          hi.ys[q] = std::isnan(hi.ys[q]) ? ys[q] : std::max(hi.ys[q], ys[q]);
        }
    p.series = {lo, hi};
  }
  return p;
}

bool filtered(const RecordedRun& run) { return run.scenario.safety.filter != FilterKind::kOff; }

}  // namespace

PlotSpec plot_flocking_error(const RecordedRun& run) {
  const bool free = run.scenario.law == FlockingLaw::kOrientationFree;
  PlotSpec p = per_agent(run, true, [](const RecordedStep& s, int i) { return s.flock_err[static_cast<size_t>(i)]; });
  p.title = free ? "Flocking error |e_io|" : "Flocking error ||e~_i||";
  p.y_label = free ? "|e_io| [signal/m]" : "||e~_i|| [signal/m]";
  return p;
}

PlotSpec plot_e_io(const RecordedRun& run) {
  PlotSpec p = per_agent(run, true, [](const RecordedStep& s, int i) { return s.e_io[static_cast<size_t>(i)]; });
  p.title = "Orientation-free flocking error e_io = mu_io - d*";
  p.y_label = "e_io [signal/m]";
  p.hlines.push_back(HLine{0.0, "", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_offset_error(const RecordedRun& run) {
  PlotSpec p = per_agent(run, true, [](const RecordedStep& s, int i) {
    return s.mu_i[static_cast<size_t>(i)] - s.mu_io[static_cast<size_t>(i)];
  });
  p.title = "Offset measurement error mu_i - mu_io";
  p.y_label = "mu_i - mu_io [signal/m]";
  return p;
}

PlotSpec plot_offset_error_sum(const RecordedRun& run) {
  PlotSpec p;
  p.title = "Sum of offset error norms";
  p.x_label = "t [s]";
  p.y_label = "sum_i |mu_i - mu_io| [signal/m]";
  Series s;
  s.label = "sum over followers";
  s.xs = times(run);
  for (const auto& st : run.steps) {
    double sum = 0;
    for (int i = 0; i < run.scenario.n; ++i)
      if (i != run.scenario.leader) sum += std::abs(st.mu_i[static_cast<size_t>(i)] - st.mu_io[static_cast<size_t>(i)]);
    s.ys.push_back(sum);
  }
  p.series.push_back(s);
  return p;
}

PlotSpec plot_mu_tilde(const RecordedRun& run) {
  PlotSpec p = per_agent(run, true, [](const RecordedStep& s, int i) { return s.mu_tilde[static_cast<size_t>(i)].norm(); });
  p.title = "Signal gradient coordination ||mu~_i||";
  p.y_label = "||mu~_i|| [signal/m]";
  p.hlines.push_back(HLine{run.scenario.d_star, "d*", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_mu_ij(const RecordedRun& run) {
  PlotSpec p = per_edge(run, [](const RecordedStep::Edge& e) { return e.mu; });
  p.title = "Inter-agent gradient difference mu_ij";
  p.y_label = "mu_ij [signal/m]";
  p.hlines.push_back(HLine{run.scenario.safety.d_r, "d_r", render::rgba(200, 30, 30), true});
  if (run.scenario.graph == GraphMode::kDynamic) p.hlines.push_back(HLine{run.scenario.r, "r", render::rgba(30, 30, 200), true});
  return p;
}

PlotSpec plot_h_ij(const RecordedRun& run) {
  PlotSpec p = per_edge(run, [](const RecordedStep::Edge& e) { return e.h; }, true);
  p.title = "Inter-agent ZCBF h_ij";
  p.y_label = "h_ij";
  p.hlines.push_back(HLine{0.0, "h = 0", render::rgba(200, 30, 30), true});
  return p;
}

PlotSpec plot_gamma(const RecordedRun& run) {
  PlotSpec p = per_edge(run, [](const RecordedStep::Edge& e) { return e.gamma; }, true);
  p.title = "Updated weight gamma*_ij";
  p.y_label = "gamma*_ij";
  p.hlines.push_back(HLine{run.scenario.safety.gamma_ref, "gamma_ref", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_accel(const RecordedRun& run) {
  PlotSpec p = per_agent(run, false, [](const RecordedStep& s, int i) { return s.a_cmd[static_cast<size_t>(i)]; });
  p.title = "Acceleration a*_i";
  p.y_label = "a* [m/s^2]";
  p.hlines.push_back(HLine{run.scenario.safety.a_min, "a_min", render::rgba(200, 30, 30), true});
  p.hlines.push_back(HLine{run.scenario.safety.a_max, "a_max", render::rgba(200, 30, 30), true});
  return p;
}

PlotSpec plot_omega(const RecordedRun& run) {
  PlotSpec p = per_agent(run, false, [](const RecordedStep& s, int i) { return s.omega_cmd[static_cast<size_t>(i)]; });
  p.title = "Angular velocity omega*_i";
  p.y_label = "omega* [rad/s]";
  if (filtered(run)) {
    p.hlines.push_back(HLine{run.scenario.safety.omega_min, "omega_min", render::rgba(200, 30, 30), true});
    p.hlines.push_back(HLine{run.scenario.safety.omega_max, "omega_max", render::rgba(200, 30, 30), true});
  }
  return p;
}

PlotSpec plot_leader_distance(const RecordedRun& run) {
  const auto field = make_field(run.scenario.field);
  PlotSpec p;
  p.title = "Leader distance to the source";
  p.x_label = "t [s]";
  p.y_label = "||p_L - p*|| [m]";
  Series s;
  s.label = "leader";
  s.color = render::rgba(220, 30, 30);
  s.xs = times(run);
  for (const auto& st : run.steps) s.ys.push_back((st.p[static_cast<size_t>(run.scenario.leader)] - field->source()).norm());
  p.series.push_back(s);
  p.hlines.push_back(HLine{run.scenario.source_tolerance, "tolerance", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_connectivity(const RecordedRun& run) {
  PlotSpec p;
  p.title = "Graph connectivity";
  p.x_label = "t [s]";
  p.y_label = "components / lambda_2";
  Series comp, lam;
  comp.label = "components";
  lam.label = "algebraic connectivity lambda_2";
  comp.color = render::rgba(30, 80, 230);
  lam.color = render::rgba(20, 150, 60);
  const int n = run.scenario.n;
  const bool small = n <= 300;
  std::vector<Edge> edges;
  for (const auto& st : run.steps) {
    edges.clear();
    for (const auto& e : st.edges)
      if (e.i < e.j) edges.push_back({e.i, e.j});
    std::sort(edges.begin(), edges.end());
    comp.xs.push_back(st.t);
    comp.ys.push_back(analyze_connectivity(n, edges).components);
    if (small) {
      lam.xs.push_back(st.t);
      lam.ys.push_back(algebraic_connectivity(n, edges));
    }
  }
  p.series.push_back(comp);
  if (small) p.series.push_back(lam);
  return p;
}

std::vector<std::string> write_run_plots(const RecordedRun& run, const std::filesystem::path& dir,
                                         render::Renderer& renderer, int width, int height) {
  std::filesystem::create_directories(dir);
  std::vector<std::pair<std::string, PlotSpec>> panels;
  panels.emplace_back("flocking_error.png", plot_flocking_error(run));
  if (run.scenario.law == FlockingLaw::kOrientationFree) panels.emplace_back("e_io.png", plot_e_io(run));
  panels.emplace_back("mu_ij.png", plot_mu_ij(run));
  if (filtered(run)) {
    panels.emplace_back("h_ij.png", plot_h_ij(run));
    if (run.scenario.safety.filter == FilterKind::kPaper) panels.emplace_back("gamma_ij.png", plot_gamma(run));
    panels.emplace_back("accel.png", plot_accel(run));
  }
  panels.emplace_back("omega.png", plot_omega(run));
  panels.emplace_back("leader_distance.png", plot_leader_distance(run));
  panels.emplace_back("connectivity.png", plot_connectivity(run));
  std::vector<std::string> names;
  for (auto& [name, spec] : panels) {
    const render::Image img = renderer.render(render::build_plot_scene(spec, width, height));
    render::write_png((dir / name).string(), img,
                      {{"Software", std::string("flockbox ") + FLOCKBOX_VERSION}, {"flockbox.scenario", run.scenario.name},
                       {"flockbox.seed", std::to_string(run.scenario.seed)}});
    names.push_back(name);
  }
  return names;
}

}  // namespace flockbox::viz
