#include "control/implicit_speed.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "control/kinematic_fixture.hpp"

namespace flockbox {
namespace {

SpeedSweep affine(const Eigen::MatrixXd& M, const Eigen::VectorXd& b) {
  return [M, b](std::span<const double> in, std::span<double> out) {
    const Eigen::VectorXd x = b + M * Eigen::Map<const Eigen::VectorXd>(in.data(), static_cast<Eigen::Index>(in.size()));
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = x(static_cast<Eigen::Index>(i));
  };
}

TEST(ImplicitSpeed, ConvergesToTheFixedPointOfAContraction) {
  Eigen::MatrixXd M(3, 3);
  M << 0.0, 0.4, -0.3, 0.2, 0.0, 0.3, -0.1, 0.5, 0.0;
  const Eigen::VectorXd b = Eigen::Vector3d(1.0, -2.0, 0.5);
  std::vector<double> v(3, 0.0);
  const FixedPointResult r = iterate_fixed_point(v, 200, 1e-13, affine(M, b));
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.diverged);
  EXPECT_LE(r.residual, 1e-13);
  EXPECT_LT(r.iterations, 100);
  EXPECT_LT(r.rate, 1.0);
  const Eigen::VectorXd exact = (Eigen::MatrixXd::Identity(3, 3) - M).lu().solve(b);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(v[static_cast<std::size_t>(i)], exact(i), 1e-12);
}

TEST(ImplicitSpeed, WarmStartAtTheSolutionTakesOneSweep) {
  Eigen::MatrixXd M = 0.5 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd b = Eigen::Vector2d(1.0, 2.0);
  std::vector<double> v = {2.0, 4.0};
  const FixedPointResult r = iterate_fixed_point(v, 50, 1e-14, affine(M, b));
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.residual, 0.0);
}

TEST(ImplicitSpeed, DetectsGrowthDivergenceAndKeepsAFiniteIterate) {
  Eigen::MatrixXd M = 3.0 * Eigen::MatrixXd::Identity(2, 2);
  const Eigen::VectorXd b = Eigen::Vector2d(1.0, 1.0);
  std::vector<double> v(2, 0.0);
  const FixedPointResult r = iterate_fixed_point(v, 1000, 1e-12, affine(M, b));
  EXPECT_TRUE(r.diverged);
  EXPECT_FALSE(r.converged);
  EXPECT_LT(r.iterations, 30);  // 3^k > 1e6 after 13 sweeps
  EXPECT_NEAR(r.rate, 3.0, 1e-9);
  EXPECT_TRUE(std::isfinite(v[0]) && std::isfinite(v[1]));
}

TEST(ImplicitSpeed, NonFiniteSweepKeepsLastFiniteIterate) {
  int calls = 0;
  SpeedSweep sweep = [&calls](std::span<const double> in, std::span<double> out) {
    ++calls;
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = calls >= 3 ? std::numeric_limits<double>::quiet_NaN() : in[i] + 1.0;
  };
  std::vector<double> v = {0.0, 10.0};
  const FixedPointResult r = iterate_fixed_point(v, 100, 1e-12, sweep);
  EXPECT_TRUE(r.diverged);
  EXPECT_EQ(r.iterations, 2);
  EXPECT_EQ(v[0], 2.0);
  EXPECT_EQ(v[1], 12.0);
}

// ρ(M) = 1 (a rotation): neither converges nor blows up; rate ≈ 1 reports the non-contraction.
TEST(ImplicitSpeed, NonContractingMapStallsWithRateOne) {
  Eigen::MatrixXd M(2, 2);
  M << 0.0, -1.0, 1.0, 0.0;
  std::vector<double> v(2, 0.0);
  const FixedPointResult r = iterate_fixed_point(v, 100, 1e-12, affine(M, Eigen::Vector2d(1.0, 0.0)));
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.diverged);
  EXPECT_EQ(r.iterations, 100);
  EXPECT_NEAR(r.rate, 1.0, 1e-9);
  const AffineSpeedSystem sys = probe_affine_sweep(2, affine(M, Eigen::Vector2d(1.0, 0.0)));
  EXPECT_FALSE(sys.jacobi_contracts);
  EXPECT_FALSE(sys.singular);  // I − M is invertible: the direct solve still works
  std::vector<double> x(2, 0.0);
  ASSERT_TRUE(solve_affine_direct(sys, x));
  EXPECT_NEAR(x[0], 0.5, 1e-14);
  EXPECT_NEAR(x[1], 0.5, 1e-14);
}

TEST(ImplicitSpeed, ProbeRecoversTheAffineMap) {
  Eigen::MatrixXd M(3, 3);
  M << 0.1, 0.2, 0.3, -0.4, 0.0, 0.2, 0.3, 0.1, -0.2;
  const Eigen::VectorXd b = Eigen::Vector3d(0.5, -1.0, 2.0);
  const AffineSpeedSystem sys = probe_affine_sweep(3, affine(M, b));
  EXPECT_LT((sys.M - M).norm(), 1e-15);
  EXPECT_LT((sys.b - b).norm(), 1e-15);
  EXPECT_NEAR(sys.spectral_radius, M.eigenvalues().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(sys.jacobi_contracts);
  EXPECT_FALSE(sys.singular);
}

// Three followers with parallel headings in a quadratic field, cut off from the leader: their
// speed system is singular (a common translation changes no error). Adding the leader fixes it.
class CutOffGroup : public ::testing::TestWithParam<test::FollowerLaw> {};

TEST_P(CutOffGroup, SingularWithoutLeaderRegularWithLeader) {
  test::Group g;
  g.law = GetParam();
  g.field.H << 1.0, 0.3, 0.3, 2.0;
  std::vector<test::Agent> x = {{Vec2(0.0, 0.0), 0.2}, {Vec2(1.0, 0.5), 0.2}, {Vec2(-0.5, 1.2), 0.2},
                                {Vec2(0.7, -1.0), 0.2}};
  auto build = [&](std::size_t first, std::vector<OwnMeasurement>& selves,
                   std::vector<std::vector<NeighborMessage>>& nbrs) {
    // Agents first..3, renumbered from 0; complete graph among them. Index 0 is the leader iff first == 0.
    const std::size_t n = x.size() - first;
    selves.clear();
    nbrs.assign(n, {});
    for (std::size_t i = 0; i < n; ++i) selves.push_back(g.measure(x[first + i], static_cast<int>(i)));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        if (i == j) continue;
        NeighborMessage m;
        m.id = static_cast<int>(j);
        m.grad = selves[j].grad;
        m.hess = selves[j].hess;
        m.theta = selves[j].theta;
        nbrs[i].push_back(m);
      }
  };
  std::vector<OwnMeasurement> selves;
  std::vector<std::vector<NeighborMessage>> nbrs;

  build(1, selves, nbrs);  // followers only: every row is a follower law
  auto followers_only = [&](int, const LocalView& v) {
    return g.law == test::FollowerLaw::kFree ? orientation_free_law(v, g.fg) : orientation_based_law(v, g.bg);
  };
  const SpeedSweep cut = make_speed_sweep(selves, nbrs, followers_only);
  const AffineSpeedSystem s_cut = probe_affine_sweep(3, cut);
  EXPECT_TRUE(s_cut.singular) << "sigma_min " << s_cut.sigma_min;
  EXPECT_NEAR(s_cut.spectral_radius, 1.0, 1e-9);
  std::vector<double> v(3, 0.0);
  EXPECT_FALSE(solve_affine_direct(s_cut, v));
  const FixedPointResult r_cut = iterate_fixed_point(v, 300, 1e-12, cut);
  // Inconsistent singular system: the iterate drifts at a constant residual (rate 1).
  EXPECT_FALSE(r_cut.converged);
  EXPECT_FALSE(r_cut.diverged);
  EXPECT_NEAR(r_cut.rate, 1.0, 1e-6);
  EXPECT_GT(r_cut.residual, 1e-3);

  build(0, selves, nbrs);  // leader (index 0, eq:SS) plus the same followers
  auto with_leader = [&](int i, const LocalView& v) { return g.law_of(i, v); };
  const SpeedSweep anchored = make_speed_sweep(selves, nbrs, with_leader);
  const AffineSpeedSystem s_led = probe_affine_sweep(4, anchored);
  EXPECT_FALSE(s_led.singular);
  EXPECT_TRUE(s_led.jacobi_contracts);
  std::vector<double> w(4, 0.0);
  const FixedPointResult r = iterate_fixed_point(w, 300, 1e-12, anchored);
  EXPECT_TRUE(r.converged);
  std::vector<double> direct(4, 0.0);
  ASSERT_TRUE(solve_affine_direct(s_led, direct));
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(w[i], direct[i], 1e-10);
}

INSTANTIATE_TEST_SUITE_P(BothLaws, CutOffGroup,
                         ::testing::Values(test::FollowerLaw::kFree, test::FollowerLaw::kBased));

TEST(ImplicitSpeed, SweepValidatesIds) {
  std::vector<OwnMeasurement> selves(1);
  std::vector<std::vector<NeighborMessage>> nbrs(1);
  NeighborMessage m;
  m.id = 5;
  nbrs[0].push_back(m);
  auto law = [](int, const LocalView&) { return NominalCommand{}; };
  const SpeedSweep sweep = make_speed_sweep(selves, nbrs, law);
  std::vector<double> in(1, 0.0), out(1, 0.0);
  EXPECT_THROW(sweep(in, out), std::invalid_argument);
  std::vector<std::vector<NeighborMessage>> two(2);
  EXPECT_THROW(make_speed_sweep(selves, two, law), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
