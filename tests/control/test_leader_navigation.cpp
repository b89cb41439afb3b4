// Boundary following for the leader (control/leader_navigation.hpp): nothing in free space; out of a
// U-shaped cup that projected gradient ascent cannot leave; leaves only beyond the hit point. A point
// agent moving at its planar velocity, walls as segments sensed within 2 m (seeded cups).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "control/leader_navigation.hpp"
#include "core/random.hpp"

namespace flockbox {
namespace {

constexpr double kRadius = 0.1, kRange = 2.0, kDt = 0.02;

struct Segment {
  Vec2 a, b;
};

// What the agent senses: the closest point of every wall within range, nearest first.
std::vector<SensedObstacle> sense(const std::vector<Segment>& walls, const Vec2& p) {
  std::vector<SensedObstacle> out;
  for (std::size_t k = 0; k < walls.size(); ++k) {
    const Vec2 ab = walls[k].b - walls[k].a;
    const double t = std::clamp((p - walls[k].a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const Vec2 q = walls[k].a + t * ab;
    const double d = (p - q).norm() - kRadius;
    if (d < kRange) out.push_back({static_cast<int>(k), q, d});
  }
  std::sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.distance < y.distance; });
  return out;
}

// A cup across the way to the source at the origin, opening toward the start at (x0, 0), x0 > 0.
std::vector<Segment> cup(double base_x, double half_width, double depth) {
  return {{{base_x, -half_width}, {base_x, half_width}},
          {{base_x, half_width}, {base_x + depth, half_width}},
          {{base_x, -half_width}, {base_x + depth, -half_width}}};
}

struct Outcome {
  double final_distance = 0.0;
  double min_clearance = 1e9;
  long hits = 0;
};

// J = −|p|²: ∇J = −2p, goal direction −p/|p|. Goal mode: speed along d with its inward parts removed near a
// wall (what the obstacle rows leave of it); follow mode: navigate's U.
Outcome drive(const std::vector<Segment>& walls, Vec2 p, bool with_navigation, double seconds) {
  NavigationOptions opt = DefaultNavigationOptionsDef();
  NavigationState st;
  Outcome out;
  for (double t = 0.0; t < seconds && p.norm() > 0.05; t += kDt) {
    const Vec2 grad = -2.0 * p;
    const Vec2 d = -p / p.norm();
    const std::vector<SensedObstacle> seen = sense(walls, p);
    Vec2 U;
    if (!(with_navigation && navigate(d, grad, p, seen, 0.5, kDt, opt, st, U))) {
      U = std::min(0.5, p.norm()) * d;
      for (const SensedObstacle& ob : seen) {
        const Vec2 n = (p - ob.closest_point).normalized();
        if (ob.distance < 0.15 && U.dot(n) < 0.0) U -= U.dot(n) * n;
      }
    }
    p += kDt * U;
    for (const SensedObstacle& ob : sense(walls, p)) out.min_clearance = std::min(out.min_clearance, ob.distance);
  }
  out.final_distance = p.norm();
  out.hits = st.hits;
  return out;
}

TEST(LeaderNavigation, NothingInFreeSpace) {
  Rng rng(3);
  NavigationOptions opt = DefaultNavigationOptionsDef();
  NavigationState st;
  Vec2 p(5.0, 1.0), U;
  for (int k = 0; k < 2000; ++k) {
    p += Vec2(rng.uniform(-0.01, 0.01), rng.uniform(-0.01, 0.01));  // stalled on purpose: still no obstacle
    ASSERT_FALSE(navigate(Vec2(1.0, 0.0), -2.0 * p, p, {}, 0.5, kDt, opt, st, U));
  }
  EXPECT_EQ(st.hits, 0);
}

TEST(LeaderNavigation, EscapesCupsThatGradientAscentCannot) {
  Rng rng(21);
  for (int seed = 0; seed < 20; ++seed) {
    const double base = rng.uniform(2.0, 3.0), half = rng.uniform(1.0, 2.0), depth = rng.uniform(1.0, 2.0);
    const Vec2 start(base + depth + rng.uniform(0.5, 2.0), rng.uniform(-0.6, 0.6) * half);
    const auto walls = cup(base, half, depth);
    const Outcome plain = drive(walls, start, false, 60.0);
    const Outcome nav = drive(walls, start, true, 60.0);
    EXPECT_GT(plain.final_distance, base - 0.5) << "seed " << seed << ": the plain ascent should stay in the cup";
    EXPECT_LT(nav.final_distance, 0.1) << "seed " << seed;
    EXPECT_GE(nav.hits, 1) << "seed " << seed;
    EXPECT_GT(nav.min_clearance, 0.1) << "seed " << seed << ": the boundary is followed at a distance";
  }
}

TEST(LeaderNavigation, LeavesOnlyBeyondTheHitPoint) {
  NavigationOptions opt = DefaultNavigationOptionsDef();
  const auto walls = cup(2.0, 1.5, 1.5);
  NavigationState st;
  Vec2 p(4.5, 0.2);
  bool was_following = false;
  int leaves = 0;
  for (double t = 0.0; t < 60.0 && p.norm() > 0.05; t += kDt) {
    const Vec2 d = -p / p.norm();
    Vec2 U;
    const double hit = st.j_hit;
    if (navigate(d, -2.0 * p, p, sense(walls, p), 0.5, kDt, opt, st, U)) {
      was_following = true;
    } else {
      if (was_following) {
        ++leaves;
        EXPECT_GT(st.j_est, hit) << "left at J_est " << st.j_est << " below the hit's " << hit;
        // With J = −|p|² the estimate is exact up to the start's value.
        EXPECT_NEAR(st.j_est, -p.squaredNorm() + 4.5 * 4.5 + 0.04, 1e-9);
      }
      was_following = false;
      U = std::min(0.5, p.norm()) * d;
      for (const SensedObstacle& ob : sense(walls, p)) {
        const Vec2 n = (p - ob.closest_point).normalized();
        if (ob.distance < 0.15 && U.dot(n) < 0.0) U -= U.dot(n) * n;
      }
    }
    p += kDt * U;
  }
  EXPECT_GE(leaves, 1);
  EXPECT_LT(p.norm(), 0.1);
}

TEST(LeaderNavigation, ValidateNamesTheField) {
  NavigationOptions o = DefaultNavigationOptionsDef();
  EXPECT_NO_THROW(validate(o));
  o.follow_distance = o.hit_range;
  try {
    validate(o);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("follow_distance"), std::string::npos);
  }
  o = DefaultNavigationOptionsDef();
  o.stall_time = 0.0;
  EXPECT_THROW(validate(o), std::invalid_argument);
}

}  // namespace
}  // namespace flockbox
