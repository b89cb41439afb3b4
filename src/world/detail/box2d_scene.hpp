#pragma once
// INTERNAL to src/world: includes Box2D. Never include this from a public header or outside src/world.
// Builds the Box2D bodies shared by World and BareBox2dScene so both simulate the same scene.
#include <box2d/b2_distance.h>
#include <box2d/box2d.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "world/world_defs.hpp"

namespace flockbox::detail {

// Fixture user data: (index << 1) | kind. Obstacles are numbered first, then the 4 arena walls.
enum class FixtureKind : std::uintptr_t { kAgent = 0, kObstacle = 1 };
inline std::uintptr_t encode_tag(FixtureKind k, int index) {
  return (static_cast<std::uintptr_t>(index) << 1) | static_cast<std::uintptr_t>(k);
}
inline FixtureKind tag_kind(std::uintptr_t t) { return static_cast<FixtureKind>(t & 1u); }
inline int tag_index(std::uintptr_t t) { return static_cast<int>(t >> 1); }

// b2Fixture::GetUserData() has no const overload in 2.4.1; reading it does not mutate.
inline std::uintptr_t tag_of(const b2Fixture* f) { return const_cast<b2Fixture*>(f)->GetUserData().pointer; }

inline b2Vec2 to_b2(const Vec2& v) { return {static_cast<float>(v.x()), static_cast<float>(v.y())}; }
inline Vec2 from_b2(const b2Vec2& v) { return {v.x, v.y}; }

struct Box2dScene {
  std::unique_ptr<b2World> world;
  std::vector<b2Body*> agents;
  std::vector<double> agent_radius;  // m, as defined (double)
  std::vector<b2Body*> statics;      // obstacles [0, obstacle_count), then walls
  int obstacle_count = 0;
  int wall_count = 0;
  b2AABB static_bounds{};            // union of static AABBs; valid when !statics.empty()
};

/// Validates every def (std::invalid_argument) and creates the world: zero gravity, sleeping off.
Box2dScene build_box2d_scene(const WorldDef& def, std::span<const AgentBodyDef> agents,
                             std::span<const ObstacleDef> obstacles, const ArenaDef& arena);

/// Linear velocity v·o(θ) for a body, computed in double then rounded (shared so World and
/// BareBox2dScene produce bit-identical states).
inline b2Vec2 heading_velocity(double theta, double v) { return to_b2(v * heading(theta)); }

/// Box2D never wraps body angles; float32 loses resolution as they grow, so rewrap rarely (|θ| > 4π).
inline void rewrap_angles(const std::vector<b2Body*>& bodies) {
  for (b2Body* b : bodies) {
    const float a = b->GetAngle();
    if (std::abs(a) > 4.0f * b2_pi) b->SetTransform(b->GetPosition(), static_cast<float>(wrap_angle(a)));
  }
}

}  // namespace flockbox::detail
