// Internal builder shared by World and BareBox2dScene (see detail/box2d_scene.hpp).
#include "world/detail/box2d_scene.hpp"

#include <sstream>
#include <stdexcept>

namespace flockbox::detail {

namespace {

void check_inside_arena(const AgentBodyDef& a, int i, const ArenaDef& arena) {
  if (!arena.enabled) return;
  const double x = a.position.x(), y = a.position.y(), r = a.radius;
  if (x - r < arena.xmin || x + r > arena.xmax || y - r < arena.ymin || y + r > arena.ymax) {
    std::ostringstream m;
    m << "agent " << i << " at (" << x << ", " << y << ") with radius " << r << " is not inside the arena x ["
      << arena.xmin << ", " << arena.xmax << "], y [" << arena.ymin << ", " << arena.ymax << "]";
    throw std::invalid_argument(m.str());
  }
}

b2Body* add_static(b2World& world, const b2Shape& shape, int index, const WorldDef& def) {
  b2BodyDef bd;
  bd.type = b2_staticBody;
  b2Body* body = world.CreateBody(&bd);
  b2FixtureDef fd;
  fd.shape = &shape;
  fd.friction = static_cast<float>(def.friction);
  fd.restitution = static_cast<float>(def.restitution);
  fd.userData.pointer = encode_tag(FixtureKind::kObstacle, index);
  body->CreateFixture(&fd);
  return body;
}

// Agents are the only dynamic shapes and they are circles, so static polygons need no
// b2_polygonRadius skin: radius 0 makes contacts, distances and ray casts use the exact outline.
b2PolygonShape box_shape(double hx, double hy, const Vec2& c, double angle) {
  b2PolygonShape s;
  s.SetAsBox(static_cast<float>(hx), static_cast<float>(hy), to_b2(c), static_cast<float>(angle));
  s.m_radius = 0.0f;
  return s;
}

}  // namespace

Box2dScene build_box2d_scene(const WorldDef& def, std::span<const AgentBodyDef> agents,
                             std::span<const ObstacleDef> obstacles, const ArenaDef& arena) {
  validate(def);
  validate(arena);
  for (std::size_t i = 0; i < agents.size(); ++i) {
    validate(agents[i], static_cast<int>(i));
    check_inside_arena(agents[i], static_cast<int>(i), arena);
  }
  for (std::size_t k = 0; k < obstacles.size(); ++k) validate(obstacles[k], static_cast<int>(k));

  Box2dScene scene;
  scene.world = std::make_unique<b2World>(b2Vec2(0.0f, 0.0f));
  b2World& world = *scene.world;
  world.SetAllowSleeping(false);
  world.SetContinuousPhysics(true);

  scene.agents.reserve(agents.size());
  for (std::size_t i = 0; i < agents.size(); ++i) {
    const AgentBodyDef& a = agents[i];
    b2BodyDef bd;
    bd.type = b2_dynamicBody;
    bd.position = to_b2(a.position);
    bd.angle = static_cast<float>(a.theta);
    bd.linearVelocity = heading_velocity(a.theta, a.v0);
    bd.angularVelocity = 0.0f;
    bd.linearDamping = 0.0f;
    bd.angularDamping = 0.0f;
    bd.allowSleep = false;
    bd.awake = true;
    bd.fixedRotation = false;
    bd.bullet = false;
    b2Body* body = world.CreateBody(&bd);
    b2CircleShape circle;
    circle.m_radius = static_cast<float>(a.radius);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.density = static_cast<float>(a.density);
    fd.friction = static_cast<float>(def.friction);
    fd.restitution = static_cast<float>(def.restitution);
    fd.userData.pointer = encode_tag(FixtureKind::kAgent, static_cast<int>(i));
    body->CreateFixture(&fd);
    scene.agents.push_back(body);
    scene.agent_radius.push_back(a.radius);
  }

  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const ObstacleDef& o = obstacles[k];
    const int index = static_cast<int>(k);
    switch (o.kind) {
      case ObstacleDef::Kind::kCircle: {
        b2CircleShape s;
        s.m_p = to_b2(o.center);
        s.m_radius = static_cast<float>(o.radius);
        scene.statics.push_back(add_static(world, s, index, def));
        break;
      }
      case ObstacleDef::Kind::kBox:
        scene.statics.push_back(add_static(world, box_shape(o.half_extents.x(), o.half_extents.y(), o.center, o.angle),
                                           index, def));
        break;
      case ObstacleDef::Kind::kPolygon: {
        b2Vec2 pts[b2_maxPolygonVertices];
        const int n = static_cast<int>(o.vertices.size());
        for (int j = 0; j < n; ++j) pts[j] = to_b2(o.vertices[j]);
        b2PolygonShape s;
        s.Set(pts, n);
        if (s.m_count != n)  // validate() should make this unreachable
          throw std::invalid_argument("obstacle " + std::to_string(index) + ": Box2D kept " +
                                      std::to_string(s.m_count) + " of " + std::to_string(n) +
                                      " vertices (float rounding made the polygon degenerate)");
        s.m_radius = 0.0f;
        scene.statics.push_back(add_static(world, s, index, def));
        break;
      }
    }
  }
  scene.obstacle_count = static_cast<int>(obstacles.size());

  if (arena.enabled) {
    const double t = arena.wall_thickness;
    const double cx = 0.5 * (arena.xmin + arena.xmax), cy = 0.5 * (arena.ymin + arena.ymax);
    const double hw = 0.5 * (arena.xmax - arena.xmin), hh = 0.5 * (arena.ymax - arena.ymin);
    const Vec2 centers[4] = {{arena.xmin - 0.5 * t, cy}, {arena.xmax + 0.5 * t, cy},
                             {cx, arena.ymin - 0.5 * t}, {cx, arena.ymax + 0.5 * t}};
    const Vec2 halves[4] = {{0.5 * t, hh + t}, {0.5 * t, hh + t}, {hw + t, 0.5 * t}, {hw + t, 0.5 * t}};
    for (int w = 0; w < 4; ++w)
      scene.statics.push_back(
          add_static(world, box_shape(halves[w].x(), halves[w].y(), centers[w], 0.0), scene.obstacle_count + w, def));
    scene.wall_count = 4;
  }

  for (std::size_t k = 0; k < scene.statics.size(); ++k) {
    b2Fixture* f = scene.statics[k]->GetFixtureList();
    b2AABB box;
    f->GetShape()->ComputeAABB(&box, scene.statics[k]->GetTransform(), 0);
    if (k == 0)
      scene.static_bounds = box;
    else
      scene.static_bounds.Combine(box);
  }
  return scene;
}

}  // namespace flockbox::detail
