#include "safety/obstacle_zcbf.hpp"

#include <cmath>

namespace flockbox {

ObstacleZcbfTerms obstacle_zcbf(const Vec2& p_i, double theta, double v, const Vec2& q, double radius,
                                const ObstacleZcbfParams& prm) {
  ObstacleZcbfTerms t;
  if (!p_i.allFinite() || !q.allFinite() || !std::isfinite(theta) || !std::isfinite(v) ||
      !std::isfinite(radius) || !std::isfinite(prm.margin) || !std::isfinite(prm.epsilon)) {
    t.h = -1.0;
    t.non_finite = true;
    return t;
  }
  const Vec2 rel = q - p_i;
  t.dist = rel.norm();
  t.s = t.dist - radius - prm.margin;
  Vec2 b = Vec2::Zero();
  Mat2 proj_over_d = Mat2::Zero();
  if (t.dist > 1e-9) {
    b = rel / t.dist;
    proj_over_d = (Mat2::Identity() - b * b.transpose()) / t.dist;
  } else {
    t.coincident = true;
  }
  const Vec2 o = heading(theta);
  t.P = o.dot(b) + prm.epsilon * v;
  const double e = std::exp(-t.P);
  t.h = t.s * e;
  // ∂s/∂p = −bᵀ, ∂P/∂p = −o (I − bbᵀ)/d  ⇒  ∂h/∂p = e (−b + s (I − bbᵀ) o / d).
  const Vec2 dh_dp = e * (-b + t.s * (proj_over_d * o));
  t.Lf = dh_dp.dot(v * o);
  t.Lg_a = -t.s * prm.epsilon * e;
  t.Lg_omega = -t.s * e * Vec2(-std::sin(theta), std::cos(theta)).dot(b);
  if (!std::isfinite(t.h) || !std::isfinite(t.Lf) || !std::isfinite(t.Lg_a) || !std::isfinite(t.Lg_omega)) {
    t = ObstacleZcbfTerms{};
    t.h = -1.0;
    t.non_finite = true;
  }
  return t;
}

}  // namespace flockbox
