#pragma once
// What a run's plots draw, accumulated one recorded step at a time, so the trace can stream through it
// (RecordedStepReader) instead of being read back whole: per-agent and per-step values are kept (n x
// recorded steps doubles each), per-edge values only while the run has at most kMaxEdgeSeries edges; past
// that the panels show the minimum and maximum over edges, and only those are kept.
#include <cstddef>
#include <map>
#include <memory>
#include <utility>
#include <vector>

#include "scenario/scenario.hpp"
#include "viz/recorded_run.hpp"

namespace flockbox {
class SignalField;
}

namespace flockbox::viz {

/// More distinct edges than this: a panel shows min and max over edges instead of one series per edge.
inline constexpr std::size_t kMaxEdgeSeries = 60;

/// A per-agent quantity, one value per agent and recorded step.
enum class AgentValue { kFlockError, kEIo, kOffsetError, kMuTildeNorm, kAccel, kOmega, kCount };
/// A per-edge quantity: μ_ij over undirected edges (i < j); h_ij and γ_ij over directed ones (i's view of j).
enum class EdgeValue { kMu, kH, kGamma, kCount };

class RunSeries {
 public:
  explicit RunSeries(const Scenario& scenario);
  ~RunSeries();
  RunSeries(RunSeries&&) noexcept;
  /// Appends one recorded step (steps in order).
  void add(const RecordedStep& step);
  /// All of a run read back whole.
  static RunSeries of(const RecordedRun& run);

  const Scenario& scenario() const { return s_; }
  std::size_t steps() const { return t_.size(); }
  const std::vector<double>& times() const { return t_; }
  /// Agent i's values over the recorded steps.
  std::vector<double> agent(AgentValue what, int i) const;
  const std::vector<double>& offset_error_sum() const { return offset_sum_; }
  const std::vector<double>& leader_distance() const { return leader_dist_; }
  const std::vector<double>& components() const { return components_; }
  /// λ₂ per step, only for n <= 300 (empty otherwise: a dense eigenproblem per step).
  const std::vector<double>& lambda2() const { return lambda2_; }

  struct Edges {
    std::map<std::pair<int, int>, std::vector<double>> by_edge;  ///< NaN where absent; until collapsed
    bool collapsed = false;
    std::vector<double> lo, hi;  ///< min and max over edges per step (NaN: no edge), once collapsed
  };
  /// The edge series, each padded with NaN to steps().
  Edges edges(EdgeValue what) const;

 private:
  const Scenario& s_;
  std::unique_ptr<SignalField> field_;
  std::vector<double> t_;
  std::vector<double> agent_[static_cast<int>(AgentValue::kCount)];  // (steps x n), row-major
  std::vector<double> offset_sum_, leader_dist_, components_, lambda2_;
  Edges edges_[static_cast<int>(EdgeValue::kCount)];
  void add_edge_value(Edges& e, std::pair<int, int> key, double v);
};

}  // namespace flockbox::viz
