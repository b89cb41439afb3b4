// trail_following (control/nominal/trail_following.cpp): the leader's crumbs, the relay of the freshest
// trail, and the roadmap rule (the farthest-along visible crumb at least `lag` behind the head), with a fake
// line-of-sight sensor (a wall segment). Seeded random trails for the rule's invariants.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "control/nominal/behaviour.hpp"
#include "core/random.hpp"
#include "only_behaviour.hpp"
#include "wall_sight.hpp"

namespace flockbox {
namespace {

constexpr LivenessBand kBand{2.0, 0.4, 0.002, 0.01, 0.9, 1.0};

LivenessOptions only_trail() { return only_behaviour(&LivenessOptions::trail_following); }

OwnMeasurement self_at(bool leader) {
  OwnMeasurement s;
  s.id = leader ? 0 : 1;
  s.is_leader = leader;
  s.hess = -Mat2::Identity();
  s.theta = 0.3;
  return s;
}

struct Step {
  NominalCommand out;
  const Trail* broadcast = nullptr;
};

Step call(const OwnMeasurement& self, const std::vector<NeighborMessage>& nbs, const NominalCommand& base,
          LivenessAgentState& st, std::span<const Trail> previous, const Vec2& p,
          std::span<const SensedObstacle> obstacles, const LineOfSight* sight, const LivenessOptions& o = only_trail()) {
  LivenessCounters cnt;
  FlowMessages flow;
  flow.trails_previous = previous;
  Step s;
  s.out = liveness_nominal(LocalView{self, nbs}, base, o, kBand, st, cnt, flow, obstacles, p, sight);
  s.broadcast = flow.trail;
  return s;
}

NeighborMessage far_neighbour(int id) {
  NeighborMessage nb;
  nb.id = id;
  nb.grad = Vec2(1.5, 0.0);  // μ = 1.5 > d*: no repulsion
  nb.hess = -Mat2::Identity();
  return nb;
}

TEST(TrailFollowing, TheLeaderDropsACrumbEverySpacingAndKeepsTheLastCapacity) {
  LivenessOptions o = only_trail();
  o.trail.capacity = 4;
  o.trail.crumb_spacing = 0.5;
  LivenessAgentState st;
  const std::vector<Trail> none(8);
  for (int k = 0; k <= 40; ++k) {  // 0.1 m per call: a crumb every 5 calls
    const Step s = call(self_at(true), {}, NominalCommand{}, st, none, Vec2(0.1 * k, 0.0), {}, nullptr, o);
    ASSERT_NE(s.broadcast, nullptr);
  }
  EXPECT_EQ(st.trail.count, 4);
  EXPECT_EQ(st.trail.newest, 8);  // crumbs at 0, 0.5, ..., 4.0: nine dropped
  for (int k = 0; k < 4; ++k) EXPECT_NEAR(st.trail.crumbs[k].x(), 2.5 + 0.5 * k, 1e-9) << k;
}

TEST(TrailFollowing, AFollowerKeepsTheFreshestTrailItHears) {
  std::vector<Trail> prev(8);
  prev[2].newest = 5;
  prev[2].count = 2;
  prev[2].crumbs[0] = Vec2(1, 0);
  prev[2].crumbs[1] = Vec2(2, 0);
  prev[3].newest = 3;  // older
  prev[3].count = 1;
  LivenessAgentState st;
  const Step s = call(self_at(false), {far_neighbour(2), far_neighbour(3)}, NominalCommand{}, st, prev,
                      Vec2::Zero(), {}, nullptr);
  EXPECT_EQ(st.trail.newest, 5);
  ASSERT_NE(s.broadcast, nullptr);
  EXPECT_EQ(s.broadcast->count, 2);
  // An older trail heard later does not replace it.
  prev[2].newest = 1;
  call(self_at(false), {far_neighbour(2), far_neighbour(3)}, NominalCommand{}, st, prev, Vec2::Zero(), {}, nullptr);
  EXPECT_EQ(st.trail.newest, 5);
}

// A trail along y = 0 from x = −3 through a doorway at x = 0 to x = 3; the wall x = 0 spans y ∈ [−5, −0.5].
struct Doorway {
  std::vector<Trail> prev = std::vector<Trail>(8);
  WallSight wall{Vec2(0.0, -5.0), Vec2(0.0, -0.5)};
  Doorway() {
    Trail& t = prev[2];
    for (int k = 0; k <= 12; ++k) t.crumbs[k] = Vec2(-3.0 + 0.5 * k, 0.0);
    t.count = 13;
    t.newest = 12;
  }
};

TEST(TrailFollowing, BehindAWallAFollowerHeadsForTheFarthestCrumbItSees) {
  Doorway d;
  const Vec2 p(-1.0, -2.0);  // behind the wall: the head (3, 0) is hidden
  const SensedObstacle near{7, Vec2(0.0, -2.0), 0.5};
  LivenessAgentState st;
  NominalCommand base;
  base.v = 0.3;
  const Step s = call(self_at(false), {far_neighbour(2)}, base, st, d.prev, p, std::span(&near, 1), &d.wall);
  const Vec2 U = planar_of(0.3, s.out.v, s.out.omega, only_trail().lookahead);
  // Crumbs x ≤ 0 on y = 0 are visible from p, crumbs x > 0 are not (the wall ends at y = −0.5): the
  // farthest visible one is (0, 0).
  const Vec2 want = (Vec2(0.0, 0.0) - p).normalized();
  EXPECT_NEAR(U.normalized().dot(want), 1.0, 1e-9);
  EXPECT_LE(U.norm(), kBand.flow_speed + 1e-12);
}

TEST(TrailFollowing, NothingChangesInTheOpenOrWhenTheHeadIsInSight) {
  Doorway d;
  NominalCommand base;
  base.v = 0.3;
  base.omega = 0.1;
  LivenessAgentState st;
  // No obstacle sensed.
  Step s = call(self_at(false), {far_neighbour(2)}, base, st, d.prev, Vec2(-1.0, -2.0), {}, &d.wall);
  EXPECT_EQ(s.out.v, base.v);
  EXPECT_EQ(s.out.omega, base.omega);
  // An obstacle near, but the head in sight (the agent is on the far side, y > −0.5 past the wall's end).
  const SensedObstacle near{7, Vec2(0.0, -0.5), 0.3};
  LivenessAgentState st2;
  s = call(self_at(false), {far_neighbour(2)}, base, st2, d.prev, Vec2(1.0, 0.2), std::span(&near, 1), &d.wall);
  EXPECT_EQ(s.out.v, base.v);
  EXPECT_EQ(s.out.omega, base.omega);
}

TEST(TrailFollowing, RandomTrailsTheChosenWayIsAlwaysClearAndAtMostTheFlowSpeed) {
  Rng rng(20261225);
  int engaged = 0;
  for (int trial = 0; trial < 1000; ++trial) {
    std::vector<Trail> prev(8);
    Trail& t = prev[2];
    Vec2 q(rng.uniform(-4, 4), rng.uniform(-4, 4));
    t.count = 2 + static_cast<int>(rng.index(20));
    for (int k = 0; k < t.count; ++k) {
      t.crumbs[k] = q;
      q += Vec2(rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6));
    }
    t.newest = t.count - 1;
    const WallSight wall(Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)), Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3)));
    const Vec2 p(rng.uniform(-4, 4), rng.uniform(-4, 4));
    const SensedObstacle near{7, p + Vec2(0.3, 0.0), 0.2};
    NominalCommand base;
    base.v = rng.uniform(-1.0, 3.0);
    LivenessAgentState st;
    const Step s = call(self_at(false), {far_neighbour(2)}, base, st, prev, p, std::span(&near, 1), &wall);
    const Vec2 U = planar_of(0.3, s.out.v, s.out.omega, only_trail().lookahead);
    if (s.out.v == base.v && s.out.omega == base.omega) continue;
    ++engaged;
    EXPECT_LE(U.norm(), kBand.flow_speed + 1e-9) << trial;
    // U points at a crumb the wall does not hide.
    bool at_visible = false;
    for (int k = 0; k < t.count; ++k) {
      const Vec2 to = t.crumbs[k] - p;
      if (to.norm() > 1e-9 && wall.clear(p, t.crumbs[k]) && U.normalized().dot(to.normalized()) > 1.0 - 1e-9)
        at_visible = true;
    }
    EXPECT_TRUE(at_visible) << trial;
  }
  EXPECT_GT(engaged, 40);  // the rule engaged in enough draws (the head hidden)
}

}  // namespace
}  // namespace flockbox
