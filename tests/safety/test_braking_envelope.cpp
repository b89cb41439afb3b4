// BrakingEnvelope: the algebra the flockbox certificates and the obstacle cap rest on, checked on
// seeded random speeds; the edge cases of speed_cap; and that the filters' and the obstacle rows'
// helpers are this one envelope.
#include "safety/braking_envelope.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <stdexcept>

#include "core/random.hpp"
#include "safety/flockbox_filter.hpp"
#include "safety/obstacle_rows.hpp"

namespace flockbox {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

TEST(BrakingEnvelope, ProofAlgebraOnRandomSpeeds) {
  Rng rng(21);
  for (int k = 0; k < 20000; ++k) {
    const BrakingEnvelope e(rng.uniform(0.2, 4.0), rng.uniform(0.001, 0.05));
    const double v = rng.uniform(-3.0, 3.0);
    // g(v') = c(v') + |v'| dt.
    EXPECT_NEAR(e.next_cost(v), e.commitment(v) + std::abs(v) * e.dt(), 1e-12);
    // Braking never raises the cost: g(v + a_b dt) ≤ c(v), and a_b is within [−b, b].
    const double ab = e.brake_accel(v);
    EXPECT_LE(std::abs(ab), e.brake() * (1 + 1e-15));
    EXPECT_LE(e.next_cost(v + ab * e.dt()), e.commitment(v) * (1 + 1e-12) + 1e-15);
    // v_cap(K) is the largest |v'| with g(v') ≤ K.
    const double K = rng.uniform(0.0, 2.0);
    const double cap = e.speed_cap(K);
    EXPECT_NEAR(e.next_cost(cap), K, 1e-10 * (1 + K));
    EXPECT_GT(e.next_cost(cap * (1 + 1e-6) + 1e-9), K);
  }
}

TEST(BrakingEnvelope, EdgeCases) {
  const BrakingEnvelope e(1.5, 0.02);
  EXPECT_EQ(e.speed_cap(-1e-9), -1.0);
  EXPECT_EQ(e.speed_cap(std::numeric_limits<double>::quiet_NaN()), -1.0);
  EXPECT_EQ(e.speed_cap(kInf), kInf);
  EXPECT_EQ(e.speed_cap(0.0), 0.0);
  EXPECT_EQ(e.brake_accel(0.0), 0.0);
  EXPECT_EQ(e.brake_accel(kInf), 0.0);
  EXPECT_EQ(e.brake_accel(0.01), -0.01 / 0.02);  // stops within the step
  EXPECT_EQ(e.brake_accel(-2.0), 1.5);
  EXPECT_THROW(BrakingEnvelope(0.0, 0.01), std::invalid_argument);
  EXPECT_THROW(BrakingEnvelope(1.0, -0.01), std::invalid_argument);
  EXPECT_THROW(BrakingEnvelope(kInf, 0.01), std::invalid_argument);
}

TEST(BrakingEnvelope, FlockboxAndObstacleHelpersAreThisEnvelope) {
  SafetyParams p = DefaultSafetyParamsDef();
  p.brake = 1.5;
  p.dt = 0.02;
  const FlockboxFilter f(p);
  ObstacleCapParams c = obstacle_cap_params(p, 0.05, 2.0);
  const BrakingEnvelope e(1.5, 0.02);
  Rng rng(5);
  for (int k = 0; k < 1000; ++k) {
    const double v = rng.uniform(-2.0, 2.0), K = rng.uniform(-0.1, 1.0);
    EXPECT_EQ(f.commitment(v), e.commitment(v));
    EXPECT_EQ(f.next_cost(v), e.next_cost(v));
    EXPECT_EQ(f.speed_cap(K), e.speed_cap(K));
    EXPECT_EQ(f.brake_accel(v), e.brake_accel(v));
    EXPECT_EQ(obstacle_commitment(v, c), e.commitment(v));
    EXPECT_EQ(obstacle_next_cost(v, c), e.next_cost(v));
    EXPECT_EQ(obstacle_brake_accel(v, c), e.brake_accel(v));
    // The obstacle cap differs only by its round-off tolerance at s_o = 0.
    const double want = (K < 0.0 && K >= -c.slack_tol) ? 0.0 : e.speed_cap(K);
    EXPECT_EQ(obstacle_speed_cap(K, c), want);
  }
}

}  // namespace
}  // namespace flockbox
