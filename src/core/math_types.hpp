#pragma once
// Shared linear-algebra vocabulary. The paper writes gradients and headings as row vectors;
// flockbox stores them as Eigen column vectors and transposes in the formulas.
#include <Eigen/Dense>
#include <cmath>
#include <numbers>

namespace flockbox {

using Vec2 = Eigen::Vector2d;
using Mat2 = Eigen::Matrix2d;

/// o(θ) = [cos θ, sin θ] (eq:orientation).
inline Vec2 heading(double theta) { return {std::cos(theta), std::sin(theta)}; }

/// o⊥(θ) = [sin θ, −cos θ]: o turned clockwise (eq:orientation). Note d o/dθ = −o⊥.
inline Vec2 heading_perp_cw(double theta) { return {std::sin(theta), -std::cos(theta)}; }

/// ∇J⊥ = [−J_y, J_x]: the gradient turned counter-clockwise (eq:SS).
inline Vec2 perp_ccw(const Vec2& g) { return {-g.y(), g.x()}; }

/// Wrap an angle to (−π, π].
inline double wrap_angle(double a) {
  a = std::remainder(a, 2.0 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

}  // namespace flockbox
