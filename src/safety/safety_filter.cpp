#include "safety/safety_filter.hpp"

#include <cmath>

namespace flockbox {

bool agent_input_finite(const AgentSafetyInput& in) {
  const auto& s = in.view.self;
  bool ok = s.grad.allFinite() && s.hess.allFinite() && std::isfinite(s.theta) && std::isfinite(s.v) &&
            std::isfinite(in.v_nom) && std::isfinite(in.omega_nom) && in.position.allFinite();
  for (const auto& nb : in.view.neighbors)
    ok = ok && nb.grad.allFinite() && nb.hess.allFinite() && std::isfinite(nb.theta) && nb.rel_pos.allFinite() &&
         std::isfinite(nb.v);
  for (const auto& o : in.obstacles) ok = ok && o.closest_point.allFinite() && std::isfinite(o.distance);
  return ok;
}

}  // namespace flockbox
