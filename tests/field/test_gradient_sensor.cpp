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

GradientNoiseDef gaussian(double sigma, std::uint64_t seed) {
  GradientNoiseDef d = DefaultGradientNoiseDef();
  d.noise_std = sigma;
  d.seed = seed;
  return d;
}

TEST(GradientSensor, ZeroNoiseIsExact) {
  GradientSensor s(field(), DefaultGradientNoiseDef(), 3);
  EXPECT_TRUE(s.exact());
  for (const Vec2& p : {Vec2(0, 0), Vec2(3.5, -2.25), Vec2(-7, 11)}) {
    EXPECT_EQ(s.gradient(1, p), field().gradient(p));
    EXPECT_EQ(s.hessian(2, p), field().hessian(p));
  }
}

TEST(GradientSensor, GaussianNoiseStatistics) {
  const double sigma = 0.3;
  GradientSensor s(field(), gaussian(sigma, 42), 1);
  const Vec2 p(2.0, 3.0);
  const Vec2 g = field().gradient(p);
  const int n = 200000;
  Vec2 sum = Vec2::Zero(), sum2 = Vec2::Zero();
  double cross = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec2 e = s.gradient(0, p) - g;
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
  EXPECT_EQ(s.hessian(0, p), field().hessian(p));                       // η = 0: Hessian noiseless
}

// Bounded noise and bias: every reading within ε + β; the disk is filled (not only its rim); the bias is
// one constant per agent, different between agents.
TEST(GradientSensor, BoundedNoiseAndBiasStayInTheirDisks) {
  GradientNoiseDef d = DefaultGradientNoiseDef();
  d.noise_bound = 0.05;
  d.bias_bound = 0.02;
  d.seed = 9;
  GradientSensor s(field(), d, 4);
  EXPECT_FALSE(s.exact());
  EXPECT_DOUBLE_EQ(s.bounded_error(), 0.07);
  for (int i = 0; i < 4; ++i) EXPECT_LE(s.bias(i).norm(), 0.02);
  EXPECT_NE(s.bias(0), s.bias(1));
  const Vec2 p(1.0, -2.0);
  const Vec2 g = field().gradient(p);
  double worst = 0.0, inner = 0.0;
  Vec2 mean = Vec2::Zero();
  const int n = 50000;
  for (int k = 0; k < n; ++k) {
    const Vec2 e = s.gradient(2, p) - g;
    worst = std::max(worst, e.norm());
    const Vec2 w = e - s.bias(2);
    EXPECT_LE(w.norm(), 0.05 + 1e-15);
    inner += w.norm() < 0.05 / std::sqrt(2.0) ? 1.0 : 0.0;  // half the area of the disk
    mean += e;
  }
  EXPECT_LE(worst, 0.07 + 1e-15);
  EXPECT_NEAR(inner / n, 0.5, 0.01);
  EXPECT_LT((mean / n - s.bias(2)).norm(), 1e-3);  // the per-reading part has mean 0
}

TEST(GradientSensor, HessianErrorWithinItsRelativeBound) {
  GradientNoiseDef d = DefaultGradientNoiseDef();
  d.hessian_noise = 0.1;
  GradientSensor s(field(), d, 1);
  const Vec2 p(0.5, 0.5);
  const Mat2 H = field().hessian(p);
  const double h = H.jacobiSvd().singularValues()(0);
  bool changed = false;
  for (int k = 0; k < 2000; ++k) {
    const Mat2 M = s.hessian(0, p);
    const Mat2 D = M - H;
    EXPECT_NEAR(D(0, 1), D(1, 0), 1e-15);  // symmetric
    EXPECT_LE(D.jacobiSvd().singularValues()(0), 0.1 * h * (1 + 1e-12));
    changed = changed || D.norm() > 0;
  }
  EXPECT_TRUE(changed);
  EXPECT_EQ(s.gradient(0, p), field().gradient(p));  // only the Hessian is noisy
}

// Streams are per agent and per seed: the same seed gives the same readings whatever the order in which
// agents read (threads), another seed or agent another stream.
TEST(GradientSensor, DeterministicPerSeedAndAgent) {
  GradientSensor a(field(), gaussian(0.1, 7), 2), b(field(), gaussian(0.1, 7), 2), c(field(), gaussian(0.1, 8), 2);
  bool seed_diff = false, agent_diff = false;
  for (int k = 0; k < 100; ++k) {
    const Vec2 p(0.1 * k, -0.2 * k);
    const Vec2 b1 = b.gradient(1, p);  // agent 1 first in b, agent 0 first in a
    const Vec2 a0 = a.gradient(0, p), a1 = a.gradient(1, p), b0 = b.gradient(0, p);
    ASSERT_EQ(a0, b0);
    ASSERT_EQ(a1, b1);
    seed_diff = seed_diff || a0 != c.gradient(0, p);
    agent_diff = agent_diff || a0 != a1;
    ASSERT_NE(a0, field().gradient(p));
  }
  EXPECT_TRUE(seed_diff);
  EXPECT_TRUE(agent_diff);
}

TEST(GradientSensor, RejectsBadModels) {
  try {
    GradientSensor s(field(), gaussian(-0.125, 1), 1);
    FAIL() << "expected throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("noise_std must be finite and >= 0, got -0.125"), std::string::npos) << e.what();
  }
  EXPECT_THROW(GradientSensor(field(), gaussian(std::nan(""), 1), 1), std::invalid_argument);
  EXPECT_THROW(GradientSensor(field(), gaussian(INFINITY, 1), 1), std::invalid_argument);
  GradientNoiseDef d = DefaultGradientNoiseDef();
  d.hessian_noise = 1.0;
  EXPECT_THROW(GradientSensor(field(), d, 1), std::invalid_argument);
  d.hessian_noise = 0.0;
  d.bias_bound = -1e-3;
  EXPECT_THROW(GradientSensor(field(), d, 1), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
