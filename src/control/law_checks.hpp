#pragma once
// Internal helpers shared by the control laws: input validation (docs/math.md: degenerate inputs never
// produce NaN silently).
#include <cmath>

#include "control/local_view.hpp"

namespace flockbox::detail {

inline bool finite(double x) { return std::isfinite(x); }
inline bool finite(const Vec2& a) { return a.allFinite(); }
inline bool finite(const Mat2& a) { return a.allFinite(); }

/// Everything a follower law reads from the view is finite.
inline bool view_finite(const LocalView& view, bool use_offset) {
  const OwnMeasurement& s = view.self;
  if (!finite(s.grad) || !finite(s.hess) || !finite(s.theta)) return false;
  if (use_offset && (!finite(s.grad_offset) || !finite(s.hess_offset))) return false;
  for (const NeighborMessage& nb : view.neighbors) {
    if (!finite(nb.grad) || !finite(nb.hess) || !finite(nb.v) || !finite(nb.theta)) return false;
  }
  return true;
}

/// v = ω = 0 with the invalid flag set.
inline NominalCommand invalid_command() {
  NominalCommand c;
  c.invalid_input = true;
  return c;
}

}  // namespace flockbox::detail
