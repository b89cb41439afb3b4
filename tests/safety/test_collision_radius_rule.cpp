#include "safety/collision_radius_rule.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/math_types.hpp"
#include "core/random.hpp"

namespace flockbox {
namespace {

TEST(CollisionRadiusRule, ThresholdAndMessage) {
  // Paper field H = I: A = 2, radius 0.1 → need d_r ≥ 0.4.
  RadiusRuleCheck c = check_radius_rule(0.4, 0.1, 2.0);
  EXPECT_TRUE(c.holds);
  EXPECT_DOUBLE_EQ(c.required_d_r, 0.4);
  c = check_radius_rule(0.39, 0.1, 2.0);
  EXPECT_FALSE(c.holds);
  EXPECT_NE(c.message.find("FAILS"), std::string::npos);
  EXPECT_NE(c.message.find("0.39"), std::string::npos);
  EXPECT_NE(c.message.find("0.4"), std::string::npos);
  EXPECT_TRUE(check_radius_rule(0.0, 0.0, 2.0).holds);
  EXPECT_THROW(check_radius_rule(0.2, -0.1, 2.0), std::invalid_argument);
  EXPECT_THROW(check_radius_rule(NAN, 0.1, 2.0), std::invalid_argument);
}

TEST(CollisionRadiusRule, TouchingDisksNeverExceedRequiredMargin) {
  // For random rotated quadratic fields, two touching disks (d = 2ρ) have μ ≤ 2ρA; along the
  // λ_max eigenvector μ = 2ρA exactly, so the rule is tight.
  Rng rng(3);
  for (int k = 0; k < 2000; ++k) {
    const double phi = rng.uniform(0, 3.14159);
    Mat2 R;
    R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
    const double l1 = rng.uniform(0.2, 3.0), l2 = rng.uniform(0.2, 3.0);
    const Mat2 H = R * Vec2(l1, l2).asDiagonal() * R.transpose();
    const double A = 2.0 * std::max(l1, l2);
    const double rho = rng.uniform(0.05, 0.5);
    const double ang = rng.uniform(-3.14159, 3.14159);
    const Vec2 rel = 2.0 * rho * Vec2(std::cos(ang), std::sin(ang));
    const double mu = (2.0 * H * rel).norm();
    const RadiusRuleCheck c = check_radius_rule(mu, rho, A);
    EXPECT_LE(mu, c.required_d_r * (1 + 1e-12));
    const Vec2 ev = l1 >= l2 ? Vec2(R.col(0)) : Vec2(R.col(1));
    EXPECT_NEAR((2.0 * H * (2.0 * rho * ev)).norm(), c.required_d_r, 1e-12);
  }
}

}  // namespace
}  // namespace flockbox
