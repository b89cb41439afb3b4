#include "field/gradient_sensor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "field/quadratic_field.hpp"

namespace flockbox {
namespace {

const QuadraticField& field() {
  static const QuadraticField f = QuadraticField::from_axes(0.5, 1.5, 0.4, Vec2(1.0, -1.0));
  return f;
}

TEST(GradientSensor, ZeroNoiseIsExact) {
  GradientSensor s(field(), 0.0, 1);
  for (const Vec2& p : {Vec2(0, 0), Vec2(3.5, -2.25), Vec2(-7, 11)}) {
    EXPECT_EQ(s.gradient(p), field().gradient(p));
    EXPECT_EQ(s.hessian(p), field().hessian(p));
  }
}

TEST(GradientSensor, NoiseStatistics) {
  const double sigma = 0.3;
  GradientSensor s(field(), sigma, 42);
  const Vec2 p(2.0, 3.0);
  const Vec2 g = field().gradient(p);
  const int n = 200000;
  Vec2 sum = Vec2::Zero(), sum2 = Vec2::Zero();
  double cross = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec2 e = s.gradient(p) - g;
    sum += e;
    sum2 += e.cwiseProduct(e);
    cross += e.x() * e.y();
  }
  const Vec2 mean = sum / n;
  const Vec2 var = sum2 / n - mean.cwiseProduct(mean);
  // Standard error of the mean is σ/√n ≈ 6.7e-4; allow 5 of them.
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5.0 * sigma / std::sqrt(n));
  EXPECT_NEAR(std::sqrt(var.x()), sigma, 0.01 * sigma);
  EXPECT_NEAR(std::sqrt(var.y()), sigma, 0.01 * sigma);
  EXPECT_LT(std::abs(cross / n), 5.0 * sigma * sigma / std::sqrt(n));  // components independent
  EXPECT_EQ(s.hessian(p), field().hessian(p));                          // Hessian stays noiseless
}

TEST(GradientSensor, DeterministicPerSeed) {
  GradientSensor a(field(), 0.1, 7), b(field(), 0.1, 7), c(field(), 0.1, 8);
  bool any_diff = false;
  for (int k = 0; k < 100; ++k) {
    const Vec2 p(0.1 * k, -0.2 * k);
    const Vec2 ga = a.gradient(p), gb = b.gradient(p), gc = c.gradient(p);
    ASSERT_EQ(ga, gb);
    any_diff = any_diff || ga != gc;
    ASSERT_NE(ga, field().gradient(p));
  }
  EXPECT_TRUE(any_diff);
}

TEST(GradientSensor, RejectsBadNoise) {
  try {
    GradientSensor s(field(), -0.125, 1);
    FAIL() << "expected throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("-0.125"), std::string::npos) << e.what();
  }
  EXPECT_THROW(GradientSensor(field(), std::nan(""), 1), std::invalid_argument);
  EXPECT_THROW(GradientSensor(field(), INFINITY, 1), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
