#include "control/implicit_speed.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <limits>
#include <random>

#include "control/kinematic_fixture.hpp"

namespace flockbox {
namespace {

SpeedSweep affine(const Eigen::MatrixXd& M, const Eigen::VectorXd& b) {
  return [M, b](std::span<const double> in, std::span<double> out) {
    const Eigen::VectorXd x = b + M * Eigen::Map<const Eigen::VectorXd>(in.data(), static_cast<Eigen::Index>(in.size()));
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = x(static_cast<Eigen::Index>(i));
  };
}

// Sparse rows of a dense map, keeping the structural entries of `adj` (i's neighbours) even when 0.
AffineSpeedRows rows_of(const Eigen::MatrixXd& M, const Eigen::VectorXd& b, const std::vector<std::vector<int>>& adj) {
  AffineSpeedRows r;
  r.offsets.push_back(0);
  for (Eigen::Index i = 0; i < b.size(); ++i) {
    r.b.push_back(b(i));
    for (int j : adj[static_cast<std::size_t>(i)]) {
      r.cols.push_back(j);
      r.coef.push_back(M(i, j));
    }
    r.offsets.push_back(static_cast<int>(r.cols.size()));
  }
  return r;
}

std::vector<std::vector<int>> complete(int n) {
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      if (i != j) adj[static_cast<std::size_t>(i)].push_back(j);
  return adj;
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

  // The sparse direct solver on the same rows: the cut-off group is flagged leaderless and singular
  // (Jacobi fallback, residual above tolerance); with the leader it is solved to the tolerance.
  const AffineSpeedRows cut_rows = rows_of(s_cut.M, s_cut.b, complete(3));
  std::vector<double> vc(3, 0.0);
  const int no_anchor[] = {-1};
  const DirectSolveResult rc = solve_affine_rows_direct(cut_rows, no_anchor, DirectSolveOptions{}, vc);
  EXPECT_EQ(rc.components, 1);
  EXPECT_EQ(rc.leaderless_components, 1);
  EXPECT_EQ(rc.singular_components, 1);
  EXPECT_FALSE(rc.converged);
  for (double x : vc) EXPECT_TRUE(std::isfinite(x));
  const AffineSpeedRows led_rows = rows_of(s_led.M, s_led.b, complete(4));
  std::vector<double> vl(4, 0.0);
  const int leader[] = {0};
  const DirectSolveResult rl = solve_affine_rows_direct(led_rows, leader, DirectSolveOptions{}, vl);
  EXPECT_EQ(rl.leaderless_components, 0);
  EXPECT_EQ(rl.singular_components, 0);
  EXPECT_TRUE(rl.converged);
  EXPECT_LE(rl.residual, 1e-12);
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(vl[i], w[i], 1e-11);
}

INSTANTIATE_TEST_SUITE_P(BothLaws, CutOffGroup,
                         ::testing::Values(test::FollowerLaw::kFree, test::FollowerLaw::kBased));

// Seeded random sparse systems shaped like the flocking rows: a leader (row b only) and followers
// whose coefficients over their neighbours sum to ±q in absolute value (Jacobi contracts at rate ≤ q).
struct RandomRows {
  AffineSpeedRows rows;
  Eigen::MatrixXd M;
  Eigen::VectorXd b;
};

RandomRows random_rows(std::mt19937_64& rng, int n, double q, bool positive = false) {
  std::uniform_real_distribution<double> u(positive ? 0.0 : -1.0, 1.0);
  std::vector<std::vector<int>> adj(static_cast<std::size_t>(n));
  auto link = [&](int i, int j) {
    if (i == j || std::find(adj[static_cast<std::size_t>(i)].begin(), adj[static_cast<std::size_t>(i)].end(), j) !=
                      adj[static_cast<std::size_t>(i)].end())
      return;
    adj[static_cast<std::size_t>(i)].push_back(j);
    adj[static_cast<std::size_t>(j)].push_back(i);
  };
  for (int i = 1; i < n; ++i) link(i, static_cast<int>(rng() % static_cast<unsigned>(i)));  // a random tree
  for (int e = 0; e < n; ++e) link(static_cast<int>(rng() % n), static_cast<int>(rng() % n));
  for (auto& a : adj) std::sort(a.begin(), a.end());
  RandomRows r;
  r.M = Eigen::MatrixXd::Zero(n, n);
  r.b = Eigen::VectorXd(n);
  for (int i = 0; i < n; ++i) {
    r.b(i) = u(rng);
    if (i == 0) continue;  // the leader
    double sum = 0.0;
    for (int j : adj[static_cast<std::size_t>(i)]) sum += std::abs(r.M(i, j) = u(rng));
    for (int j : adj[static_cast<std::size_t>(i)]) r.M(i, j) *= q / sum;
  }
  r.rows = rows_of(r.M, r.b, adj);
  return r;
}

TEST(ImplicitSpeedDirect, MatchesTheJacobiFixedPointWhereItConverges) {
  std::mt19937_64 rng(11);
  const int leader[] = {0};
  for (int trial = 0; trial < 200; ++trial) {
    const int n = 2 + static_cast<int>(rng() % 40);
    const RandomRows r = random_rows(rng, n, 0.6);
    std::vector<double> jac(static_cast<std::size_t>(n), 0.0), dir(static_cast<std::size_t>(n), 0.0);
    const FixedPointResult fp = iterate_fixed_point(
        jac, 1000, 1e-15, [&](std::span<const double> a, std::span<double> b) { sweep_affine_rows(r.rows, a, b); });
    ASSERT_TRUE(fp.converged) << "trial " << trial;
    const DirectSolveResult d = solve_affine_rows_direct(r.rows, leader, DirectSolveOptions{}, dir);
    ASSERT_TRUE(d.converged) << "trial " << trial;
    ASSERT_LE(d.residual, 1e-12) << "trial " << trial;
    EXPECT_EQ(d.components, 1);
    EXPECT_EQ(d.leaderless_components, 0);
    EXPECT_EQ(d.singular_components, 0);
    for (int i = 0; i < n; ++i) ASSERT_NEAR(dir[static_cast<std::size_t>(i)], jac[static_cast<std::size_t>(i)], 1e-12);
    std::vector<double> res(static_cast<std::size_t>(n));
    EXPECT_DOUBLE_EQ(affine_rows_residuals(r.rows, dir, res), d.residual);
  }
}

// Components above the dense threshold go through SparseLU: same answer as the converged Jacobi.
TEST(ImplicitSpeedDirect, LargeComponentsMatchJacobiToo) {
  std::mt19937_64 rng(5);
  const int leader[] = {0};
  for (int trial = 0; trial < 5; ++trial) {
    const int n = 300 + static_cast<int>(rng() % 500);
    const RandomRows r = random_rows(rng, n, 0.6);
    std::vector<double> jac(static_cast<std::size_t>(n), 0.0), dir(static_cast<std::size_t>(n), 0.0);
    const FixedPointResult fp = iterate_fixed_point(
        jac, 2000, 1e-15, [&](std::span<const double> a, std::span<double> b) { sweep_affine_rows(r.rows, a, b); });
    ASSERT_TRUE(fp.converged);
    const DirectSolveResult d = solve_affine_rows_direct(r.rows, leader, DirectSolveOptions{}, dir);
    ASSERT_TRUE(d.converged) << d.residual;
    EXPECT_EQ(d.singular_components, 0);
    for (int i = 0; i < n; ++i) ASSERT_NEAR(dir[static_cast<std::size_t>(i)], jac[static_cast<std::size_t>(i)], 1e-12);
  }
}

// A weak contraction (positive weights summing to 0.97, like the near-stochastic flocking rows; Fig. 7
// measured 0.86-0.90): 100 Jacobi sweeps stop short of 1e-12; the direct solve meets the tolerance.
TEST(ImplicitSpeedDirect, ReachesTheToleranceWhereJacobiStopsAtItsCap) {
  std::mt19937_64 rng(3);
  const int leader[] = {0};
  int jacobi_short = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const RandomRows r = random_rows(rng, 20, 0.97, true);
    std::vector<double> jac(20, 0.0), dir(20, 0.0), res(20);
    const FixedPointResult fp = iterate_fixed_point(
        jac, 100, 1e-12, [&](std::span<const double> a, std::span<double> b) { sweep_affine_rows(r.rows, a, b); });
    if (!fp.converged && affine_rows_residuals(r.rows, jac, res) > 1e-12) ++jacobi_short;
    const DirectSolveResult d = solve_affine_rows_direct(r.rows, leader, DirectSolveOptions{}, dir);
    ASSERT_TRUE(d.converged) << "trial " << trial << " residual " << d.residual;
  }
  EXPECT_GT(jacobi_short, 25);
}

TEST(ImplicitSpeedDirect, ComponentsAreSolvedSeparatelyAndLeaderlessOnesFlagged) {
  // Agents 0-1 (leader 0) and 2-3 (no leader, a regular 2x2 block): two components.
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(4, 4);
  M(1, 0) = 0.5;
  M(2, 3) = 0.3;
  M(3, 2) = -0.4;
  const Eigen::VectorXd b = Eigen::Vector4d(1.0, 2.0, -1.0, 0.5);
  const AffineSpeedRows rows = rows_of(M, b, {{1}, {0}, {3}, {2}});
  std::vector<double> v(4, 0.0);
  const int leader[] = {0};
  const DirectSolveResult d = solve_affine_rows_direct(rows, leader, DirectSolveOptions{}, v);
  EXPECT_EQ(d.components, 2);
  EXPECT_EQ(d.leaderless_components, 1);
  EXPECT_EQ(d.singular_components, 0);
  EXPECT_TRUE(d.converged);
  const Eigen::VectorXd exact = (Eigen::MatrixXd::Identity(4, 4) - M).lu().solve(b);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(v[static_cast<std::size_t>(i)], exact(i), 1e-14);
  // Malformed rows are refused with the sizes.
  AffineSpeedRows bad = rows;
  bad.cols[0] = 7;
  EXPECT_THROW(solve_affine_rows_direct(bad, leader, DirectSolveOptions{}, v), std::invalid_argument);
  std::vector<double> short_v(3, 0.0);
  EXPECT_THROW(solve_affine_rows_direct(rows, leader, DirectSolveOptions{}, short_v), std::invalid_argument);
}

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

// The speed rows the laws extract directly are bit for bit what probing the law gives (v = 0, then v = e_k):
// the traces of filter-off runs did not move when the probing was replaced.
TEST(ImplicitSpeed, LawSpeedRowsEqualProbingBitForBit) {
  Rng rng(41);
  const OrientationBasedGains bg{1.3, 20.0, 2.0};
  const OrientationFreeGains fg{5.0, 2.0, 0.1};
  auto random_mat = [&] {
    Mat2 H;
    const double a = rng.uniform(-3.0, -0.2), b = rng.uniform(-0.5, 0.5), c = rng.uniform(-3.0, -0.2);
    H << a, b, b, c;
    return H;
  };
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    OwnMeasurement self;
    self.grad = Vec2(rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0));
    self.hess = random_mat();
    self.grad_offset = self.grad + Vec2(rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1));
    self.hess_offset = random_mat();
    self.theta = rng.uniform(-7.0, 7.0);
    std::vector<NeighborMessage> nbrs(static_cast<std::size_t>(trial % 9));
    for (std::size_t k = 0; k < nbrs.size(); ++k) {
      nbrs[k].id = static_cast<int>(k);
      nbrs[k].grad = Vec2(rng.uniform(-4.0, 4.0), rng.uniform(-4.0, 4.0));
      nbrs[k].hess = k % 4 == 3 ? Mat2::Zero() : random_mat();  // zero terms: the signed-zero cases
      nbrs[k].theta = rng.uniform(-7.0, 7.0);
      nbrs[k].v = rng.uniform(-1.0, 1.0);  // ignored by the rows
    }
    for (int law = 0; law < 2; ++law) {
      auto eval = [&](const std::vector<NeighborMessage>& box) {
        const LocalView view{self, box};
        return law == 0 ? orientation_based_law(view, bg).v : orientation_free_law(view, fg).v;
      };
      std::vector<NeighborMessage> box = nbrs;
      for (auto& m : box) m.v = 0.0;
      const double b_probe = eval(box);
      std::vector<double> coef(nbrs.size(), -1.0);
      const LocalView view{self, nbrs};
      const double b = law == 0 ? orientation_based_speed_row(view, bg, coef) : orientation_free_speed_row(view, fg, coef);
      EXPECT_EQ(std::bit_cast<std::uint64_t>(b), std::bit_cast<std::uint64_t>(b_probe)) << trial << " law " << law;
      for (std::size_t k = 0; k < nbrs.size(); ++k) {
        box[k].v = 1.0;
        const double c_probe = eval(box) - b_probe;
        box[k].v = 0.0;
        EXPECT_EQ(std::bit_cast<std::uint64_t>(coef[k]), std::bit_cast<std::uint64_t>(c_probe)) << trial << " " << k;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 2000);
  std::vector<double> wrong(2);
  EXPECT_THROW(orientation_based_speed_row(LocalView{OwnMeasurement{}, {}}, bg, wrong), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
