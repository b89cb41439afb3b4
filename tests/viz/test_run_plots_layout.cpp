// Plot specs of a run: edge series say "edge (i,j)", bundles name what they are.
#include <gtest/gtest.h>

#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"
#include "viz/run_plots.hpp"

using namespace flockbox;

namespace {

// A 3-agent run over 4 recorded steps with the complete graph (both directions of each edge).
viz::RecordedRun tiny_run(int n = 3) {
  viz::RecordedRun run;
  nlohmann::json doc = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  doc["agents"]["count"] = n;
  run.scenario = load_scenario(doc, "tiny");
  for (int k = 0; k < 4; ++k) {
    viz::RecordedStep st;
    st.step = k;
    st.t = 0.01 * k;
    for (int i = 0; i < n; ++i) {
      st.p.emplace_back(i, 0.1 * k);
      for (auto* v : {&st.theta, &st.v, &st.a_cmd, &st.omega_cmd, &st.flock_err, &st.min_h, &st.e_io, &st.mu_io, &st.mu_i})
        v->push_back(0.1 * i + k);
      st.grad_diff.emplace_back(0.0, 0.0);
      st.mu_tilde.emplace_back(1.0, 0.0);
    }
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j)
        if (i != j) st.edges.push_back({i, j, 1.0 + i + j, 1.0, 2.0, 1.0, false});
    run.steps.push_back(std::move(st));
  }
  return run;
}

}  // namespace

TEST(RunPlots, EdgeSeriesAreLabelledAsEdges) {
  const auto run = tiny_run();
  const render::PlotSpec mu = viz::plot_mu_ij(run);
  ASSERT_EQ(mu.series.size(), 3u);
  EXPECT_EQ(mu.series[0].label, "edge (0,1)");
  EXPECT_EQ(mu.series[2].label, "edge (1,2)");
  EXPECT_EQ(mu.legend_group, "edges");
  const render::PlotSpec h = viz::plot_h_ij(run);
  EXPECT_EQ(h.series.size(), 6u);  // i's view of j and j's of i
  EXPECT_EQ(h.legend_group, "directed edges");
  EXPECT_EQ(viz::plot_flocking_error(run).legend_group, "followers");
  EXPECT_EQ(viz::plot_accel(run).legend_group, "agents");
}

TEST(RunPlots, ManyEdgesCollapseIntoOneNamedEntry) {
  const auto run = tiny_run(8);  // 28 undirected edges
  render::Scene s = render::build_plot_scene(viz::plot_mu_ij(run), 800, 600);
  std::vector<std::string> texts;
  for (const auto& l : s.layers)
    if (l.name == "plot.legend")
      for (const auto& it : l.items)
        if (const auto* t = std::get_if<render::Text>(&it)) texts.push_back(t->text);
  ASSERT_FALSE(texts.empty());
  EXPECT_EQ(texts[0], "edges (28)");
}
