// Run plots: each panel's series are the recorded quantities (one per follower, per edge), its
// reference lines the scenario's bounds, and write_run_plots renders the panels the run calls for.
#include "viz/run_plots.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "field/signal_field.hpp"
#include "render/png_writer.hpp"
#include "scenario/field_factory.hpp"
#include "viz_fixture.hpp"

namespace fs = std::filesystem;
using namespace flockbox;

namespace {
bool has_hline(const render::PlotSpec& p, double y, const std::string& label) {
  for (const auto& h : p.hlines)
    if (h.y == y && h.label == label) return true;
  return false;
}
}  // namespace

TEST(RunPlots, PanelsCarryTheRecordedSeries) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("run_plots");
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  const int n = run.scenario.n;
  const size_t steps = run.steps.size();

  const render::PlotSpec fe = viz::plot_flocking_error(run);  // one series per follower
  ASSERT_EQ(static_cast<int>(fe.series.size()), n - 1);
  for (const auto& s : fe.series) ASSERT_EQ(s.ys.size(), steps);
  EXPECT_EQ(fe.series[0].label, "agent 1");
  EXPECT_EQ(fe.series[0].ys[2], run.steps[2].flock_err[1]);
  EXPECT_EQ(fe.series[0].xs[2], run.steps[2].t);

  const render::PlotSpec mu = viz::plot_mu_ij(run);
  EXPECT_TRUE(has_hline(mu, run.scenario.safety.d_r, "d_r"));
  EXPECT_TRUE(has_hline(mu, run.scenario.r, "r"));
  ASSERT_FALSE(mu.series.empty());
  for (const auto& s : mu.series)  // per-edge series 'edge (i,j)': the μ of that edge, NaN where it is absent
    for (size_t k = 0; k < steps; ++k) {
      if (std::isnan(s.ys[k])) continue;
      bool found = false;
      for (const auto& e : run.steps[k].edges) {
        std::string label = "edge (";
        label += std::to_string(e.i);
        label += ',';
        label += std::to_string(e.j);
        label += ')';
        found = found || (label == s.label && e.mu == s.ys[k]);
      }
      EXPECT_TRUE(found) << s.label << " step " << k;
    }

  const render::PlotSpec h = viz::plot_h_ij(run);
  EXPECT_TRUE(has_hline(h, 0.0, "h = 0"));
  const render::PlotSpec a = viz::plot_accel(run);
  EXPECT_TRUE(has_hline(a, run.scenario.safety.a_min, "a_min"));
  EXPECT_TRUE(has_hline(a, run.scenario.safety.a_max, "a_max"));

  const render::PlotSpec ld = viz::plot_leader_distance(run);
  ASSERT_EQ(ld.series.size(), 1u);
  const auto field = make_field(run.scenario.field);
  EXPECT_DOUBLE_EQ(ld.series[0].ys.back(),
                   (run.steps.back().p[static_cast<size_t>(run.scenario.leader)] - field->source()).norm());

  const render::PlotSpec c = viz::plot_connectivity(run);
  ASSERT_FALSE(c.series.empty());
  EXPECT_EQ(c.series[0].ys[0], 1.0);  // the default start is one connected flock
}

TEST(RunPlots, WritesThePanelsOfAFilteredRun) {
  const fbtest::RecordedFixture f = fbtest::recorded_default("run_plots_png", 20, 10);
  const viz::RecordedRun run = viz::load_recorded_run(f.dir);
  render::RendererDef rd = render::DefaultRendererDef();
  rd.width = 200;
  rd.height = 150;
  render::Renderer renderer(rd);
  const fs::path dir = f.dir / "plots_test";
  const std::vector<std::string> names = viz::write_run_plots(run, dir, renderer, 200, 150);
  // Default scenario: orientation-based law, flockbox filter (no gamma panel, no e_io panel).
  const std::vector<std::string> want = {"flocking_error.png", "mu_ij.png", "h_ij.png", "accel.png",
                                         "omega.png", "leader_distance.png", "connectivity.png"};
  EXPECT_EQ(names, want);
  for (const auto& n : names) {
    const render::Image img = render::read_png((dir / n).string());
    EXPECT_EQ(img.width, 200) << n;
    EXPECT_EQ(img.height, 150) << n;
  }
}
