// flockbox-mode nominal additions (control/liveness_nominal.hpp): the terms vanish in the band's
// interior, point the right way at the band ends, the leader's pace bounds μ̇, and deadlocks are
// detected and resolved. Seeded random states (many per property).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "control/liveness_nominal.hpp"
#include "core/random.hpp"

namespace flockbox {
namespace {

constexpr LivenessBand kBand{2.0, 0.4, 0.002, 0.01};

Mat2 random_hessian(Rng& rng) {
  const double l1 = rng.uniform(0.5, 1.5), l2 = l1 * rng.uniform(0.35, 0.9), a = rng.uniform(0.0, 3.14159);
  Mat2 R;
  R << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  return -2.0 * R * Vec2(l1, l2).asDiagonal() * R.transpose();
}

struct Case {
  OwnMeasurement self;
  std::vector<NeighborMessage> nbs;
};

// Agent at the origin of gradient space, neighbours at gradient distances mu[k] (random directions).
Case make_case(Rng& rng, const std::vector<double>& mu, bool self_leader, bool nb_leader) {
  Case c;
  c.self.grad = Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3));
  c.self.hess = random_hessian(rng);
  c.self.theta = rng.uniform(-3.14, 3.14);
  c.self.v = rng.uniform(-0.5, 0.5);
  c.self.is_leader = self_leader;
  for (std::size_t k = 0; k < mu.size(); ++k) {
    NeighborMessage nb;
    nb.id = static_cast<int>(k) + 1;
    nb.grad = c.self.grad + mu[k] * heading(rng.uniform(-3.14, 3.14));
    nb.hess = c.self.hess;
    nb.theta = rng.uniform(-3.14, 3.14);
    nb.v = rng.uniform(-0.5, 0.5);
    nb.is_leader = nb_leader && k == 0;
    c.nbs.push_back(nb);
  }
  return c;
}

LivenessOptions terms_only() {
  LivenessOptions o = DefaultLivenessOptionsDef();
  o.deadlock_escape = false;
  return o;
}

TEST(LivenessNominal, TermsVanishInTheBandInterior) {
  Rng rng(11);
  const LivenessOptions o = terms_only();
  const double W = kBand.r - kBand.d_r;
  for (int t = 0; t < 500; ++t) {
    std::vector<double> mu;
    for (int k = 0; k < 4; ++k)
      mu.push_back(rng.uniform(kBand.d_r + kBand.delta + o.zone_lower * kBand.d_r + 1e-9, kBand.r - kBand.delta - o.zone * W - 1e-9));
    const Case c = make_case(rng, mu, t % 2 == 0, true);
    NominalCommand base;
    base.v = rng.uniform(-1, 1);
    base.omega = rng.uniform(-1, 1);
    LivenessAgentState st;
    LivenessCounters cnt;
    // Pacing may still bind for the leader when the neighbours move away fast; test the follower terms here.
    LivenessOptions of = o;
    of.leader_pacing = false;
    const NominalCommand out = liveness_nominal(LocalView{c.self, c.nbs}, base, of, kBand, st, cnt);
    EXPECT_EQ(out.v, base.v);
    EXPECT_EQ(out.omega, base.omega);
  }
}

// The planar velocity of the added term (v along o, the rest through ω with the lookahead) moves ∇J_i:
// recover q from (Δv, Δω) and check the sign of dμ/dt = −⟨x̂, ∇²J_i q⟩ for a single active edge.
TEST(LivenessNominal, UpperEndPullsTheFollowerLowerEndPushesEveryone) {
  Rng rng(12);
  LivenessOptions o = terms_only();
  o.leader_pacing = false;
  const double W = kBand.r - kBand.d_r;
  for (int t = 0; t < 400; ++t) {
    const bool upper = t % 2 == 0;
    const double mu0 = upper ? rng.uniform(kBand.r - kBand.delta - 0.2 * W, kBand.r - kBand.delta)
                             : rng.uniform(kBand.d_r + kBand.delta, kBand.d_r + kBand.delta + 0.8 * o.zone_lower * kBand.d_r);
    const Case c = make_case(rng, {mu0}, !upper && t % 4 == 1, upper);
    NominalCommand base;
    LivenessAgentState st;
    LivenessCounters cnt;
    const NominalCommand out = liveness_nominal(LocalView{c.self, c.nbs}, base, o, kBand, st, cnt);
    const Vec2 q = out.v * heading(c.self.theta) - out.omega * o.lookahead * heading_perp_cw(c.self.theta);
    const Vec2 x = c.nbs[0].grad - c.self.grad;
    const double mu_dot = -(x / x.norm()).dot(c.self.hess * q);
    if (upper) EXPECT_LT(mu_dot, 0.0) << "case " << t;
    else EXPECT_GT(mu_dot, 0.0) << "case " << t;
    EXPECT_EQ(cnt.restore_steps, 1);
  }
}

TEST(LivenessNominal, LeaderPaceBoundsTheGrowthOfEveryEdge) {
  Rng rng(13);
  LivenessOptions o = terms_only();
  o.band_restoring = false;
  const double W = kBand.r - kBand.d_r;
  const double mu_pace = kBand.r - kBand.delta - o.pace_margin * W;
  int paced = 0;
  for (int t = 0; t < 500; ++t) {
    std::vector<double> mu;
    for (int k = 0; k < 3; ++k) mu.push_back(rng.uniform(kBand.d_r + kBand.delta, kBand.r - kBand.delta));
    const Case c = make_case(rng, mu, true, false);
    NominalCommand base;
    base.v = rng.uniform(-3, 3);
    LivenessAgentState st;
    LivenessCounters cnt;
    const NominalCommand out = liveness_nominal(LocalView{c.self, c.nbs}, base, o, kBand, st, cnt);
    EXPECT_LE(std::abs(out.v), std::abs(base.v));
    EXPECT_GE(out.v * base.v, 0.0);
    paced += static_cast<int>(cnt.paced_steps);
    for (const auto& nb : c.nbs) {
      const Vec2 x = nb.grad - c.self.grad;
      const Vec2 xh = x / x.norm();
      const double mu_dot = xh.dot(nb.hess * heading(nb.theta) * nb.v - c.self.hess * heading(c.self.theta) * out.v);
      const double bound = std::max(o.pace_gain * (mu_pace - x.norm()), xh.dot(nb.hess * heading(nb.theta) * nb.v));
      EXPECT_LE(mu_dot, bound + 1e-9) << "case " << t;
    }
  }
  EXPECT_GT(paced, 50);  // the cap is exercised
}

TEST(LivenessNominal, DeadlockIsDetectedPerturbedAndResolved) {
  Rng rng(14);
  LivenessOptions o = DefaultLivenessOptionsDef();
  o.band_restoring = o.leader_pacing = false;
  Case c = make_case(rng, {1.0}, false, false);
  NominalCommand base;
  base.v = 1.0;
  base.omega = 0.3;
  LivenessAgentState st;
  LivenessCounters cnt;
  c.self.v = 0.0;  // wants 1 m/s, stays still
  const int detect_steps = static_cast<int>(std::ceil(o.detect_time / kBand.dt)) + 1;
  NominalCommand out;
  for (int k = 0; k < detect_steps; ++k) out = liveness_nominal(LocalView{c.self, c.nbs}, base, o, kBand, st, cnt);
  EXPECT_EQ(cnt.deadlocks_detected, 1);
  EXPECT_EQ(out.omega, -o.escape_turn);  // right-hand turn
  c.self.v = 0.5;  // now it moves
  for (int k = 0; k < static_cast<int>(o.resolve_time / kBand.dt) + 2; ++k)
    out = liveness_nominal(LocalView{c.self, c.nbs}, base, o, kBand, st, cnt);
  EXPECT_EQ(cnt.deadlocks_resolved, 1);
  EXPECT_GT(cnt.escape_steps, 0);
}

TEST(LivenessNominal, ValidateNamesTheField) {
  LivenessOptions o = DefaultLivenessOptionsDef();
  o.zone = 0.7;
  try {
    validate(o);
    FAIL() << "zone = 0.7 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("zone=0.7"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(validate(DefaultLivenessOptionsDef()));
  EXPECT_THROW(LivenessExtension(DefaultLivenessOptionsDef(), kBand, -1), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
