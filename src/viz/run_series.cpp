#include "viz/run_series.hpp"

#include <algorithm>
#include <cmath>

#include "field/signal_field.hpp"
#include "graph/edge.hpp"
#include "graph/graph_analysis.hpp"
#include "scenario/field_factory.hpp"

namespace flockbox::viz {
namespace {

void extend(std::vector<double>& ys, std::size_t k, double v) {
  if (ys.size() <= k) ys.resize(k + 1, std::nan(""));
  ys[k] = v;
}

void min_max_into(std::vector<double>& lo, std::vector<double>& hi, std::size_t k, double v) {
  if (std::isnan(v)) return;
  if (lo.size() <= k) lo.resize(k + 1, std::nan(""));
  if (hi.size() <= k) hi.resize(k + 1, std::nan(""));
  lo[k] = std::isnan(lo[k]) ? v : std::min(lo[k], v);
  hi[k] = std::isnan(hi[k]) ? v : std::max(hi[k], v);
}

}  // namespace

RunSeries::RunSeries(const Scenario& scenario) : s_(scenario), field_(make_field(scenario.field)) {}
RunSeries::~RunSeries() = default;
RunSeries::RunSeries(RunSeries&&) noexcept = default;

RunSeries RunSeries::of(const RecordedRun& run) {
  RunSeries r(run.scenario);
  for (const auto& st : run.steps) r.add(st);
  return r;
}

void RunSeries::add_edge_value(Edges& e, std::pair<int, int> key, double v) {
  const std::size_t k = t_.size() - 1;
  if (e.collapsed) {
    min_max_into(e.lo, e.hi, k, v);
    return;
  }
  extend(e.by_edge[key], k, v);
  if (e.by_edge.size() <= kMaxEdgeSeries) return;
  // Too many edges for one series each: from now on only min and max over edges are kept.
  for (const auto& [unused, ys] : e.by_edge)
    for (std::size_t q = 0; q < ys.size(); ++q) min_max_into(e.lo, e.hi, q, ys[q]);
  e.by_edge.clear();
  e.collapsed = true;
}

void RunSeries::add(const RecordedStep& st) {
  const int n = s_.n;
  t_.push_back(st.t);
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    agent_[static_cast<int>(AgentValue::kFlockError)].push_back(st.flock_err[u]);
    agent_[static_cast<int>(AgentValue::kEIo)].push_back(st.e_io[u]);
    agent_[static_cast<int>(AgentValue::kOffsetError)].push_back(st.mu_i[u] - st.mu_io[u]);
    agent_[static_cast<int>(AgentValue::kMuTildeNorm)].push_back(st.mu_tilde[u].norm());
    agent_[static_cast<int>(AgentValue::kAccel)].push_back(st.a_cmd[u]);
    agent_[static_cast<int>(AgentValue::kOmega)].push_back(st.omega_cmd[u]);
  }
  double sum = 0;
  for (int i = 0; i < n; ++i)
    if (i != s_.leader) sum += std::abs(st.mu_i[static_cast<std::size_t>(i)] - st.mu_io[static_cast<std::size_t>(i)]);
  offset_sum_.push_back(sum);
  leader_dist_.push_back((st.p[static_cast<std::size_t>(s_.leader)] - field_->source()).norm());

  std::vector<Edge> undirected;
  for (const auto& e : st.edges) {
    add_edge_value(edges_[static_cast<int>(EdgeValue::kH)], {e.i, e.j}, e.h);
    add_edge_value(edges_[static_cast<int>(EdgeValue::kGamma)], {e.i, e.j}, e.gamma);
    if (e.i <= e.j) add_edge_value(edges_[static_cast<int>(EdgeValue::kMu)], {e.i, e.j}, e.mu);
    if (e.i < e.j) undirected.push_back({e.i, e.j});
  }
  std::sort(undirected.begin(), undirected.end());
  components_.push_back(analyze_connectivity(n, undirected).components);
  if (n <= 300) lambda2_.push_back(algebraic_connectivity(n, undirected));
}

std::vector<double> RunSeries::agent(AgentValue what, int i) const {
  const auto& all = agent_[static_cast<int>(what)];
  const auto n = static_cast<std::size_t>(s_.n);
  std::vector<double> ys(t_.size());
  for (std::size_t k = 0; k < ys.size(); ++k) ys[k] = all[k * n + static_cast<std::size_t>(i)];
  return ys;
}

RunSeries::Edges RunSeries::edges(EdgeValue what) const {
  Edges e = edges_[static_cast<int>(what)];
  for (auto& [unused, ys] : e.by_edge) ys.resize(t_.size(), std::nan(""));
  if (e.collapsed) {
    e.lo.resize(t_.size(), std::nan(""));
    e.hi.resize(t_.size(), std::nan(""));
  }
  return e;
}

}  // namespace flockbox::viz
