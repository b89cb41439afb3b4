#include "control/leader_law.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "control/kinematic_fixture.hpp"

namespace flockbox {
namespace {

TEST(LeaderLaw, HandComputedValues) {
  OwnMeasurement s;
  s.grad = Vec2(3.0, 4.0);
  s.theta = 0.0;  // o = [1, 0]
  const NominalCommand c = leader_law(s, LeaderGains{0.5, 2.0});
  EXPECT_DOUBLE_EQ(c.v, 0.5 * 3.0);
  // ∇J⊥ = [−4, 3]; ω = −2 ⟨[1, 0], [−4, 3]⟩ = 8.
  EXPECT_DOUBLE_EQ(c.omega, 8.0);
  EXPECT_EQ(c.flock_err, 0.0);
  EXPECT_FALSE(c.invalid_input);
}

TEST(LeaderLaw, TurnsTowardGradientAndReversesWhenFacingAway) {
  OwnMeasurement s;
  s.grad = Vec2(0.0, 1.0);  // gradient points +y
  s.theta = 0.0;            // facing +x: must turn counter-clockwise
  EXPECT_GT(leader_law(s, DefaultLeaderGains()).omega, 0.0);
  s.theta = std::numbers::pi;  // facing −x: must turn clockwise
  EXPECT_LT(leader_law(s, DefaultLeaderGains()).omega, 0.0);
  s.theta = -std::numbers::pi / 2;  // facing away: drives backwards (docs/math.md: v < 0 is normal)
  EXPECT_LT(leader_law(s, DefaultLeaderGains()).v, 0.0);
}

TEST(LeaderLaw, NonFiniteInputGivesZeroAndFlag) {
  OwnMeasurement s;
  s.grad = Vec2(std::numeric_limits<double>::quiet_NaN(), 1.0);
  NominalCommand c = leader_law(s, DefaultLeaderGains());
  EXPECT_TRUE(c.invalid_input);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
  s.grad = Vec2(1.0, 1.0);
  s.theta = std::numeric_limits<double>::infinity();
  c = leader_law(s, DefaultLeaderGains());
  EXPECT_TRUE(c.invalid_input);
  EXPECT_EQ(c.v, 0.0);
}

// Gradient flow (eq:Vs): V_s = J* − J + ½‖o‖² is non-increasing and the leader reaches the source.
// Starts within 5 m, rotated anisotropic H with κ = 3, paper gains k_v = 0.3, k_ω = 1, RK4 dt = 0.02.
// Convergence is only algebraic near the source: ω ∝ ‖∇J‖ vanishes, the heading freezes and the
// leader stalls where o ⊥ ∇J, then creeps in. Measured worst distance over these 60 starts:
// 0.026 (40 s), 0.022 (80 s), 0.014 (200 s), 0.010 (400 s), 0.0072 (800 s) ≈ t^(−1/2).
// So the horizon is 500 s.
TEST(LeaderLaw, ConvergesToSourceFromRandomStarts) {
  Rng rng(20240601);
  double worst = 0.0;
  for (int seed = 0; seed < 60; ++seed) {
    test::Group g;
    g.field = test::random_field(rng, 3.0);
    std::vector<test::Agent> x = test::random_agents(rng, 1, 5.0);
    double V_prev = -g.field.value(x[0].p);
    const double dt = 0.02;
    for (int k = 0; k < 25000; ++k) {
      g.rk4(x, dt);
      const double V = -g.field.value(x[0].p);  // J* = 0; the heading term is constant
      ASSERT_LE(V, V_prev + 1e-12) << "seed " << seed << " step " << k;
      V_prev = V;
    }
    const double dist = (x[0].p - g.field.c).norm();
    worst = std::max(worst, dist);
    EXPECT_LT(dist, 1e-2) << "seed " << seed;
  }
  RecordProperty("worst_final_distance", std::to_string(worst));
}

}  // namespace
}  // namespace flockbox
