#include "control/orientation_based_law.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "control/kinematic_fixture.hpp"

namespace flockbox {
namespace {

NeighborMessage neighbor(int id, Vec2 grad, Mat2 hess, double v, double theta) {
  NeighborMessage m;
  m.id = id;
  m.grad = grad;
  m.hess = hess;
  m.v = v;
  m.theta = theta;
  return m;
}

// Right-hand side of eq:e_dot (as a column).
Vec2 e_dot_rhs(const Vec2& e, const Mat2& H, double theta, const OrientationBasedGains& g) {
  const Vec2 Ho = H * heading(theta), op = heading_perp_cw(theta);
  return -g.k_fv * Ho * e.dot(Ho) - g.k_fomega * op * e.dot(op);
}

// Printed law (Q_i = S∇²J_i S) equals the basis decomposition w = α ∇²J_i oᵀ + β o⊥ᵀ that the
// eq:e_dot derivation uses: v = α + k_fv ẽ∇²J_i oᵀ, ω = −(β + k_fω ẽ o⊥ᵀ)/d*.
TEST(OrientationBasedLaw, MatchesBasisDecomposition) {
  const OrientationBasedGains g{1.0, 20.0, 2.0};
  Mat2 H, H1, H2;
  H << -2.0, -0.5, -0.5, -3.0;
  H1 << -2.2, -0.4, -0.4, -3.1;
  H2 << -1.8, -0.6, -0.6, -2.9;
  OwnMeasurement s;
  s.grad = Vec2(0.3, -0.2);
  s.hess = H;
  s.theta = 0.7;
  std::vector<NeighborMessage> nb = {neighbor(1, Vec2(3.0, 1.0), H1, 0.8, -1.0),
                                     neighbor(2, Vec2(-1.0, 2.5), H2, -0.3, 2.0)};
  const NominalCommand c = orientation_based_law(LocalView{s, nb}, g);
  ASSERT_FALSE(c.invalid_input);
  const Vec2 o = heading(s.theta), op = heading_perp_cw(s.theta);
  const Vec2 w = 0.5 * (H1 * heading(-1.0) * 0.8 + H2 * heading(2.0) * -0.3);
  Mat2 B;
  B.col(0) = H * o;
  B.col(1) = op;
  const Vec2 ab = B.lu().solve(w);
  const Vec2 mu = 0.5 * (nb[0].grad + nb[1].grad) - s.grad;
  const Vec2 e = mu - g.d_star * o;
  EXPECT_NEAR(c.v, ab(0) + g.k_fv * e.dot(H * o), 1e-12);
  EXPECT_NEAR(c.omega, -(ab(1) + g.k_fomega * e.dot(op)) / g.d_star, 1e-12);
  EXPECT_NEAR((c.mu_tilde - mu).norm(), 0.0, 1e-15);
  EXPECT_NEAR((c.e_tilde - e).norm(), 0.0, 1e-15);
  EXPECT_NEAR(c.flock_err, e.norm(), 1e-15);
}

TEST(OrientationBasedLaw, NoNeighbors) {
  OwnMeasurement s;
  s.hess = -2.0 * Mat2::Identity();
  const NominalCommand c = orientation_based_law(LocalView{s, {}}, DefaultOrientationBasedGains());
  EXPECT_TRUE(c.no_neighbors);
  EXPECT_FALSE(c.invalid_input);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
}

TEST(OrientationBasedLaw, DegenerateInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  OwnMeasurement s;
  s.hess = -2.0 * Mat2::Identity();
  std::vector<NeighborMessage> nb = {neighbor(1, Vec2(1, 0), -2.0 * Mat2::Identity(), 1.0, nan)};
  NominalCommand c = orientation_based_law(LocalView{s, nb}, DefaultOrientationBasedGains());
  EXPECT_TRUE(c.invalid_input);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
  nb[0].theta = 0.0;
  EXPECT_FALSE(orientation_based_law(LocalView{s, nb}, DefaultOrientationBasedGains()).invalid_input);
  EXPECT_TRUE(orientation_based_law(LocalView{s, nb}, OrientationBasedGains{1, 20, 0.0}).invalid_input);
  // Saddle Hessian with o ∇²J oᵀ = 0 at θ = π/4: the denominators vanish.
  s.hess << 1.0, 0.0, 0.0, -1.0;
  s.theta = std::numbers::pi / 4;
  EXPECT_TRUE(orientation_based_law(LocalView{s, nb}, DefaultOrientationBasedGains()).invalid_input);
}

// eq:e_dot, law level: neighbours move with arbitrary v_k along o_k (their ω_k does not matter).
TEST(OrientationBasedLaw, EDotHoldsForArbitraryNeighbourSpeeds) {
  Rng rng(21);
  const OrientationBasedGains g = DefaultOrientationBasedGains();
  for (int trial = 0; trial < 1000; ++trial) {
    const test::QuadField f = test::random_field(rng, 1.0 + 4.0 * rng.uniform());
    const int n_nb = 1 + static_cast<int>(rng.index(6));
    std::vector<test::Agent> x = test::random_agents(rng, n_nb + 1, 3.0);
    std::vector<double> vk(x.size());
    std::vector<NeighborMessage> nb;
    for (std::size_t k = 1; k < x.size(); ++k) {
      vk[k] = rng.uniform(-3.0, 3.0);
      nb.push_back(neighbor(static_cast<int>(k), f.grad(x[k].p), f.hess(), vk[k], x[k].theta));
    }
    OwnMeasurement s;
    s.grad = f.grad(x[0].p);
    s.hess = f.hess();
    s.theta = x[0].theta;
    const NominalCommand c = orientation_based_law(LocalView{s, nb}, g);
    ASSERT_FALSE(c.invalid_input);
    test::Group grp;
    grp.field = f;
    grp.bg = g;
    auto moved = [&](double h) {
      std::vector<test::Agent> y = x;
      y[0].p += h * c.v * heading(x[0].theta);
      y[0].theta += h * c.omega;
      for (std::size_t k = 1; k < y.size(); ++k) y[k].p += h * vk[k] * heading(x[k].theta);
      return test::e_tilde_of(grp, y, 0);
    };
    const double h = 1e-6;
    const Vec2 fd = (moved(h) - moved(-h)) / (2 * h);
    const Vec2 rhs = e_dot_rhs(c.e_tilde, s.hess, s.theta, g);
    ASSERT_LT((fd - rhs).norm(), 1e-6 * (1.0 + rhs.norm())) << "trial " << trial;
  }
}

// eq:e_dot in closed loop (leader on eq:SS, fixed-point speeds) at 1000 random states.
TEST(OrientationBasedLaw, EDotHoldsInClosedLoop) {
  Rng rng(22);
  int checked = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    test::Group g;
    g.law = test::FollowerLaw::kBased;
    g.bg.k_fv = 1.0;
    g.bg.k_fomega = 20.0;  // the paper's gains (the library default k_fω is 1.0)
    g.bg.d_star = 2.0;
    g.field = test::random_field(rng, 2.5);
    const int n = 3 + static_cast<int>(rng.index(6));
    std::vector<test::Agent> x = test::random_agents(rng, n, 2.0);
    const auto cmd = g.commands(x);
    ASSERT_EQ(g.unsolved, 0);
    const test::Group::Deriv d = g.deriv(x);
    const double h = 1e-6;
    const auto xp = test::Group::add(x, d, h), xm = test::Group::add(x, d, -h);
    for (std::size_t i = 1; i < x.size(); ++i) {
      const Vec2 fd = (test::e_tilde_of(g, xp, i) - test::e_tilde_of(g, xm, i)) / (2 * h);
      const Vec2 rhs = e_dot_rhs(cmd[i].e_tilde, g.field.hess(), x[i].theta, g.bg);
      ASSERT_LT((fd - rhs).norm(), 1e-6 * (1.0 + rhs.norm())) << "trial " << trial << " agent " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 3000);
}

// Theorem thm:ori_con_flock: V_f = ½Σ‖ẽ_i‖² is non-increasing and ‖ẽ_i‖ → 0. 50 random starts,
// n = 3..8, static complete graph, κ = 2.5, paper gains (k_fv = 1, k_fω = 20, d* = 2), RK4
// dt = 0.01, horizon 3 s; measured worst final ‖ẽ‖ ≈ 1.6e-5, tolerance 1e-4.
TEST(OrientationBasedLaw, FlockingErrorConvergesFromRandomStarts) {
  Rng rng(778);
  const double dt = 0.01, T = 3.0;
  int fallbacks = 0;
  double worst = 0.0;
  for (int seed = 0; seed < 50; ++seed) {
    test::Group g;
    g.law = test::FollowerLaw::kBased;
    g.bg.k_fv = 1.0;
    g.bg.k_fomega = 20.0;  // the paper's gains (the library default k_fω is 1.0)
    g.bg.d_star = 2.0;
    g.field = test::random_field(rng, 2.5);
    const int n = 3 + static_cast<int>(rng.index(6));
    std::vector<test::Agent> x = test::random_agents(rng, n, 2.0);
    auto V = [&] {
      double s = 0.0;
      for (std::size_t i = 1; i < x.size(); ++i) s += 0.5 * test::e_tilde_of(g, x, i).squaredNorm();
      return s;
    };
    double V_prev = V();
    for (int k = 0; k < static_cast<int>(T / dt + 0.5); ++k) {
      g.rk4(x, dt);
      const double Vk = V();
      ASSERT_LE(Vk, V_prev * (1.0 + 1e-6) + 1e-12) << "seed " << seed << " step " << k;
      V_prev = Vk;
    }
    ASSERT_EQ(g.unsolved, 0) << "seed " << seed;
    fallbacks += g.fallbacks;
    for (std::size_t i = 1; i < x.size(); ++i) {
      const double e = test::e_tilde_of(g, x, i).norm();
      worst = std::max(worst, e);
      EXPECT_LT(e, 1e-4) << "seed " << seed << " agent " << i;
    }
  }
  RecordProperty("worst_final_e_tilde", std::to_string(worst));
  EXPECT_EQ(fallbacks, 0);
}

}  // namespace
}  // namespace flockbox
