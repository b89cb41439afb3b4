// RunSeries: the plots' series accumulated step by step equal the whole-run computation, including
// the switch to min/max over edges when more than kMaxEdgeSeries edges appear part-way through a run.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"
#include "viz/run_series.hpp"

using namespace flockbox;

namespace {

// n agents on a line; at step k the edges (i, i+1 .. i+1+k) exist for i < n-1 (both directions), so
// the number of distinct edges grows with k and crosses kMaxEdgeSeries part-way for n = 40.
viz::RecordedRun growing_run(int n, int steps) {
  viz::RecordedRun run;
  nlohmann::json doc = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  doc["agents"]["count"] = n;
  run.scenario = load_scenario(doc, "growing");
  for (int k = 0; k < steps; ++k) {
    viz::RecordedStep st;
    st.step = 5 * k;
    st.t = 0.05 * k;
    for (int i = 0; i < n; ++i) {
      st.p.emplace_back(i, 0.1 * k);
      for (auto* v : {&st.theta, &st.v, &st.a_cmd, &st.omega_cmd, &st.flock_err, &st.min_h, &st.e_io, &st.mu_io, &st.mu_i})
        v->push_back(0.37 * i - 0.11 * k + static_cast<double>(v == &st.mu_i));
      st.grad_diff.emplace_back(0.0, 0.0);
      st.mu_tilde.emplace_back(0.5 * i, k);
    }
    for (int i = 0; i + 1 < n; ++i)
      for (int j = i + 1; j <= std::min(n - 1, i + 1 + k); ++j) {
        const double mu = 1.0 + 0.01 * i * j - 0.03 * k;
        st.edges.push_back({i, j, mu, 1.0, mu - 0.5, 2.0 + i, false});
        st.edges.push_back({j, i, mu, 1.0, mu - 0.7, 3.0 + j, false});
      }
    run.steps.push_back(std::move(st));
  }
  return run;
}

// The whole-run reference: per-edge series with NaN where absent, min/max over edges per step.
std::map<std::pair<int, int>, std::vector<double>> reference_mu(const viz::RecordedRun& run) {
  std::map<std::pair<int, int>, std::vector<double>> by_edge;
  for (size_t k = 0; k < run.steps.size(); ++k)
    for (const auto& e : run.steps[k].edges) {
      if (e.i > e.j) continue;
      auto& ys = by_edge[{e.i, e.j}];
      if (ys.empty()) ys.assign(run.steps.size(), std::nan(""));
      ys[k] = e.mu;
    }
  return by_edge;
}

}  // namespace

TEST(RunSeries, FewEdgesKeepOneSeriesEach) {
  const viz::RecordedRun run = growing_run(6, 7);  // at most 15 undirected edges
  const viz::RunSeries s = viz::RunSeries::of(run);
  ASSERT_EQ(s.steps(), 7u);
  const auto mu = s.edges(viz::EdgeValue::kMu);
  ASSERT_FALSE(mu.collapsed);
  const auto ref = reference_mu(run);
  ASSERT_EQ(mu.by_edge.size(), ref.size());
  for (const auto& [key, ys] : ref) {
    const auto& got = mu.by_edge.at(key);
    ASSERT_EQ(got.size(), ys.size());
    for (size_t k = 0; k < ys.size(); ++k) {
      if (std::isnan(ys[k])) EXPECT_TRUE(std::isnan(got[k])) << key.first << "," << key.second << " step " << k;
      else EXPECT_EQ(got[k], ys[k]);
    }
  }
  // Directed h: both views of each edge.
  EXPECT_EQ(s.edges(viz::EdgeValue::kH).by_edge.size(), 2 * ref.size());
  // Per-agent values and per-step sums.
  for (int i = 0; i < 6; ++i) {
    const auto fe = s.agent(viz::AgentValue::kFlockError, i);
    const auto off = s.agent(viz::AgentValue::kOffsetError, i);
    for (size_t k = 0; k < 7; ++k) {
      EXPECT_EQ(fe[k], run.steps[k].flock_err[static_cast<size_t>(i)]);
      EXPECT_EQ(off[k], run.steps[k].mu_i[static_cast<size_t>(i)] - run.steps[k].mu_io[static_cast<size_t>(i)]);
    }
  }
  EXPECT_EQ(s.components()[0], 1.0);
}

TEST(RunSeries, ManyEdgesCollapseToMinAndMaxPartWayThrough) {
  const viz::RecordedRun run = growing_run(40, 6);  // 39 edges at step 0, 77 at step 1: collapses at step 1
  viz::RunSeries s(run.scenario);
  s.add(run.steps[0]);
  EXPECT_FALSE(s.edges(viz::EdgeValue::kMu).collapsed);
  for (size_t k = 1; k < run.steps.size(); ++k) s.add(run.steps[k]);
  const auto mu = s.edges(viz::EdgeValue::kMu);
  ASSERT_TRUE(mu.collapsed);
  EXPECT_TRUE(mu.by_edge.empty());
  const auto ref = reference_mu(run);
  ASSERT_GT(ref.size(), viz::kMaxEdgeSeries);
  for (size_t k = 0; k < run.steps.size(); ++k) {
    double lo = INFINITY, hi = -INFINITY;
    for (const auto& [key, ys] : ref)
      if (!std::isnan(ys[k])) {
        lo = std::min(lo, ys[k]);
        hi = std::max(hi, ys[k]);
      }
    EXPECT_EQ(mu.lo[k], lo) << "step " << k;
    EXPECT_EQ(mu.hi[k], hi) << "step " << k;
  }
}
