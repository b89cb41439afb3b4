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

constexpr LivenessBand kBand{2.0, 0.4, 0.002, 0.01, 0.9, 1.0};

// One call with no flow received (every neighbour broadcast 0 the step before).
NominalCommand call(const LocalView& view, const NominalCommand& base, const LivenessOptions& o, LivenessAgentState& st,
                    LivenessCounters& cnt) {
  FlowMessages flow;
  return liveness_nominal(view, base, o, kBand, st, cnt, flow);
}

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
  o.flock_spacing = false;
  o.leader_newton = false;
  o.obstacle_detour = false;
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
    const NominalCommand out = call(LocalView{c.self, c.nbs}, base, of, st, cnt);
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
    const NominalCommand out = call(LocalView{c.self, c.nbs}, base, o, st, cnt);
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
    const NominalCommand out = call(LocalView{c.self, c.nbs}, base, o, st, cnt);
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
  LivenessOptions o = terms_only();
  o.deadlock_escape = true;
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
  for (int k = 0; k < detect_steps; ++k) out = call(LocalView{c.self, c.nbs}, base, o, st, cnt);
  EXPECT_EQ(cnt.deadlocks_detected, 1);
  EXPECT_EQ(out.omega, base.omega - o.escape_turn);  // a right-hand turn bias on top of the nominal
  c.self.v = 0.5;  // now it moves
  for (int k = 0; k < static_cast<int>(o.resolve_time / kBand.dt) + 2; ++k)
    out = call(LocalView{c.self, c.nbs}, base, o, st, cnt);
  EXPECT_EQ(cnt.deadlocks_resolved, 1);
  EXPECT_GT(cnt.escape_steps, 0);
}

// flock_spacing: the flow is a consensus with the leader as a stubborn agent. On a random chain of agents
// (each seeing its two chain neighbours) the broadcasts converge to the leader's f_L = ∇²J_L o_L v.
TEST(LivenessNominal, FlowConvergesToTheLeadersAlongAChain) {
  Rng rng(21);
  LivenessOptions o = terms_only();
  o.flock_spacing = true;
  o.leader_pacing = false;
  for (int t = 0; t < 20; ++t) {
    const int n = 3 + t % 6;
    const Mat2 H = random_hessian(rng);
    std::vector<OwnMeasurement> self(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i) {
      self[i].id = i;
      self[i].grad = Vec2(0.8 * i, rng.uniform(-0.1, 0.1));  // gradient distance ≈ 0.8 between chain links
      self[i].hess = H;
      self[i].theta = rng.uniform(-3.14, 3.14);
      self[i].is_leader = i == 0;
    }
    std::vector<std::vector<NeighborMessage>> nbs(static_cast<std::size_t>(n));
    for (int i = 0; i < n; ++i)
      for (int j : {i - 1, i + 1}) {
        if (j < 0 || j >= n) continue;
        NeighborMessage m;
        m.id = j;
        m.grad = self[j].grad;
        m.hess = H;
        m.theta = self[j].theta;
        m.is_leader = j == 0;
        nbs[i].push_back(m);
      }
    std::vector<LivenessAgentState> st(static_cast<std::size_t>(n));
    LivenessCounters cnt;
    std::vector<Vec2> prev(static_cast<std::size_t>(n), Vec2::Zero()), next = prev;
    NominalCommand lead;
    lead.v = rng.uniform(0.2, 0.8);  // below flow_speed: not clipped
    const Vec2 fL = H * heading(self[0].theta) * lead.v;
    for (int step = 0; step < 3000; ++step) {
      for (int i = 0; i < n; ++i) {
        for (NeighborMessage& m : nbs[i]) m.flow = prev[static_cast<std::size_t>(m.id)];  // the relay rides the message
        FlowMessages flow;
        liveness_nominal(LocalView{self[i], nbs[i]}, i == 0 ? lead : NominalCommand{}, o, kBand, st[i], cnt, flow);
        next[i] = flow.broadcast;
      }
      prev.swap(next);
    }
    for (int i = 0; i < n; ++i) EXPECT_LT((prev[i] - fL).norm(), 1e-6 * (1.0 + fL.norm())) << "chain " << t << " agent " << i;
  }
}

// flock_spacing: with no flow, a follower's planned ∇J-velocity pushes away from a neighbour closer than d*,
// pulls toward an initial neighbour farther than d*, and ignores a new (non-initial) neighbour beyond d*.
TEST(LivenessNominal, SpacingRepelsBelowDStarAndPullsOnlyInitialEdges) {
  Rng rng(22);
  LivenessOptions o = terms_only();
  o.flock_spacing = true;
  for (int t = 0; t < 300; ++t) {
    const int kind = t % 3;  // 0 close, 1 far initial, 2 far and new
    const double mu = kind == 0 ? rng.uniform(0.45, 0.85) : rng.uniform(0.95, 1.5);
    Case c = make_case(rng, {mu}, false, false);
    c.self.grad += Vec2(5.0, 5.0);  // far from the source: no source term
    c.nbs[0].grad += Vec2(5.0, 5.0);
    LivenessAgentState st;
    LivenessCounters cnt;
    if (kind == 2) call(LocalView{c.self, {}}, NominalCommand{}, o, st, cnt);  // first call without it: not initial
    const NominalCommand out = call(LocalView{c.self, c.nbs}, NominalCommand{}, o, st, cnt);
    const Vec2 q = out.v * heading(c.self.theta) - out.omega * o.lookahead * heading_perp_cw(c.self.theta);
    const Vec2 x = c.nbs[0].grad - c.self.grad;
    const double mu_dot = -(x / x.norm()).dot(c.self.hess * q);
    if (kind == 0) EXPECT_GT(mu_dot, 0.0) << "case " << t;
    if (kind == 1) EXPECT_LT(mu_dot, 0.0) << "case " << t;
    if (kind == 2) EXPECT_NEAR(q.norm(), 0.0, 1e-12) << "case " << t;
  }
}

// flock_spacing: a follower within d* of the source (∇J = 0, the leader's goal) moves away from it.
TEST(LivenessNominal, FollowersKeepDStarFromTheSource) {
  Rng rng(23);
  LivenessOptions o = terms_only();
  o.flock_spacing = true;
  for (int t = 0; t < 200; ++t) {
    Case c = make_case(rng, {kBand.d_star}, false, false);  // the neighbour at exactly d*: no spacing term
    c.self.grad = rng.uniform(0.05, 0.85) * heading(rng.uniform(-3.14, 3.14));
    c.nbs[0].grad = c.self.grad + kBand.d_star * heading(rng.uniform(-3.14, 3.14));
    LivenessAgentState st;
    LivenessCounters cnt;
    const NominalCommand out = call(LocalView{c.self, c.nbs}, NominalCommand{}, o, st, cnt);
    const Vec2 q = out.v * heading(c.self.theta) - out.omega * o.lookahead * heading_perp_cw(c.self.theta);
    const double g_dot = c.self.grad.normalized().dot(c.self.hess * q);  // d‖∇J_i‖/dt
    EXPECT_GT(g_dot, 0.0) << "case " << t;
  }
}

// leader_newton: in a quadratic field the Newton offset is the vector to the source, so a leader facing
// within 90° of it drives toward the source and turns toward it.
TEST(LivenessNominal, NewtonLeaderHeadsForTheSource) {
  Rng rng(24);
  LivenessOptions o = terms_only();
  o.leader_newton = true;
  for (int t = 0; t < 300; ++t) {
    Case c = make_case(rng, {}, true, false);
    const Vec2 to_source(rng.uniform(-5, 5), rng.uniform(-5, 5));
    c.self.grad = -c.self.hess * to_source;  // ∇J = ∇²J (p − c) with p − c = −to_source
    LivenessAgentState st;
    LivenessCounters cnt;
    const NominalCommand out = call(LocalView{c.self, c.nbs}, NominalCommand{}, o, st, cnt);
    const Vec2 h = heading(c.self.theta);
    const double along = h.dot(to_source), across = perp_ccw(h).dot(to_source);
    EXPECT_GE(out.v * along, 0.0) << "case " << t;
    EXPECT_LE(std::abs(out.v), kBand.flow_speed + 1e-12);
    EXPECT_GE(out.omega * across, 0.0) << "case " << t;
  }
}

// obstacle_detour: at the margin (w = 1) the planned motion keeps its length and loses every inward part;
// beyond detour_range nothing changes.
TEST(LivenessNominal, DetourRemovesTheInwardPartOfThePlannedMotion) {
  Rng rng(25);
  LivenessOptions o = terms_only();
  o.obstacle_detour = true;
  for (int t = 0; t < 300; ++t) {
    Case c = make_case(rng, {}, t % 2 == 0, false);
    const Vec2 p(rng.uniform(-2, 2), rng.uniform(-2, 2));
    const Vec2 n = heading(rng.uniform(-3.14, 3.14));  // outward normal at the closest point
    SensedObstacle ob;
    ob.id = 0;
    ob.closest_point = p - 0.3 * n;
    ob.distance = t % 3 == 0 ? 0.0 : o.detour_range + 0.1;
    NominalCommand base;
    base.v = rng.uniform(-1, 1);
    base.omega = rng.uniform(-2, 2);
    LivenessAgentState st;
    LivenessCounters cnt;
    FlowMessages flow;
    const SensedObstacle obs[] = {ob};
    const NominalCommand out = liveness_nominal(LocalView{c.self, c.nbs}, base, o, kBand, st, cnt, flow, obs, p);
    const Vec2 h = heading(c.self.theta), hp = heading_perp_cw(c.self.theta);
    const Vec2 U = base.v * h - base.omega * o.lookahead * hp, D = out.v * h - out.omega * o.lookahead * hp;
    if (ob.distance > o.detour_range || U.dot(n) >= 0.0) {
      EXPECT_EQ(out.v, base.v);
      EXPECT_EQ(out.omega, base.omega);
    } else {
      EXPECT_NEAR(D.dot(n), 0.0, 1e-9) << "case " << t;
      EXPECT_NEAR(D.norm(), U.norm(), 1e-9) << "case " << t;
    }
  }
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
