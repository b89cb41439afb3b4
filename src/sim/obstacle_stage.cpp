#include "sim/obstacle_stage.hpp"

#include "sim/safety_params.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

#include "scenario/scenario_error.hpp"

namespace flockbox {

bool ObstacleStage::wanted(const Scenario& s) { return s.safety.obstacles && s.safety.filter != FilterKind::kOff; }

ObstacleStage::ObstacleStage(const Scenario& s, int max_paper_rows) : radius_(s.radius), max_paper_rows_(max_paper_rows) {
  const SafetySpec& q = s.safety;
  auto fail = [&](const std::string& key, double value, const std::string& rule) {
    std::ostringstream os;
    os << s.source_file << ": key '" << key << "' = " << value << ": " << rule;
    throw ScenarioError(os.str());
  };
  if (!(q.obstacle_margin >= 0.0)) fail("safety.obstacle_margin", q.obstacle_margin, "must be >= 0");
  if (!(q.sensing_range > q.obstacle_margin))
    fail("safety.sensing_range", q.sensing_range,
         "must be > safety.obstacle_margin (the obstacle cap needs sensing_range - obstacle_margin > 0)");
  if (max_paper_rows < 0 || max_paper_rows > kMaxQpRows)
    throw std::invalid_argument("ObstacleStage: max_paper_rows = " + std::to_string(max_paper_rows) +
                                " not in [0, " + std::to_string(kMaxQpRows) + "]");
  params_ = safety_params_of(s, 1.0, 0.0);  // obstacles are static: the slack is Lipschitz-1 in metres
  const SafetyParams& p = params_;
  zcbf_.margin = q.obstacle_margin;
  zcbf_.epsilon = q.epsilon;
  cap_ = obstacle_cap_params(p, q.obstacle_margin, q.sensing_range);
  omega_min_ = q.omega_min;
  omega_max_ = q.omega_max;
  try {
    validate(cap_);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.source_file + ": safety: " + e.what());
  }
}

void ObstacleStage::sense(const World& world, int agent, std::vector<SensedObstacle>& out) {
  world.sense_obstacles(agent, cap_.sensing_range, raw_);
  out.clear();
  for (const ObstacleProximity& o : raw_) out.push_back(SensedObstacle{o.obstacle, o.closest_point, o.distance});
  // Nearest first; World returns them sorted by index, so ties keep the index order.
  std::stable_sort(out.begin(), out.end(),
                   [](const SensedObstacle& a, const SensedObstacle& b) { return a.distance < b.distance; });
  ++stats_.calls;
  stats_.sensed += static_cast<long>(out.size());
  stats_.max_sensed = std::max(stats_.max_sensed, static_cast<int>(out.size()));
  bool violated = false;
  for (const SensedObstacle& o : out) {
    const double slack = o.distance - cap_.margin;
    stats_.min_slack = std::min(stats_.min_slack, slack);
    if (!(slack >= -cap_.slack_tol)) violated = true;
  }
  if (violated) ++stats_.violated;
}

std::span<const CbfRow> ObstacleStage::paper_rows(const World& world, int agent, const AgentData& a) {
  sense(world, agent, sensed_);
  std::size_t n = sensed_.size();
  if (n > static_cast<std::size_t>(max_paper_rows_)) {
    n = static_cast<std::size_t>(max_paper_rows_);
    ++stats_.truncated;
  }
  const ObstacleRowAgent me{a.p, a.theta, a.v, radius_};
  build_obstacle_rows(me, std::span<const SensedObstacle>(sensed_.data(), n), params_, zcbf_, rows_, &terms_);
  stats_.paper_rows += static_cast<long>(rows_.size());
  return {rows_.data(), rows_.size()};
}

ObstacleCap ObstacleStage::apply_flockbox_cap(const World& world, int agent, const AgentData& a, FilterResult& fr) {
  sense(world, agent, sensed_);
  terms_.clear();
  const ObstacleCap cap = obstacle_cap(sensed_, cap_);
  const ObstacleClamp c = apply_obstacle_cap(a.v, cap, cap_, omega_min_, omega_max_, fr);
  if (c.infeasible) ++stats_.infeasible;
  else if (c.clipped) ++stats_.capped;
  return cap;
}

FilterResult ObstacleStage::filter_flockbox(const FlockboxFilter& filter, const LocalView& view, double v_nom,
                                            double omega_nom, FlockboxFilterState& state, const World& world, int agent,
                                            const AgentData& a) {
  saved_ = state;
  FilterResult fr = filter.filter(view, v_nom, omega_nom, state);
  const double omega_zero = std::clamp(0.0, omega_min_, omega_max_);
  sense(world, agent, sensed_);
  terms_.clear();
  const ObstacleCap cap = obstacle_cap(sensed_, cap_);
  const ObstacleClamp probe = clamp_to_obstacles(a.v, fr.a, cap.v_cap, cap_);
  if (probe.clipped && !probe.infeasible && fr.omega != omega_zero) {
    state = saved_;
    fr = filter.filter(view, v_nom, 0.0, state);
    ++stats_.refiltered;
  }
  const ObstacleClamp c = apply_obstacle_cap(a.v, cap, cap_, omega_min_, omega_max_, fr);
  if (c.infeasible) ++stats_.infeasible;
  else if (c.clipped) ++stats_.capped;
  return fr;
}

}  // namespace flockbox
