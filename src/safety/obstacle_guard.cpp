#include "safety/obstacle_guard.hpp"

#include <algorithm>
#include <sstream>
#include <stdexcept>

namespace flockbox {

ObstacleGuard::ObstacleGuard(const SafetyParams& params, const ObstacleGuardDef& def)
    : params_(params), radius_(def.radius), max_paper_rows_(def.max_paper_rows) {
  std::ostringstream os;
  if (!(def.margin >= 0.0)) os << "obstacle margin=" << def.margin << " must be >= 0; ";
  if (!(def.sensing_range > def.margin))
    os << "sensing_range=" << def.sensing_range << " must be > obstacle margin=" << def.margin << "; ";
  if (def.max_paper_rows < 0 || def.max_paper_rows > kMaxQpRows)
    os << "max_paper_rows=" << def.max_paper_rows << " not in [0, " << kMaxQpRows << "]; ";
  if (!os.str().empty()) throw std::invalid_argument("ObstacleGuard: " + os.str());
  zcbf_.margin = def.margin;
  zcbf_.epsilon = params.epsilon;
  cap_ = obstacle_cap_params(params, def.margin, def.sensing_range);
  validate(cap_);
}

void ObstacleGuard::observe(std::span<const SensedObstacle> sensed) {
  ++stats_.calls;
  stats_.sensed += static_cast<long>(sensed.size());
  stats_.max_sensed = std::max(stats_.max_sensed, static_cast<int>(sensed.size()));
  bool violated = false;
  for (const SensedObstacle& o : sensed) {
    const double slack = o.distance - cap_.margin;
    stats_.min_slack = std::min(stats_.min_slack, slack);
    if (!(slack >= -cap_.slack_tol)) violated = true;
  }
  if (violated) ++stats_.violated;
}

std::span<const CbfRow> ObstacleGuard::paper_rows(const Vec2& p, double theta, double v,
                                                  std::span<const SensedObstacle> sensed) {
  const ObstacleRowAgent agent{p, theta, v, radius_};
  std::size_t n = sensed.size();
  if (n > static_cast<std::size_t>(max_paper_rows_)) {
    n = static_cast<std::size_t>(max_paper_rows_);
    ++stats_.truncated;
  }
  build_obstacle_rows(agent, sensed.first(n), params_, zcbf_, rows_, &terms_);
  stats_.paper_rows += static_cast<long>(rows_.size());
  return {rows_.data(), rows_.size()};
}

ObstacleClamp ObstacleGuard::apply(double v, const ObstacleCap& cap, FilterResult& fr) {
  terms_.clear();
  const ObstacleClamp c = apply_obstacle_cap(v, cap, cap_, params_.omega_min, params_.omega_max, fr);
  if (c.infeasible) ++stats_.infeasible;
  else if (c.clipped) ++stats_.capped;
  return c;
}

}  // namespace flockbox
