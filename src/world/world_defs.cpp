#include "world/world_defs.hpp"

#include <box2d/b2_settings.h>

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace flockbox {

static_assert(kMaxPolygonVertices == b2_maxPolygonVertices);

namespace {

std::string fmt_vec(const Vec2& v) {
  std::ostringstream s;
  s << '(' << v.x() << ", " << v.y() << ')';
  return s.str();
}

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument(what); }

void require_finite(double x, const std::string& name) {
  if (!std::isfinite(x)) fail(name + " must be finite, got " + std::to_string(x));
}
void require_finite(const Vec2& v, const std::string& name) {
  if (!std::isfinite(v.x()) || !std::isfinite(v.y())) fail(name + " must be finite, got " + fmt_vec(v));
}
void require_positive(double x, const std::string& name) {
  require_finite(x, name);
  if (!(x > 0.0)) fail(name + " must be > 0, got " + std::to_string(x));
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Box2D welds points closer than 0.5·b2_linearSlop and drops collinear ones while building the hull;
// reject such input here instead of letting b2PolygonShape::Set change the shape silently.
void validate_polygon(const std::vector<Vec2>& v, const std::string& who) {
  const int n = static_cast<int>(v.size());
  if (n < 3 || n > kMaxPolygonVertices)
    fail(who + ": polygon needs 3.." + std::to_string(kMaxPolygonVertices) + " vertices (Box2D b2_maxPolygonVertices), got " +
         std::to_string(n));
  for (int k = 0; k < n; ++k) require_finite(v[k], who + " vertex " + std::to_string(k));
  const double min_edge = 2.0 * b2_linearSlop;
  double area2 = 0.0, turning = 0.0;
  for (int k = 0; k < n; ++k) {
    const Vec2 e0 = v[(k + 1) % n] - v[k];
    const Vec2 e1 = v[(k + 2) % n] - v[(k + 1) % n];
    if (e0.norm() < min_edge)
      fail(who + ": edge " + std::to_string(k) + " has length " + std::to_string(e0.norm()) + " m < " +
           std::to_string(min_edge) + " m");
    area2 += cross(v[k], v[(k + 1) % n]);
    const double s = cross(e0, e1) / (e0.norm() * e1.norm());
    if (s <= 1e-5) {
      std::ostringstream m;
      m << who << ": polygon is not strictly convex and counter-clockwise at vertex " << (k + 1) % n << ' '
        << fmt_vec(v[(k + 1) % n]) << " (sin of turn " << s << ", need > 1e-5)";
      fail(m.str());
    }
    turning += std::atan2(cross(e0, e1), e0.dot(e1));
  }
  // All left turns but winding twice (a pentagram) is not a simple polygon.
  if (std::abs(turning - 2.0 * std::numbers::pi) > 1e-6)
    fail(who + ": polygon winds " + std::to_string(turning / (2.0 * std::numbers::pi)) + " times, must be simple (1)");
  if (0.5 * area2 < 1e-6) fail(who + ": polygon area " + std::to_string(0.5 * area2) + " m² < 1e-6 m²");
}

}  // namespace

AgentBodyDef DefaultAgentBodyDef() { return AgentBodyDef{}; }
ObstacleDef DefaultObstacleDef() { return ObstacleDef{}; }
ArenaDef DefaultArenaDef() { return ArenaDef{}; }
WorldDef DefaultWorldDef() { return WorldDef{}; }

ObstacleDef CircleObstacle(const Vec2& center, double radius) {
  ObstacleDef d;
  d.kind = ObstacleDef::Kind::kCircle;
  d.center = center;
  d.radius = radius;
  return d;
}

ObstacleDef BoxObstacle(const Vec2& center, const Vec2& half_extents, double angle) {
  ObstacleDef d;
  d.kind = ObstacleDef::Kind::kBox;
  d.center = center;
  d.half_extents = half_extents;
  d.angle = angle;
  return d;
}

ObstacleDef PolygonObstacle(std::vector<Vec2> vertices) {
  ObstacleDef d;
  d.kind = ObstacleDef::Kind::kPolygon;
  d.vertices = std::move(vertices);
  return d;
}

void validate(const WorldDef& d) {
  require_finite(d.friction, "WorldDef.friction");
  if (d.friction < 0.0) fail("WorldDef.friction must be >= 0, got " + std::to_string(d.friction));
  require_finite(d.restitution, "WorldDef.restitution");
  if (d.restitution < 0.0 || d.restitution > 1.0)
    fail("WorldDef.restitution must be in [0, 1], got " + std::to_string(d.restitution));
  if (d.velocity_iterations < 1)
    fail("WorldDef.velocity_iterations must be >= 1, got " + std::to_string(d.velocity_iterations));
  if (d.position_iterations < 1)
    fail("WorldDef.position_iterations must be >= 1, got " + std::to_string(d.position_iterations));
  require_positive(d.torque_gain, "WorldDef.torque_gain");
  require_positive(d.max_force_accel, "WorldDef.max_force_accel");
  require_positive(d.max_angular_accel, "WorldDef.max_angular_accel");
}

void validate(const AgentBodyDef& d, int index) {
  const std::string who = "agent " + std::to_string(index);
  require_finite(d.position, who + " position");
  require_finite(d.theta, who + " theta");
  require_positive(d.radius, who + " radius");
  require_positive(d.density, who + " density");
  require_finite(d.v0, who + " v0");
}

void validate(const ObstacleDef& d, int index) {
  const std::string who = "obstacle " + std::to_string(index);
  switch (d.kind) {
    case ObstacleDef::Kind::kCircle:
      require_finite(d.center, who + " center");
      require_positive(d.radius, who + " radius");
      break;
    case ObstacleDef::Kind::kBox:
      require_finite(d.center, who + " center");
      require_finite(d.angle, who + " angle");
      require_positive(d.half_extents.x(), who + " half_extents.x");
      require_positive(d.half_extents.y(), who + " half_extents.y");
      break;
    case ObstacleDef::Kind::kPolygon:
      validate_polygon(d.vertices, who);
      break;
    default:
      fail(who + ": unknown kind " + std::to_string(static_cast<int>(d.kind)));
  }
}

void validate(const ArenaDef& d) {
  if (!d.enabled) return;
  require_finite(d.xmin, "ArenaDef.xmin");
  require_finite(d.xmax, "ArenaDef.xmax");
  require_finite(d.ymin, "ArenaDef.ymin");
  require_finite(d.ymax, "ArenaDef.ymax");
  if (!(d.xmax > d.xmin) || !(d.ymax > d.ymin)) {
    std::ostringstream m;
    m << "ArenaDef needs xmax > xmin and ymax > ymin, got x [" << d.xmin << ", " << d.xmax << "], y [" << d.ymin
      << ", " << d.ymax << "]";
    fail(m.str());
  }
  require_positive(d.wall_thickness, "ArenaDef.wall_thickness");
}

}  // namespace flockbox
