#include "control/leader_law.hpp"

#include "control/law_checks.hpp"

namespace flockbox {

LeaderGains DefaultLeaderGains() { return LeaderGains{0.3, 1.0}; }

NominalCommand leader_law(const OwnMeasurement& self, const LeaderGains& gains) {
  if (!detail::finite(self.grad) || !detail::finite(self.theta) || !detail::finite(gains.k_v) ||
      !detail::finite(gains.k_omega)) {
    return detail::invalid_command();
  }
  const Vec2 o = heading(self.theta);
  NominalCommand c;
  c.v = gains.k_v * o.dot(self.grad);                   // eq:SS, first row
  c.omega = -gains.k_omega * o.dot(perp_ccw(self.grad));  // eq:SS, second row
  return c;
}

}  // namespace flockbox
