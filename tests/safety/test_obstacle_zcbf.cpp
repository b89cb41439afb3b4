// Agent–obstacle ZCBF (beyond the paper) against finite differences, with q held fixed.
#include "safety/obstacle_zcbf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/random.hpp"

namespace flockbox {
namespace {

TEST(ObstacleZcbf, LieDerivativesMatchFiniteDifferences) {
  Rng rng(99);
  const ObstacleZcbfParams prm{0.05, 0.3};
  for (int k = 0; k < 5000; ++k) {
    const Vec2 p(rng.uniform(-5, 5), rng.uniform(-5, 5));
    const double ang = rng.uniform(-3.14, 3.14);
    const double radius = rng.uniform(0.05, 0.3);
    const Vec2 q = p + rng.uniform(0.4, 3.0) * Vec2(std::cos(ang), std::sin(ang));
    const double th = rng.uniform(-3.14, 3.14);
    const double v = rng.uniform(-2, 2);
    const ObstacleZcbfTerms t = obstacle_zcbf(p, th, v, q, radius, prm);
    ASSERT_FALSE(t.coincident || t.non_finite);
    const double e = 1e-6;
    const Vec2 dir = v * heading(th);
    auto h = [&](const Vec2& pp, double tt, double vv) { return obstacle_zcbf(pp, tt, vv, q, radius, prm).h; };
    EXPECT_NEAR(t.Lf, (h(p + e * dir, th, v) - h(p - e * dir, th, v)) / (2 * e), 1e-6);
    EXPECT_NEAR(t.Lg_a, (h(p, th, v + e) - h(p, th, v - e)) / (2 * e), 1e-6);
    EXPECT_NEAR(t.Lg_omega, (h(p, th + e, v) - h(p, th - e, v)) / (2 * e), 1e-6);
    EXPECT_NEAR(t.h, (t.dist - radius - prm.margin) * std::exp(-t.P), 1e-14);
  }
}

TEST(ObstacleZcbf, SignAndDegenerateCases) {
  const ObstacleZcbfParams prm{0.05, 0.3};
  // Driving straight at the obstacle lowers h; the drift is negative.
  ObstacleZcbfTerms t = obstacle_zcbf(Vec2::Zero(), 0.0, 1.0, Vec2(1.0, 0.0), 0.1, prm);
  EXPECT_GT(t.h, 0.0);
  EXPECT_LT(t.Lf, 0.0);
  EXPECT_LT(t.Lg_a, 0.0);
  t = obstacle_zcbf(Vec2::Zero(), 0.0, 1.0, Vec2(0.05, 0.0), 0.1, prm);
  EXPECT_LT(t.h, 0.0);  // inside radius + margin
  t = obstacle_zcbf(Vec2::Zero(), 0.0, 1.0, Vec2::Zero(), 0.1, prm);
  EXPECT_TRUE(t.coincident);
  EXPECT_TRUE(std::isfinite(t.Lf) && std::isfinite(t.Lg_omega));
  t = obstacle_zcbf(Vec2::Zero(), std::numeric_limits<double>::quiet_NaN(), 1.0, Vec2(1, 0), 0.1, prm);
  EXPECT_TRUE(t.non_finite);
  EXPECT_EQ(t.h, -1.0);
  EXPECT_EQ(t.Lf, 0.0);
}

}  // namespace
}  // namespace flockbox
