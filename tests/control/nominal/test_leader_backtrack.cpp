// leader_backtrack (control/nominal/leader_backtrack.cpp): the leader keeps its own path; held (asking to
// move, not moving, a kept edge stretched) for hold_time it backs along that path, newest point first, and the
// episode ends once the edges have relaxed after `distance` m retraced, or after max_time. Not held (a slack
// edge, a command that does not ask to move, a leader that moves): nothing changes.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/nominal/behaviour.hpp"
#include "only_behaviour.hpp"

namespace flockbox {
namespace {

constexpr LivenessBand kBand{2.0, 0.4, 0.002, 0.01, 0.9, 1.0};  // r, d_r, δ, dt, d*, flow speed
constexpr double kTaut = 1.95;   // μ ≥ r − δ − 0.1 (r − d_r) = 1.838: stretched
constexpr double kSlack = 1.0;   // μ ≤ r − δ − 0.3 (r − d_r) = 1.518: relaxed

LivenessOptions only_backtrack() { return only_behaviour(&LivenessOptions::leader_backtrack); }

struct Leader {
  LivenessOptions opt = only_backtrack();
  LivenessAgentState st;
  LivenessCounters cnt;

  // One call: the leader at p measuring speed v, its one (initial) neighbour at gradient distance mu.
  NominalCommand step(const Vec2& p, double v, double mu, double base_v = 0.5, double theta = 0.0) {
    OwnMeasurement self;
    self.id = 0;
    self.is_leader = true;
    self.hess = -Mat2::Identity();
    self.theta = theta;
    self.v = v;
    NeighborMessage nb;
    nb.id = 1;
    nb.grad = Vec2(mu, 0.0);
    nb.hess = -Mat2::Identity();
    const std::vector<NeighborMessage> nbs = {nb};
    NominalCommand base;
    base.v = base_v;
    FlowMessages flow;
    return liveness_nominal(LocalView{self, nbs}, base, opt, kBand, st, cnt, flow, {}, p, nullptr);
  }

  // The leader drives from (0, 0) to (3, 0) at 0.5 m/s (0.1 m a call), then stands there.
  void drive_in() {
    for (int k = 0; k <= 30; ++k) step(Vec2(0.1 * k, 0.0), 0.5, kTaut);
  }
  Vec2 planar(const NominalCommand& c, double theta = 0.0) const { return planar_of(theta, c.v, c.omega, opt.lookahead); }
};

int hold_steps(const LivenessOptions& o) { return static_cast<int>(std::ceil(o.backtrack.hold_time / kBand.dt)) + 1; }

TEST(LeaderBacktrack, AMovingLeaderKeepsItsPathAndItsCommand) {
  Leader L;
  L.opt.backtrack.spacing = 0.25;
  for (int k = 0; k <= 24; ++k) {  // 0.125 m a call (exact in binary)
    const NominalCommand c = L.step(Vec2(0.125 * k, 0.0), 0.5, kTaut);
    EXPECT_EQ(c.v, 0.5);
    EXPECT_EQ(c.omega, 0.0);
  }
  // A point every 0.25 m: 0, 0.25, ..., 3.0.
  ASSERT_EQ(L.st.backtrack.path.size(), 13u);
  for (std::size_t k = 0; k < 13; ++k) EXPECT_EQ(L.st.backtrack.path[k].x(), 0.25 * double(k)) << k;
  // The capacity keeps the newest points.
  L.opt.backtrack.capacity = 4;
  for (int k = 25; k <= 32; ++k) L.step(Vec2(0.125 * k, 0.0), 0.5, kTaut);
  ASSERT_EQ(L.st.backtrack.path.size(), 4u);
  EXPECT_EQ(L.st.backtrack.path.front().x(), 3.25);
  EXPECT_EQ(L.st.backtrack.path.back().x(), 4.0);
  EXPECT_EQ(L.cnt.backtracks, 0);
}

TEST(LeaderBacktrack, AHeldLeaderBacksAlongItsPathAfterHoldTime) {
  Leader L;
  L.drive_in();
  const Vec2 p(3.0, 0.0);
  const int n = hold_steps(L.opt);
  for (int k = 0; k < n - 2; ++k) EXPECT_EQ(L.step(p, 0.0, kTaut).v, 0.5) << k;  // held, not yet long enough
  NominalCommand c;
  for (int k = 0; k < 3; ++k) c = L.step(p, 0.0, kTaut);
  EXPECT_EQ(L.cnt.backtracks, 1);
  EXPECT_TRUE(L.st.backtrack.backing);
  // Toward the newest point farther than reach: (2.7, 0), straight back, at the backing speed.
  const Vec2 U = L.planar(c);
  EXPECT_NEAR(U.x(), -L.opt.backtrack.speed, 1e-9);
  EXPECT_NEAR(U.y(), 0.0, 1e-9);
  EXPECT_GT(L.cnt.backtrack_steps, 0);
}

TEST(LeaderBacktrack, ItRetracesThePathNewestFirstEvenAroundACorner) {
  Leader L;
  // In along x to (2, 0), then up along y to (2, 2): an L-shaped path.
  for (int k = 0; k <= 20; ++k) L.step(Vec2(0.1 * k, 0.0), 0.5, kTaut);
  for (int k = 1; k <= 20; ++k) L.step(Vec2(2.0, 0.1 * k), 0.5, kTaut);
  for (int k = 0; k < hold_steps(L.opt) + 1; ++k) L.step(Vec2(2.0, 2.0), 0.0, kTaut);
  ASSERT_TRUE(L.st.backtrack.backing);
  // Walk the leader along what it is told (1 cm a call, the edge still taut): down y first, then back along x.
  Vec2 p(2.0, 2.0);
  bool down_first = true, reached_corner = false;
  for (int k = 0; k < 5000 && L.st.backtrack.backing; ++k) {
    const Vec2 U = L.planar(L.step(p, 0.4, kTaut));
    if (p.y() > 0.6) down_first = down_first && U.y() < 0.0 && std::abs(U.x()) < 0.1 * U.norm();
    if (p.y() < 0.2) reached_corner = true;
    p += 0.01 * U / U.norm();
  }
  EXPECT_TRUE(down_first);
  EXPECT_TRUE(reached_corner);
  EXPECT_LT(p.x(), 1.9);  // then along x toward the start
}

TEST(LeaderBacktrack, TheEpisodeEndsOnceTheEdgeRelaxesAfterTheDistance) {
  Leader L;
  L.drive_in();
  for (int k = 0; k < hold_steps(L.opt) + 1; ++k) L.step(Vec2(3.0, 0.0), 0.0, kTaut);
  ASSERT_TRUE(L.st.backtrack.backing);
  // Relaxed at once, but the distance (1 m) is not yet retraced: it keeps backing.
  Vec2 p(3.0, 0.0);
  for (int k = 0; k < 50; ++k) {
    L.step(p, 0.4, kSlack);
    p.x() -= 0.01;
  }
  EXPECT_TRUE(L.st.backtrack.backing);
  NominalCommand c;
  for (int k = 0; k < 200 && L.st.backtrack.backing; ++k) {
    c = L.step(p, 0.4, kSlack);
    p.x() -= 0.01;
  }
  EXPECT_FALSE(L.st.backtrack.backing);
  EXPECT_GE(3.0 - p.x(), L.opt.backtrack.distance - 0.2);
  EXPECT_EQ(c.v, 0.5);  // the leader's own command again
  EXPECT_EQ(L.cnt.backtracks, 1);
}

TEST(LeaderBacktrack, TheEpisodeEndsAfterMaxTime) {
  Leader L;
  L.drive_in();
  for (int k = 0; k < hold_steps(L.opt) + 1; ++k) L.step(Vec2(3.0, 0.0), 0.0, kTaut);
  ASSERT_TRUE(L.st.backtrack.backing);
  const int n = static_cast<int>(L.opt.backtrack.max_time / kBand.dt) + 2;
  for (int k = 0; k < n; ++k) L.step(Vec2(3.0, 0.0) + Vec2(-1e-4 * k, 0.0), 0.0, kTaut);  // does not get anywhere
  EXPECT_FALSE(L.st.backtrack.backing);
}

TEST(LeaderBacktrack, ASlackEdgeAStillCommandOrAMovingLeaderIsNotHeld) {
  for (int variant = 0; variant < 3; ++variant) {
    Leader L;
    L.drive_in();
    for (int k = 0; k < 5 * hold_steps(L.opt); ++k) {
      const double mu = variant == 0 ? kSlack : kTaut;
      const double base_v = variant == 1 ? 0.0 : 0.5;  // at the source the leader does not ask to move
      const double v = variant == 2 ? 0.2 : 0.0;       // moving: not held
      const NominalCommand c = L.step(Vec2(3.0, 0.0), v, mu, base_v);
      ASSERT_EQ(c.v, base_v) << variant << " " << k;
    }
    EXPECT_EQ(L.cnt.backtracks, 0) << variant;
  }
}

TEST(LeaderBacktrack, FollowersAreUntouched) {
  LivenessOptions o = only_backtrack();
  LivenessAgentState st;
  LivenessCounters cnt;
  OwnMeasurement self;
  self.id = 1;
  self.hess = -Mat2::Identity();
  NeighborMessage nb;
  nb.id = 0;
  nb.is_leader = true;
  nb.grad = Vec2(kTaut, 0.0);
  nb.hess = -Mat2::Identity();
  const std::vector<NeighborMessage> nbs = {nb};
  NominalCommand base;
  base.v = 0.5;
  for (int k = 0; k < 5 * hold_steps(o); ++k) {
    FlowMessages flow;
    ASSERT_EQ(liveness_nominal(LocalView{self, nbs}, base, o, kBand, st, cnt, flow, {}, Vec2(0.1 * k, 0.0), nullptr).v, 0.5);
  }
  EXPECT_TRUE(st.backtrack.path.empty());
  EXPECT_EQ(cnt.backtracks, 0);
}

TEST(LeaderBacktrack, OptionsAreValidated) {
  LivenessOptions o;
  o.backtrack.release = 0.05;  // below stretch
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = LivenessOptions{};
  o.backtrack.capacity = 1;
  EXPECT_THROW(validate(o), std::invalid_argument);
  o = LivenessOptions{};
  EXPECT_NO_THROW(validate(o));
}

}  // namespace
}  // namespace flockbox
