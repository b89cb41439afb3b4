#pragma once
// The "flockbox" filter behind the SafetyFilter interface: FlockboxFilter (flockbox_filter.hpp) with
// each agent's FlockboxFilterState, and, when the guard is given, the obstacle speed cap.
// The cap is applied by projection (apply_obstacle_cap). That argument needs braking inside the
// filter's admissible interval at the ω it chose, which FlockboxFilter guarantees for ω = 0 only (its
// backup: brake, ω = 0). So when the obstacle interval moves a while ω ≠ 0, the filter is run again
// from the saved state with ω_nom = 0 and the cap applied to that result (counted `refiltered`): the
// command then satisfies both the band rows and the obstacle rows.
#include <vector>

#include "safety/flockbox_filter.hpp"
#include "safety/safety_filter.hpp"

namespace flockbox {

class FlockboxSafetyFilter final : public SafetyFilter {
 public:
  FlockboxSafetyFilter(const SafetyParams& params, int agents);
  void filter(const AgentSafetyInput& in, FilterResult& out) override;
  bool handles_obstacles() const override { return true; }
  bool independent_agents() const override { return true; }  ///< saved_ serves the obstacle guard only
  double free_speed() const override { return filter_.speed_cap(filter_.formation_cap()); }
  const FlockboxFilterState& state(int agent) const { return state_.at(static_cast<std::size_t>(agent)); }

 private:
  FlockboxFilter filter_;
  std::vector<FlockboxFilterState> state_;  // (n)
  FlockboxFilterState saved_;
};

}  // namespace flockbox
