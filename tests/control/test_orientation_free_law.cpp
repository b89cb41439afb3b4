#include "control/orientation_free_law.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "control/kinematic_fixture.hpp"

namespace flockbox {
namespace {

Mat2 spd_neg(double a, double b, double c) {  // −[[a, b], [b, c]], negative definite for a, c > |b|
  Mat2 H;
  H << -a, -b, -b, -c;
  return H;
}

NeighborMessage neighbor(int id, Vec2 grad, Mat2 hess, double v, double theta) {
  NeighborMessage m;
  m.id = id;
  m.grad = grad;
  m.hess = hess;
  m.v = v;
  m.theta = theta;
  return m;
}

// The paper's printed component form (eq:ori_free_error_v/w with P_ik and d = d_o) must equal ours.
TEST(OrientationFreeLaw, MatchesPaperComponentForm) {
  OrientationFreeGains g{5.0, 2.0, 0.1};
  OwnMeasurement s;
  s.grad = Vec2(0.3, -0.2);
  s.grad_offset = Vec2(0.5, -0.1);
  s.hess_offset = spd_neg(2.0, 0.5, 3.0);
  s.theta = 0.7;
  std::vector<NeighborMessage> nb = {neighbor(1, Vec2(3.0, 1.0), spd_neg(2.2, 0.4, 3.1), 0.8, -1.0),
                                     neighbor(2, Vec2(-1.0, 2.5), spd_neg(1.8, 0.6, 2.9), -0.3, 2.0)};
  const NominalCommand c = orientation_free_law(LocalView{s, nb}, g);

  const Vec2 m = (nb[0].grad + nb[1].grad) / 2.0;
  const double mu = (m - s.grad_offset).norm();
  const double e = mu - g.d_star;
  const double beta = std::atan2((m - s.grad_offset).y(), (m - s.grad_offset).x());
  const Vec2 o_e(std::cos(beta), std::sin(beta));
  const Vec2 o = heading(s.theta), op = heading_perp_cw(s.theta);
  const Mat2 Hinv = s.hess_offset.inverse();
  double v = g.K_f * e * o.dot(Hinv * o_e);
  double w = -g.K_f * e / g.d_o * op.dot(Hinv * o_e);
  for (const auto& k : nb) {
    const Mat2 P = Hinv * k.hess;
    v += 0.5 * k.v * o.dot(P * heading(k.theta));
    w -= 0.5 * k.v / g.d_o * op.dot(P * heading(k.theta));
  }
  EXPECT_NEAR(c.v, v, 1e-12);
  EXPECT_NEAR(c.omega, w, 1e-12);
  EXPECT_NEAR(c.e_io, e, 1e-14);
  EXPECT_NEAR(c.flock_err, std::abs(e), 1e-14);
  EXPECT_NEAR(c.mu_io, mu, 1e-14);
  EXPECT_NEAR(c.mu_i, (m - s.grad).norm(), 1e-14);
  EXPECT_FALSE(c.no_neighbors);
  EXPECT_FALSE(c.invalid_input);
}

TEST(OrientationFreeLaw, NoNeighbors) {
  OwnMeasurement s;
  s.hess_offset = spd_neg(2, 0, 2);
  const NominalCommand c = orientation_free_law(LocalView{s, {}}, DefaultOrientationFreeGains());
  EXPECT_TRUE(c.no_neighbors);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
}

TEST(OrientationFreeLaw, NonFiniteOrSingularInputIsFlagged) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  OwnMeasurement s;
  s.hess_offset = spd_neg(2, 0, 2);
  std::vector<NeighborMessage> nb = {neighbor(1, Vec2(1, 0), spd_neg(2, 0, 2), nan, 0.0)};
  NominalCommand c = orientation_free_law(LocalView{s, nb}, DefaultOrientationFreeGains());
  EXPECT_TRUE(c.invalid_input);
  EXPECT_EQ(c.v, 0.0);
  EXPECT_EQ(c.omega, 0.0);
  nb[0].v = 1.0;
  s.grad_offset.x() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(orientation_free_law(LocalView{s, nb}, DefaultOrientationFreeGains()).invalid_input);
  s.grad_offset = Vec2::Zero();
  s.hess_offset = Mat2::Zero();  // not invertible
  EXPECT_TRUE(orientation_free_law(LocalView{s, nb}, DefaultOrientationFreeGains()).invalid_input);
  s.hess_offset = spd_neg(2, 0, 2);
  EXPECT_FALSE(orientation_free_law(LocalView{s, nb}, DefaultOrientationFreeGains()).invalid_input);
  EXPECT_TRUE(orientation_free_law(LocalView{s, nb}, OrientationFreeGains{5, 2, 0.0}).invalid_input);
}

// μ_io = 0: atan2(0, 0) = 0, so o_e = [1, 0] and the output stays finite.
TEST(OrientationFreeLaw, ZeroMuUsesUnitX) {
  OrientationFreeGains g{5.0, 2.0, 0.1};
  OwnMeasurement s;
  s.grad_offset = Vec2(1.0, 2.0);
  s.hess_offset = spd_neg(2, 0, 4);
  s.theta = 0.0;
  std::vector<NeighborMessage> nb = {neighbor(1, Vec2(1.0, 2.0), spd_neg(2, 0, 4), 0.0, 0.0)};
  const NominalCommand c = orientation_free_law(LocalView{s, nb}, g);
  ASSERT_FALSE(c.invalid_input);
  EXPECT_DOUBLE_EQ(c.e_io, -2.0);
  // ṗ_io = H⁻¹ (5 · (−2) · [1, 0]) = [5, 0]; o = [1, 0] → v = 5, ω = 0.
  EXPECT_NEAR(c.v, 5.0, 1e-14);
  EXPECT_NEAR(c.omega, 0.0, 1e-14);
}

// Law-level: neighbours move with arbitrary v_k along o_k; ė_io = −K_f e_io at 1000 random views.
TEST(OrientationFreeLaw, ErrorRateIsMinusKfTimesErrorForArbitraryNeighbourSpeeds) {
  Rng rng(11);
  const OrientationFreeGains g = DefaultOrientationFreeGains();
  int checked = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    const test::QuadField f = test::random_field(rng, 1.0 + 4.0 * rng.uniform());
    const int n_nb = 1 + static_cast<int>(rng.index(6));
    std::vector<test::Agent> x = test::random_agents(rng, n_nb + 1, 3.0);  // x[0] is agent i
    std::vector<double> vk(x.size());
    std::vector<NeighborMessage> nb;
    for (int k = 1; k <= n_nb; ++k) {
      vk[static_cast<std::size_t>(k)] = rng.uniform(-3.0, 3.0);
      nb.push_back(neighbor(k, f.grad(x[static_cast<std::size_t>(k)].p), f.hess(),
                            vk[static_cast<std::size_t>(k)], x[static_cast<std::size_t>(k)].theta));
    }
    OwnMeasurement s;
    s.grad = f.grad(x[0].p);
    s.grad_offset = f.grad(x[0].p + g.d_o * heading(x[0].theta));
    s.hess_offset = f.hess();
    s.theta = x[0].theta;
    const NominalCommand c = orientation_free_law(LocalView{s, nb}, g);
    ASSERT_FALSE(c.invalid_input);
    if (c.mu_io < 0.1) continue;  // o_e is ill-conditioned near μ_io = 0
    test::Group grp;
    grp.field = f;
    grp.fg = g;
    auto moved = [&](double h) {
      std::vector<test::Agent> y = x;
      y[0].p += h * c.v * heading(x[0].theta);
      y[0].theta += h * c.omega;
      for (std::size_t k = 1; k < y.size(); ++k) y[k].p += h * vk[k] * heading(x[k].theta);
      return test::e_io_of(grp, y, 0);
    };
    const double h = 1e-6;
    const double fd = (moved(h) - moved(-h)) / (2 * h);
    const double rhs = -g.K_f * c.e_io;
    ASSERT_NEAR(fd, rhs, 1e-6 * (1.0 + std::abs(rhs))) << "trial " << trial;
    ++checked;
  }
  EXPECT_GT(checked, 900);
}

// Closed loop: leader on eq:SS, followers on the law, speeds from the fixed point.
TEST(OrientationFreeLaw, ClosedLoopErrorRateIsMinusKfTimesError) {
  Rng rng(12);
  int checked = 0;
  for (int trial = 0; trial < 300; ++trial) {
    test::Group g;
    g.field = test::random_field(rng, 2.5);
    const int n = 3 + static_cast<int>(rng.index(6));
    std::vector<test::Agent> x = test::random_agents(rng, n, 2.0);
    const auto cmd = g.commands(x);
    ASSERT_EQ(g.unsolved, 0);
    const test::Group::Deriv d = g.deriv(x);
    const double h = 1e-6;
    const auto xp = test::Group::add(x, d, h), xm = test::Group::add(x, d, -h);
    for (std::size_t i = 1; i < x.size(); ++i) {
      if (cmd[i].mu_io < 0.1) continue;
      const double fd = (test::e_io_of(g, xp, i) - test::e_io_of(g, xm, i)) / (2 * h);
      const double rhs = -g.fg.K_f * cmd[i].e_io;
      ASSERT_NEAR(fd, rhs, 1e-6 * (1.0 + std::abs(rhs))) << "trial " << trial << " agent " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

// Theorem thm:ori_uncon_flock: e_io(t) = e^{−K_f t} e_io(0). 50 random starts, n = 3..8, static
// complete graph, κ = 2.5, paper gains (K_f = 5, d* = 2, d_o = 0.1), RK4 dt = 0.01, horizon 3 s.
TEST(OrientationFreeLaw, FlockingErrorDecaysExponentiallyFromRandomStarts) {
  Rng rng(777);
  const double dt = 0.01, T = 3.0;
  int fallbacks = 0;
  for (int seed = 0; seed < 50; ++seed) {
    test::Group g;
    g.field = test::random_field(rng, 2.5);
    const int n = 3 + static_cast<int>(rng.index(6));
    std::vector<test::Agent> x = test::random_agents(rng, n, 2.0);
    std::vector<double> e0(x.size());
    for (std::size_t i = 1; i < x.size(); ++i) e0[i] = test::e_io_of(g, x, i);
    for (int k = 0; k < static_cast<int>(T / dt + 0.5); ++k) g.rk4(x, dt);
    ASSERT_EQ(g.unsolved, 0) << "seed " << seed;
    fallbacks += g.fallbacks;
    for (std::size_t i = 1; i < x.size(); ++i) {
      const double e = test::e_io_of(g, x, i);
      const double exact = e0[i] * std::exp(-g.fg.K_f * T);
      EXPECT_NEAR(e, exact, 1e-3 * std::abs(exact) + 1e-9) << "seed " << seed << " agent " << i;
      EXPECT_LT(std::abs(e), 1e-4) << "seed " << seed << " agent " << i;
    }
  }
  EXPECT_EQ(fallbacks, 0);  // Jacobi contracts here: the leader's speed anchors every row
}

}  // namespace
}  // namespace flockbox
