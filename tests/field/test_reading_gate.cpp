#include "field/reading_gate.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "core/random.hpp"

namespace flockbox {
namespace {

TEST(GaussianTail, KForRunMeetsTheRiskByTheUnionBound) {
  // 20 agents x 4000 steps, risk 1e-3: k = sqrt(2 ln(8e7)) = 6.0354...
  const double k = GaussianTail::k_for_run(80000.0, 1e-3);
  EXPECT_NEAR(k, std::sqrt(2.0 * std::log(8e7)), 1e-12);
  EXPECT_NEAR(GaussianTail::run_at_most(80000.0, k), 1e-3, 1e-15);
  EXPECT_DOUBLE_EQ(GaussianTail::run_at_most(80000.0, 4.0), 1.0);  // k = 4: the union bound says nothing
  EXPECT_THROW(GaussianTail::k_for_run(80000.0, 0.0), std::invalid_argument);
  EXPECT_THROW(GaussianTail::k_for_run(80000.0, 1.0), std::invalid_argument);
  EXPECT_THROW(GaussianTail::k_for_run(0.0, 1e-3), std::invalid_argument);
}

TEST(GaussianTail, BeyondIsTheRayleighTail) {
  Rng rng(3);
  const double k = 2.0;
  long out = 0;
  const long n = 400000;
  for (long i = 0; i < n; ++i) out += std::hypot(rng.normal(), rng.normal()) > k ? 1 : 0;
  const double p = GaussianTail::beyond(k), sd = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(static_cast<double>(out) / n, p, 5 * sd);
}

TEST(ReadingGate, RefusesBadDefinitions) {
  ReadingGateDef d;
  d.sigma = 0.0;
  EXPECT_THROW(ReadingGate{d}, std::invalid_argument);
  d.sigma = 0.01;
  d.alpha = 0.0;
  EXPECT_THROW(ReadingGate{d}, std::invalid_argument);
  d.alpha = 0.02;
  d.rho = -1.0;
  EXPECT_THROW(ReadingGate{d}, std::invalid_argument);
}

// A quadratic field with the exact Hessian as the model: an outlier is rejected and replaced by the
// prediction, which is within its bound and within E; every estimate used is within E of the truth.
TEST(ReadingGate, RejectsAnOutlierAndItsPredictionIsWithinTheBound) {
  const Mat2 H = (Mat2() << -2.0, 0.3, 0.3, -1.0).finished();
  auto grad = [&](const Vec2& p) { return Vec2(H * p); };
  ReadingGateDef d;
  d.sigma = 0.01;
  d.k = 4.0;
  ReadingGate gate(d);
  Rng rng(11);
  Vec2 p(1.0, -0.5);
  long accepted = 0, rejected = 0, not_ready = 0;
  for (int t = 0; t < 2000; ++t) {
    p += Vec2(0.004, 0.002 * std::sin(0.01 * t));
    Vec2 noise = d.sigma * Vec2(rng.normal(), rng.normal());
    const bool outlier = t == 1500;
    if (outlier) noise = Vec2(6.0 * d.sigma, 0.0);  // beyond kσ
    const GateStep g = gate.step(grad(p) + noise, p, H);
    const double err = (g.estimate - grad(p)).norm();
    EXPECT_LE(err, g.bound) << "t = " << t;
    EXPECT_LE(g.bound, gate.reading_bound() + 1e-15);
    if (g.verdict == GateVerdict::kAccepted) ++accepted;
    if (g.verdict == GateVerdict::kRejected) ++rejected;
    if (g.verdict == GateVerdict::kNotReady) ++not_ready;
    if (outlier) {
      EXPECT_EQ(g.verdict, GateVerdict::kRejected);
      EXPECT_LT(g.bound, gate.reading_bound());
    }
  }
  // Warm-up: the first reading has no reference and the second's (S = 1) would need k_t ≤ k − 1.
  EXPECT_EQ(not_ready, 2);
  // Inliers past the gate E − e⁻ ≈ 3σ are rejected too (exp(−4.5) ≈ 1.1 %): few, but some.
  EXPECT_GT(rejected, 5);
  EXPECT_LT(rejected, 80);
  EXPECT_GT(accepted, 1800);
}

// A wrong model (ρ too small for it) is what the bound depends on: with ρ = 0 and a model that ignores
// the curvature, the prediction drifts and the gate must stop certifying (not ready), never reject wrongly
// with a small bound. With the true ρ the same motion stays certified.
TEST(ReadingGate, ModelErrorWidensThePredictionBound) {
  const Mat2 H = -1.0 * Mat2::Identity();
  ReadingGateDef d;
  d.sigma = 0.01;
  d.rho = 0.5;  // model M = −1.5 I for a Hessian in [−2, −1]: ‖Δ∇J − MΔp‖ ≤ 0.5‖Δp‖
  ReadingGate gate(d);
  Vec2 p = Vec2::Zero();
  GateStep g{};
  for (int t = 0; t < 200; ++t) {
    p += Vec2(0.002, 0.0);
    g = gate.step(H * p, p, -1.5 * Mat2::Identity());  // exact readings
    EXPECT_LE((g.estimate - H * p).norm(), g.bound);
  }
  // D = ρ|Δp|(1 − α)/α at steady state = 0.5 · 0.002 · 49 = 0.049 > kσ: the gate cannot certify.
  EXPECT_EQ(g.verdict, GateVerdict::kNotReady);
  ReadingGate slow(d);
  p = Vec2::Zero();
  for (int t = 0; t < 400; ++t) {
    p += Vec2(0.0001, 0.0);
    g = slow.step(H * p, p, -1.5 * Mat2::Identity());
  }
  EXPECT_EQ(g.verdict, GateVerdict::kAccepted);
}

}  // namespace
}  // namespace flockbox
