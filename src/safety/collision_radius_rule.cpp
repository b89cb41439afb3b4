#include "safety/collision_radius_rule.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flockbox {

RadiusRuleCheck check_radius_rule(double d_r, double radius, double curvature_upper) {
  if (!std::isfinite(d_r) || !std::isfinite(radius) || !std::isfinite(curvature_upper) || d_r < 0.0 ||
      radius < 0.0 || curvature_upper < 0.0) {
    std::ostringstream os;
    os << "check_radius_rule: need finite d_r, radius, curvature_upper >= 0, got d_r=" << d_r
       << " radius=" << radius << " curvature_upper=" << curvature_upper;
    throw std::invalid_argument(os.str());
  }
  RadiusRuleCheck c;
  c.required_d_r = 2.0 * radius * curvature_upper;
  c.holds = d_r >= c.required_d_r;
  std::ostringstream os;
  if (c.holds) {
    os << "radius rule holds: d_r=" << d_r << " >= 2*radius*A=" << c.required_d_r << " (radius=" << radius
       << " m, A=" << curvature_upper << ")";
  } else {
    os << "radius rule FAILS: d_r=" << d_r << " < 2*radius*A=" << c.required_d_r << " (radius=" << radius
       << " m, A=" << curvature_upper << "): agents may touch while mu_ij > d_r; raise d_r to "
       << c.required_d_r << " or shrink radius below " << (curvature_upper > 0 ? d_r / (2.0 * curvature_upper) : 0.0)
       << " m";
  }
  c.message = os.str();
  return c;
}

}  // namespace flockbox
