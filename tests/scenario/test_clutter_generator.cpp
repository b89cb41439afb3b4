#include "scenario/clutter_generator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <numbers>
#include <vector>

namespace flockbox {
namespace {

using Kind = ObstacleDef::Kind;

std::vector<KeepOut> agents_and_source() {
  return {{{-6.0, -6.0}, 1.0}, {{-5.0, -6.0}, 0.8}, {{0.0, 0.0}, 0.5}, {{6.0, 6.0}, 1.5}};
}

void expect_inside(const ObstacleDef& o, const ClutterRegion& r) {
  if (o.kind == Kind::kCircle) {
    EXPECT_GE(o.center.x() - o.radius, r.min.x() - 1e-12);
    EXPECT_LE(o.center.x() + o.radius, r.max.x() + 1e-12);
    EXPECT_GE(o.center.y() - o.radius, r.min.y() - 1e-12);
    EXPECT_LE(o.center.y() + o.radius, r.max.y() + 1e-12);
  } else {
    const Vec2 u = heading(o.angle), v = perp_ccw(u);
    for (int sx : {-1, 1})
      for (int sy : {-1, 1}) {
        const Vec2 c = o.center + sx * o.half_extents.x() * u + sy * o.half_extents.y() * v;
        EXPECT_TRUE(c.x() >= r.min.x() - 1e-9 && c.x() <= r.max.x() + 1e-9 && c.y() >= r.min.y() - 1e-9 &&
                    c.y() <= r.max.y() + 1e-9);
      }
  }
}

double total_area(const std::vector<ObstacleDef>& v) {
  double a = 0.0;
  for (const auto& o : v) a += obstacle_area(o);
  return a;
}

TEST(Clearance, KnownValues) {
  ObstacleDef a, b;
  a.kind = b.kind = Kind::kBox;
  a.center = {0, 0};
  a.half_extents = {1, 1};
  b.center = {3, 0};
  b.half_extents = {0.5, 0.5};
  EXPECT_NEAR(obstacle_clearance(a, b), 1.5, 1e-12);
  b.angle = std::numbers::pi / 4;  // corner points at a: distance 3 − √2·0.5 − 1
  EXPECT_NEAR(obstacle_clearance(a, b), 2.0 - std::sqrt(0.5), 1e-12);
  b.center = {1.2, 0};
  EXPECT_LT(obstacle_clearance(a, b), 0.0);
  b.center = {2.5, 2.5};
  b.angle = 0;  // corner to corner
  EXPECT_NEAR(obstacle_clearance(a, b), std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(obstacle_clearance(a, KeepOut{{0, 3}, 1.0}), 1.0, 1e-12);
  EXPECT_NEAR(obstacle_clearance(a, KeepOut{{3, 3}, 1.0}), std::sqrt(8.0) - 1.0, 1e-12);
  EXPECT_LT(obstacle_clearance(a, KeepOut{{0, 0}, 0.1}), 0.0);  // disc inside the box
}

TEST(UniformClutter, MeetsDensityWithoutOverlapsAndRespectsKeepOut) {
  UniformClutterDef d = DefaultUniformClutterDef();
  d.density = 0.2;
  d.min_gap = 0.1;
  const auto keep = agents_and_source();
  const ClutterResult r = generate_uniform_clutter(d, keep, 42);
  ASSERT_TRUE(r.met) << r.message;
  EXPECT_NEAR(r.achieved_density, 0.2, 0.01);
  EXPECT_NEAR(total_area(r.obstacles) / 400.0, r.achieved_density, 1e-12);
  int boxes = 0;
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    boxes += r.obstacles[i].kind == Kind::kBox;
    expect_inside(r.obstacles[i], d.region);
    for (const KeepOut& k : keep) EXPECT_GE(obstacle_clearance(r.obstacles[i], k), -1e-12);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(obstacle_clearance(r.obstacles[i], r.obstacles[j]), 0.1 - 1e-9);
  }
  EXPECT_GT(boxes, 0);
  EXPECT_LT(boxes, static_cast<int>(r.obstacles.size()));
}

TEST(UniformClutter, DeterministicPerSeed) {
  UniformClutterDef d = DefaultUniformClutterDef();
  const auto a = generate_uniform_clutter(d, {}, 7), b = generate_uniform_clutter(d, {}, 7);
  const auto c = generate_uniform_clutter(d, {}, 8);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].center, b.obstacles[i].center);
    EXPECT_EQ(a.obstacles[i].radius, b.obstacles[i].radius);
  }
  EXPECT_NE(a.obstacles[0].center, c.obstacles[0].center);
}

TEST(UniformClutter, ImpossibleDensityReturnsWithMessage) {
  UniformClutterDef d = DefaultUniformClutterDef();
  d.density = 0.8;
  d.min_gap = 0.3;
  d.max_attempts = 3000;
  // Bounded work, not wall time: the generator stops at exactly max_attempts.
  const ClutterResult r = generate_uniform_clutter(d, agents_and_source(), 3);
  EXPECT_FALSE(r.met);
  EXPECT_EQ(r.attempts, 3000);
  EXPECT_LT(r.achieved_density, 0.8);
  EXPECT_GT(r.achieved_density, 0.05);
  EXPECT_NE(r.message.find("of requested 0.800 after 3000 attempts"), std::string::npos) << r.message;
}

TEST(UniformClutter, ZeroDensityIsEmpty) {
  UniformClutterDef d = DefaultUniformClutterDef();
  d.density = 0.0;
  const ClutterResult r = generate_uniform_clutter(d, {}, 1);
  EXPECT_TRUE(r.obstacles.empty());
  EXPECT_TRUE(r.met);
}

TEST(UniformClutter, ValidationNamesKey) {
  UniformClutterDef d = DefaultUniformClutterDef();
  d.radius_max = 0.1;
  try {
    generate_uniform_clutter(d, {}, 1);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("radius_max"), std::string::npos) << e.what();
  }
  d = DefaultUniformClutterDef();
  d.density = 0.95;
  EXPECT_THROW(generate_uniform_clutter(d, {}, 1), std::invalid_argument);
  std::vector<KeepOut> k{{{0, 0}, -1.0}};
  EXPECT_THROW(generate_uniform_clutter(DefaultUniformClutterDef(), k, 1), std::invalid_argument);
}

TEST(Forest, GapAndKeepOutAndSaturation) {
  ForestClutterDef d = DefaultForestClutterDef();
  d.saturate = true;
  d.max_attempts = 2000;
  const auto keep = agents_and_source();
  const ClutterResult r = generate_forest(d, keep, 11);
  EXPECT_TRUE(r.met);
  ASSERT_GT(r.obstacles.size(), 100u);
  for (std::size_t i = 0; i < r.obstacles.size(); ++i) {
    const auto& o = r.obstacles[i];
    EXPECT_EQ(o.kind, Kind::kCircle);
    EXPECT_GE(o.radius, d.radius_min);
    EXPECT_LE(o.radius, d.radius_max);
    expect_inside(o, d.region);
    for (const KeepOut& k : keep) EXPECT_GE(obstacle_clearance(o, k), 0.0);
    for (std::size_t j = 0; j < i; ++j) EXPECT_GE(obstacle_clearance(o, r.obstacles[j]), d.min_gap - 1e-12);
  }
  // A target below saturation is met, and less is placed.
  ForestClutterDef t = d;
  t.saturate = false;
  t.density = 0.5 * r.achieved_density;
  const ClutterResult half = generate_forest(t, keep, 11);
  EXPECT_TRUE(half.met) << half.message;
  EXPECT_NEAR(half.achieved_density, t.density, 0.005);
  // Above saturation it reports failure instead of hanging.
  t.density = std::min(0.85, 2.0 * r.achieved_density);
  const ClutterResult over = generate_forest(t, keep, 11);
  EXPECT_FALSE(over.met);
  EXPECT_NE(over.message.find("of requested"), std::string::npos);
}

TEST(Corridor, WallWithGapAndKeepOutCut) {
  CorridorClutterDef d = DefaultCorridorClutterDef();  // x = 0, y in [−10, 10], 2 m gap at y = 0
  ClutterResult r = generate_corridor(d, {}, 1);
  EXPECT_TRUE(r.met) << r.message;
  ASSERT_EQ(r.obstacles.size(), 2u);
  for (const auto& o : r.obstacles) {
    EXPECT_EQ(o.kind, Kind::kBox);
    EXPECT_NEAR(o.half_extents.x(), 4.5, 1e-12);  // along the wall (angle π/2)
    EXPECT_NEAR(o.half_extents.y(), 0.15, 1e-12);
    EXPECT_NEAR(std::abs(o.center.y()), 5.5, 1e-12);
  }
  EXPECT_NEAR(r.achieved_density, 18.0 * 0.3 / 400.0, 1e-12);
  // A keep-out on the wall cuts a third opening exactly tangent to it.
  const std::vector<KeepOut> keep{{{0.2, 5.0}, 0.5}};
  r = generate_corridor(d, keep, 1);
  EXPECT_FALSE(r.met);
  EXPECT_EQ(r.obstacles.size(), 3u);
  double min_clear = 1e9;
  for (const auto& o : r.obstacles) min_clear = std::min(min_clear, obstacle_clearance(o, keep[0]));
  EXPECT_NEAR(min_clear, 0.0, 1e-9);
  EXPECT_NE(r.message.find("1 keep-out cuts"), std::string::npos) << r.message;
  // A keep-out inside the requested gap does not count as a cut.
  r = generate_corridor(d, std::vector<KeepOut>{{{0.0, 0.0}, 0.5}}, 1);
  EXPECT_TRUE(r.met);
}

TEST(Corridor, RandomGapsAndParallelWalls) {
  CorridorClutterDef d = DefaultCorridorClutterDef();
  d.walls = CorridorWalls({-8, 0}, {8, 0}, 2.0);
  d.walls[0].random_gaps = 2;
  d.walls[0].random_gap_width_min = 1.0;
  d.walls[0].random_gap_width_max = 1.5;
  const ClutterResult r = generate_corridor(d, {}, 5);
  EXPECT_TRUE(r.met);
  EXPECT_EQ(r.obstacles.size(), 1u + 3u);  // wall 1 solid; wall 0 cut by 2 inner gaps (this seed)
  double len0 = 0.0;
  for (const auto& o : r.obstacles)
    if (o.center.y() > 0) len0 += 2.0 * o.half_extents.x();
  EXPECT_GT(len0, 16.0 - 3.0 - 1e-9);
  EXPECT_LT(len0, 16.0 - 2.0 + 1e-9);
}

TEST(ClutterJson, DispatchAndUnknownKeys) {
  const std::vector<KeepOut> keep{{{0, 0}, 1.0}};
  auto r = generate_clutter({{"type", "uniform"}, {"density", 0.1}, {"region", {{"min", {-5, -5}}, {"max", {5, 5}}}}},
                            keep, 3);
  EXPECT_TRUE(r.met);
  EXPECT_NEAR(r.achieved_density, 0.1, 0.01);
  r = generate_clutter({{"type", "forest"}, {"density", 0.05}, {"min_gap", 0.5}}, keep, 3);
  EXPECT_TRUE(r.met);
  r = generate_clutter({{"type", "corridor"}, {"corridor", {{"from", {-5, 0}}, {"to", {5, 0}}, {"width", 3.0}}}}, keep, 3);
  EXPECT_EQ(r.obstacles.size(), 2u);
  // The seed key overrides the passed seed.
  const auto s1 = generate_clutter({{"type", "forest"}, {"seed", 9}}, {}, 1);
  const auto s2 = generate_clutter({{"type", "forest"}, {"seed", 9}}, {}, 2);
  EXPECT_EQ(s1.obstacles[0].center, s2.obstacles[0].center);

  auto message = [&](const nlohmann::json& j) {
    try {
      generate_clutter(j, keep, 1);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"type", "uniform"}, {"densty", 0.1}}).find("clutter.densty"), std::string::npos);
  EXPECT_NE(message({{"type", "forest"}, {"box_fraction", 0.1}}).find("clutter.box_fraction"), std::string::npos);
  EXPECT_NE(message({{"type", "maze"}}).find("clutter.type"), std::string::npos);
  EXPECT_NE(message({{"density", 0.1}}).find("clutter.type"), std::string::npos);
  EXPECT_NE(message({{"type", "uniform"}, {"density", "high"}}).find("must be a number"), std::string::npos);
  EXPECT_NE(message({{"type", "uniform"}, {"region", {{"min", {0, 0}}, {"max", {0, 1}}}}}).find("region.max.x"),
            std::string::npos);
  EXPECT_NE(message({{"type", "corridor"}, {"walls", {{{"from", {0, 0}}, {"to", {1, 0}}, {"gap", 1}}}}})
                .find("clutter.walls[0].gap"),
            std::string::npos);
  // The one reader's formats: an unknown key lists the keys of its own object; a value names key, value, rule.
  EXPECT_EQ(message({{"type", "corridor"}, {"walls", {{{"from", {0, 0}}, {"to", {1, 0}}, {"gap", 1}}}}}),
            "clutter: unknown key 'clutter.walls[0].gap' (allowed here: from, gaps, random_gap_width_max, "
            "random_gap_width_min, random_gaps, to)");
  EXPECT_EQ(message({{"type", "forest"}, {"region", {{"min", {0, 0}}, {"max", {0, 2000}}}}}),
            "clutter: key 'clutter.region.max' = [0,2000]: must lie in the world extent |x|, |y| <= 1000 m");
  EXPECT_EQ(message({{"type", "forest"}, {"max_attempts", 10.0}}),
            "clutter: key 'clutter.max_attempts' = 10.0: must be an integer");
  // A null is the key left out, as clutter specs always read it.
  const auto with_null = generate_clutter({{"type", "forest"}, {"density", nullptr}, {"seed", 3}}, keep, 1);
  const auto without = generate_clutter({{"type", "forest"}, {"seed", 3}}, keep, 1);
  EXPECT_EQ(with_null.obstacles.size(), without.obstacles.size());
}

}  // namespace
}  // namespace flockbox
