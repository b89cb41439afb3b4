#include "viz/run_plots.hpp"

#include <algorithm>
#include <cmath>

#include "render/png_writer.hpp"

namespace flockbox::viz {
namespace {

using render::HLine;
using render::PlotSpec;
using render::Series;

// One series per follower (the leader has no flocking error), coloured by agent index.
PlotSpec per_agent(const RunSeries& run, bool followers_only, AgentValue what) {
  PlotSpec p;
  p.x_label = "t [s]";
  p.legend_group = followers_only ? "followers" : "agents";
  const Scenario& sc = run.scenario();
  for (int i = 0; i < sc.n; ++i) {
    if (followers_only && i == sc.leader) continue;
    Series s;
    s.label = (i == sc.leader ? "leader " : "agent ") + std::to_string(i);
    s.color = render::categorical(i);
    s.xs = run.times();
    s.ys = run.agent(what, i);
    p.series.push_back(std::move(s));
  }
  return p;
}

// One series per undirected edge (i < j), NaN while the edge does not exist. With many edges the
// panel shows the minimum and maximum over edges instead.
PlotSpec per_edge(const RunSeries& run, EdgeValue what, bool directed = false) {
  PlotSpec p;
  p.x_label = "t [s]";
  p.legend_group = directed ? "directed edges" : "edges";
  const auto& t = run.times();
  RunSeries::Edges edges = run.edges(what);
  if (!edges.collapsed) {
    int c = 0;
    for (auto& [key, ys] : edges.by_edge) {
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
    lo.ys = std::move(edges.lo);
    hi.ys = std::move(edges.hi);
    p.series = {lo, hi};
  }
  return p;
}

bool filtered(const Scenario& s) { return s.safety.traits().filters; }

}  // namespace

PlotSpec plot_flocking_error(const RunSeries& run) {
  const bool free = run.scenario().law == FlockingLaw::kOrientationFree;
  PlotSpec p = per_agent(run, true, AgentValue::kFlockError);
  p.title = free ? "Flocking error |e_io|" : "Flocking error ||e~_i||";
  p.y_label = free ? "|e_io| [signal/m]" : "||e~_i|| [signal/m]";
  return p;
}

PlotSpec plot_e_io(const RunSeries& run) {
  PlotSpec p = per_agent(run, true, AgentValue::kEIo);
  p.title = "Orientation-free flocking error e_io = mu_io - d*";
  p.y_label = "e_io [signal/m]";
  p.hlines.push_back(HLine{0.0, "", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_offset_error(const RunSeries& run) {
  PlotSpec p = per_agent(run, true, AgentValue::kOffsetError);
  p.title = "Offset measurement error mu_i - mu_io";
  p.y_label = "mu_i - mu_io [signal/m]";
  return p;
}

PlotSpec plot_offset_error_sum(const RunSeries& run) {
  PlotSpec p;
  p.title = "Sum of offset error norms";
  p.x_label = "t [s]";
  p.y_label = "sum_i |mu_i - mu_io| [signal/m]";
  Series s;
  s.label = "sum over followers";
  s.xs = run.times();
  s.ys = run.offset_error_sum();
  p.series.push_back(s);
  return p;
}

PlotSpec plot_mu_tilde(const RunSeries& run) {
  PlotSpec p = per_agent(run, true, AgentValue::kMuTildeNorm);
  p.title = "Signal gradient coordination ||mu~_i||";
  p.y_label = "||mu~_i|| [signal/m]";
  p.hlines.push_back(HLine{run.scenario().d_star, "d*", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_mu_ij(const RunSeries& run) {
  const Scenario& sc = run.scenario();
  PlotSpec p = per_edge(run, EdgeValue::kMu);
  p.title = "Inter-agent gradient difference mu_ij";
  p.y_label = "mu_ij [signal/m]";
  p.hlines.push_back(HLine{sc.safety.d_r, "d_r", render::rgba(200, 30, 30), true});
  if (sc.graph == GraphMode::kDynamic) p.hlines.push_back(HLine{sc.r, "r", render::rgba(30, 30, 200), true});
  return p;
}

PlotSpec plot_h_ij(const RunSeries& run) {
  PlotSpec p = per_edge(run, EdgeValue::kH, true);
  p.title = "Inter-agent ZCBF h_ij";
  p.y_label = "h_ij";
  p.hlines.push_back(HLine{0.0, "h = 0", render::rgba(200, 30, 30), true});
  return p;
}

PlotSpec plot_gamma(const RunSeries& run) {
  PlotSpec p = per_edge(run, EdgeValue::kGamma, true);
  p.title = "Updated weight gamma*_ij";
  p.y_label = "gamma*_ij";
  p.hlines.push_back(HLine{run.scenario().safety.gamma_ref, "gamma_ref", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_accel(const RunSeries& run) {
  const Scenario& sc = run.scenario();
  PlotSpec p = per_agent(run, false, AgentValue::kAccel);
  p.title = "Acceleration a*_i";
  p.y_label = "a* [m/s^2]";
  p.hlines.push_back(HLine{sc.safety.a_min, "a_min", render::rgba(200, 30, 30), true});
  p.hlines.push_back(HLine{sc.safety.a_max, "a_max", render::rgba(200, 30, 30), true});
  return p;
}

PlotSpec plot_omega(const RunSeries& run) {
  const Scenario& sc = run.scenario();
  PlotSpec p = per_agent(run, false, AgentValue::kOmega);
  p.title = "Angular velocity omega*_i";
  p.y_label = "omega* [rad/s]";
  if (filtered(sc)) {
    p.hlines.push_back(HLine{sc.safety.omega_min, "omega_min", render::rgba(200, 30, 30), true});
    p.hlines.push_back(HLine{sc.safety.omega_max, "omega_max", render::rgba(200, 30, 30), true});
  }
  return p;
}

PlotSpec plot_leader_distance(const RunSeries& run) {
  PlotSpec p;
  p.title = "Leader distance to the source";
  p.x_label = "t [s]";
  p.y_label = "||p_L - p*|| [m]";
  Series s;
  s.label = "leader";
  s.color = render::rgba(220, 30, 30);
  s.xs = run.times();
  s.ys = run.leader_distance();
  p.series.push_back(s);
  p.hlines.push_back(HLine{run.scenario().source_tolerance, "tolerance", render::rgba(110, 110, 110), true});
  return p;
}

PlotSpec plot_connectivity(const RunSeries& run) {
  PlotSpec p;
  p.title = "Graph connectivity";
  p.x_label = "t [s]";
  p.y_label = "components / lambda_2";
  Series comp, lam;
  comp.label = "components";
  lam.label = "algebraic connectivity lambda_2";
  comp.color = render::rgba(30, 80, 230);
  lam.color = render::rgba(20, 150, 60);
  comp.xs = run.times();
  comp.ys = run.components();
  p.series.push_back(comp);
  if (run.scenario().n <= 300) {  // λ₂ is computed for small flocks only
    lam.xs = run.times();
    lam.ys = run.lambda2();
    p.series.push_back(lam);
  }
  return p;
}

#define FLOCKBOX_PLOT_OF_RUN(name) \
  PlotSpec name(const RecordedRun& run) { return name(RunSeries::of(run)); }
FLOCKBOX_PLOT_OF_RUN(plot_flocking_error)
FLOCKBOX_PLOT_OF_RUN(plot_e_io)
FLOCKBOX_PLOT_OF_RUN(plot_offset_error)
FLOCKBOX_PLOT_OF_RUN(plot_offset_error_sum)
FLOCKBOX_PLOT_OF_RUN(plot_mu_tilde)
FLOCKBOX_PLOT_OF_RUN(plot_mu_ij)
FLOCKBOX_PLOT_OF_RUN(plot_h_ij)
FLOCKBOX_PLOT_OF_RUN(plot_gamma)
FLOCKBOX_PLOT_OF_RUN(plot_accel)
FLOCKBOX_PLOT_OF_RUN(plot_omega)
FLOCKBOX_PLOT_OF_RUN(plot_leader_distance)
FLOCKBOX_PLOT_OF_RUN(plot_connectivity)
#undef FLOCKBOX_PLOT_OF_RUN

std::vector<std::string> write_run_plots(const RunSeries& run, const std::filesystem::path& dir,
                                         render::Renderer& renderer, int width, int height) {
  const Scenario& sc = run.scenario();
  std::filesystem::create_directories(dir);
  std::vector<std::pair<std::string, PlotSpec>> panels;
  panels.emplace_back("flocking_error.png", plot_flocking_error(run));
  if (sc.law == FlockingLaw::kOrientationFree) panels.emplace_back("e_io.png", plot_e_io(run));
  panels.emplace_back("mu_ij.png", plot_mu_ij(run));
  if (filtered(sc)) {
    panels.emplace_back("h_ij.png", plot_h_ij(run));
    if (sc.safety.traits().reports_gamma) panels.emplace_back("gamma_ij.png", plot_gamma(run));
    panels.emplace_back("accel.png", plot_accel(run));
  }
  panels.emplace_back("omega.png", plot_omega(run));
  panels.emplace_back("leader_distance.png", plot_leader_distance(run));
  panels.emplace_back("connectivity.png", plot_connectivity(run));
  std::vector<std::string> names;
  for (auto& [name, spec] : panels) {
    const render::Image img = renderer.render(render::build_plot_scene(spec, width, height));
    render::write_png((dir / name).string(), img,
                      {{"Software", std::string("flockbox ") + FLOCKBOX_VERSION}, {"flockbox.scenario", sc.name},
                       {"flockbox.seed", std::to_string(sc.seed)}});
    names.push_back(name);
  }
  return names;
}

std::vector<std::string> write_run_plots(const RecordedRun& run, const std::filesystem::path& dir,
                                         render::Renderer& renderer, int width, int height) {
  return write_run_plots(RunSeries::of(run), dir, renderer, width, height);
}

}  // namespace flockbox::viz
