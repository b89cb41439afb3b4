#include "safety/flockbox_safety_filter.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "safety/obstacle_guard.hpp"

namespace flockbox {

FlockboxSafetyFilter::FlockboxSafetyFilter(const SafetyParams& params, int agents) : filter_(params) {
  if (agents < 1) throw std::invalid_argument("FlockboxSafetyFilter: agents=" + std::to_string(agents) + " < 1");
  state_.resize(static_cast<std::size_t>(agents));
}

void FlockboxSafetyFilter::filter(const AgentSafetyInput& in, FilterResult& out) {
  FlockboxFilterState& st = state_.at(static_cast<std::size_t>(in.agent));
  if (!in.guard) {
    out = filter_.filter(in.view, in.v_nom, in.omega_nom, st, nullptr, in.trace_terms);
    return;
  }
  const SafetyParams& p = filter_.params();
  const double v = in.view.self.v;
  if (p.directional && p.directional_obstacles) {
    const ObstacleCapParams& cp = in.guard->cap_params();
    const FlockboxObstacleInput obs{in.obstacles, in.position, cp.margin, cp.sensing_range};
    out = filter_.filter(in.view, in.v_nom, in.omega_nom, st, &obs, in.trace_terms);
    if (out.obstacle_bound) in.guard->count_capped();
    return;
  }
  saved_ = st;
  out = filter_.filter(in.view, in.v_nom, in.omega_nom, st, nullptr, in.trace_terms);
  const double omega_zero = std::clamp(0.0, p.omega_min, p.omega_max);
  const ObstacleCap cap = in.guard->cap(in.obstacles);
  const ObstacleClamp probe = clamp_to_obstacles(v, out.a, cap.v_cap, in.guard->cap_params());
  if (probe.clipped && !probe.infeasible && out.omega != omega_zero) {
    st = saved_;
    out = filter_.filter(in.view, in.v_nom, 0.0, st, nullptr, in.trace_terms);
    in.guard->count_refiltered();
  }
  in.guard->apply(v, cap, out);
}

std::unique_ptr<SafetyFilter> make_flockbox_safety_filter(const SafetyFilterDef& def) {
  return std::make_unique<FlockboxSafetyFilter>(def.params, def.agents);
}

}  // namespace flockbox
