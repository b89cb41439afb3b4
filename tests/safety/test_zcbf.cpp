// eq:CBF_hij and its Lie derivatives against central finite differences (docs/math.md).
#include "safety/zcbf.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/random.hpp"

namespace flockbox {
namespace {

// Rotated anisotropic quadratic J = −(p − c)ᵀ H (p − c): ∇J = −2H(p − c), ∇²J = −2H.
struct Field {
  Mat2 H;
  Vec2 c;
  Vec2 grad(const Vec2& p) const { return -2.0 * H * (p - c); }
  Mat2 hess() const { return -2.0 * H; }
};

Field random_field(Rng& rng) {
  const double phi = rng.uniform(0.0, 3.14159);
  Mat2 R;
  R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  const Vec2 lam(rng.uniform(0.3, 2.0), rng.uniform(0.3, 2.0));
  return {R * lam.asDiagonal() * R.transpose(), Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3))};
}

struct AgentState {
  Vec2 p;
  double theta;
  double v;
};

ZcbfTerms eval(const Field& f, const AgentState& i, const AgentState& j, const ZcbfParams& prm) {
  OwnMeasurement self;
  self.grad = f.grad(i.p);
  self.hess = f.hess();
  self.theta = i.theta;
  self.v = i.v;
  NeighborMessage nb;
  nb.grad = f.grad(j.p);
  nb.hess = f.hess();
  nb.theta = j.theta;
  nb.v = j.v;
  nb.rel_pos = j.p - i.p;
  return inter_agent_zcbf(self, nb, prm);
}

// Agent j placed so that μ_ij = mu_target along a random direction.
AgentState place_neighbor(const Field& f, const AgentState& i, double mu_target, Rng& rng) {
  const double ang = rng.uniform(-3.14159, 3.14159);
  const Vec2 u(std::cos(ang), std::sin(ang));
  const double scale = mu_target / (2.0 * f.H * u).norm();
  return {i.p + scale * u, rng.uniform(-3.14159, 3.14159), rng.uniform(-2.0, 2.0)};
}

TEST(Zcbf, LieDerivativesMatchFiniteDifferences) {
  Rng rng(20240601);
  const ZcbfParams prm{1.5, 0.3, 0.2};
  int checked = 0;
  for (int k = 0; k < 6000; ++k) {
    const Field f = random_field(rng);
    const AgentState i{Vec2(rng.uniform(-4, 4), rng.uniform(-4, 4)), rng.uniform(-3.14, 3.14), rng.uniform(-2, 2)};
    const double mu = rng.uniform(prm.d_r + 0.02, prm.r - 0.02);
    const AgentState j = place_neighbor(f, i, mu, rng);
    const ZcbfTerms t = eval(f, i, j, prm);
    ASSERT_EQ(t.flag, kZcbfRegular);
    ASSERT_NEAR(t.mu, mu, 1e-12);
    const double e = 1e-6;
    auto h_at = [&](const AgentState& s) { return eval(f, s, j, prm).h; };
    const Vec2 dir = i.v * heading(i.theta);  // Lf = ∂h/∂p_i · v o_i
    const double fd_lf = (h_at({i.p + e * dir, i.theta, i.v}) - h_at({i.p - e * dir, i.theta, i.v})) / (2 * e);
    const double fd_a = (h_at({i.p, i.theta, i.v + e}) - h_at({i.p, i.theta, i.v - e})) / (2 * e);
    const double fd_w = (h_at({i.p, i.theta + e, i.v}) - h_at({i.p, i.theta - e, i.v})) / (2 * e);
    const double scale = 1.0 + std::abs(t.h) / std::max(1e-3, t.d_ij);
    EXPECT_NEAR(t.Lf, fd_lf, 1e-5 * scale) << "k=" << k;
    EXPECT_NEAR(t.Lg_a, fd_a, 1e-6 * scale) << "k=" << k;
    EXPECT_NEAR(t.Lg_omega, fd_w, 1e-6 * scale) << "k=" << k;
    // Prop. pro:relative_degree: ε > 0 keeps Lg ≠ 0 in the band.
    EXPECT_GT(std::hypot(t.Lg_a, t.Lg_omega), 0.0);
    EXPECT_LT(t.Lg_a, 0.0);
    ++checked;
  }
  EXPECT_EQ(checked, 6000);
}

TEST(Zcbf, ClosedFormsAsInMathMd) {
  // Spot values: identity field, i at origin heading +x, j at (0.5, 0) heading +y.
  const Field f{Mat2::Identity(), Vec2::Zero()};
  const ZcbfParams prm{1.5, 0.3, 0.2};
  const AgentState i{Vec2::Zero(), 0.0, 1.0};
  const AgentState j{Vec2(0.5, 0.0), 1.5707963267948966, 0.5};
  const ZcbfTerms t = eval(f, i, j, prm);
  EXPECT_NEAR(t.mu, 1.0, 1e-14);
  EXPECT_NEAR(t.D, 0.5 * 0.7, 1e-14);
  EXPECT_NEAR(t.P_ij, 1.0 + 0.2, 1e-14);
  EXPECT_NEAR(t.P_ji, 0.0 + 0.1, 1e-14);
  EXPECT_NEAR(t.h, 0.35 * (std::exp(-1.2) + std::exp(-0.1)), 1e-14);
  EXPECT_NEAR(t.Lg_a, -0.35 * 0.2 * std::exp(-1.2), 1e-14);
  EXPECT_NEAR(t.Lg_omega, 0.0, 1e-14);  // ⟨[0, 1], [1, 0]⟩ = 0
}

TEST(Zcbf, InputTermsVanishLikeDAtBandEdgesButDriftDoesNot) {
  // docs/math.md: Lg and α(h) carry D; Lf → D′(μ)(∂μ/∂p_i · v o_i)(e^{−P_ij} + e^{−P_ji}) ≠ 0.
  const Field f{Mat2::Identity(), Vec2::Zero()};
  const ZcbfParams prm{1.5, 0.3, 0.2};
  for (const double edge : {prm.d_r, prm.r}) {
    double prev_lg = std::numeric_limits<double>::infinity();
    for (const double eta : {1e-2, 1e-4, 1e-6, 1e-8}) {
      const double mu = edge == prm.d_r ? edge + eta : edge - eta;
      // i heading toward j, diagonal to avoid symmetric zeros.
      const AgentState i{Vec2::Zero(), 0.3, 1.0};
      const AgentState j{Vec2(mu / 2.0, 0.0), 2.0, 0.4};
      const ZcbfTerms t = eval(f, i, j, prm);
      ASSERT_NEAR(t.mu, mu, 1e-13);
      const double lg = std::hypot(t.Lg_a, t.Lg_omega);
      EXPECT_LT(lg, prev_lg);
      EXPECT_LT(lg / std::abs(t.D), 1.0);  // Lg = O(D)
      EXPECT_LT(lg, 2.0 * eta);
      prev_lg = lg;
      // Drift limit, independent of D.
      const Vec2 dg = f.grad(j.p) - f.grad(i.p);
      const Vec2 dmu = -(f.hess().transpose() * dg) / t.mu;
      const double limit = (prm.r + prm.d_r - 2.0 * t.mu) * dmu.dot(i.v * heading(i.theta)) *
                           (std::exp(-t.P_ij) + std::exp(-t.P_ji));
      EXPECT_GT(std::abs(limit), 0.1);
      EXPECT_NEAR(t.Lf, limit, 10.0 * eta);
      EXPECT_GT(std::abs(t.Lf), 0.1);
    }
  }
}

TEST(Zcbf, DegenerateCasesAreFlaggedAndFinite) {
  const ZcbfParams prm{1.5, 0.3, 0.2};
  OwnMeasurement self;
  self.grad = Vec2(0.1, 0.2);
  self.hess = -2.0 * Mat2::Identity();
  self.v = 0.7;
  NeighborMessage nb;
  nb.grad = self.grad;
  nb.hess = self.hess;
  nb.rel_pos = Vec2::Zero();
  ZcbfTerms t = inter_agent_zcbf(self, nb, prm);
  EXPECT_TRUE(t.flag & kZcbfCoincident);
  EXPECT_TRUE(t.flag & kZcbfMuZero);
  EXPECT_TRUE(t.flag & kZcbfOutsideBand);
  EXPECT_TRUE(std::isfinite(t.h) && std::isfinite(t.Lf) && std::isfinite(t.Lg_a) && std::isfinite(t.Lg_omega));
  EXPECT_LT(t.h, 0.0);  // μ = 0 < d_r
  EXPECT_EQ(t.Lg_omega, 0.0);

  nb.grad = Vec2(std::numeric_limits<double>::quiet_NaN(), 0.0);
  nb.rel_pos = Vec2(1.0, 0.0);
  t = inter_agent_zcbf(self, nb, prm);
  EXPECT_EQ(t.flag, kZcbfNonFinite);
  EXPECT_EQ(t.h, -1.0);
  EXPECT_EQ(t.Lf, 0.0);
  EXPECT_EQ(t.Lg_a, 0.0);
  EXPECT_EQ(t.Lg_omega, 0.0);

  // Huge speed: exp overflow must not leak Inf/NaN.
  nb.grad = Vec2(0.8, 0.2);
  self.v = -1e6;
  t = inter_agent_zcbf(self, nb, prm);
  EXPECT_EQ(t.flag, kZcbfNonFinite);
  EXPECT_TRUE(std::isfinite(t.h));
}

TEST(Zcbf, NeighborDriftIsTheSwappedShare) {
  Rng rng(7);
  const ZcbfParams prm{1.5, 0.3, 0.2};
  for (int k = 0; k < 200; ++k) {
    const Field f = random_field(rng);
    const AgentState i{Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2)), rng.uniform(-3, 3), rng.uniform(-2, 2)};
    const AgentState j = place_neighbor(f, i, rng.uniform(0.4, 1.4), rng);
    OwnMeasurement self{};
    self.grad = f.grad(i.p);
    self.hess = f.hess();
    self.theta = i.theta;
    self.v = i.v;
    NeighborMessage nb{};
    nb.grad = f.grad(j.p);
    nb.hess = f.hess();
    nb.theta = j.theta;
    nb.v = j.v;
    nb.rel_pos = j.p - i.p;
    const double e = 1e-6;
    const Vec2 dir = j.v * heading(j.theta);
    const double fd = (eval(f, i, {j.p + e * dir, j.theta, j.v}, prm).h - eval(f, i, {j.p - e * dir, j.theta, j.v}, prm).h) / (2 * e);
    EXPECT_NEAR(inter_agent_zcbf_neighbor_drift(self, nb, prm), fd, 1e-5 * (1 + std::abs(fd)));
    // h symmetric.
    EXPECT_NEAR(eval(f, i, j, prm).h, eval(f, j, i, prm).h, 1e-13);
  }
}

}  // namespace
}  // namespace flockbox
