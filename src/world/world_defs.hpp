#pragma once
// Plain definitions of a physical world: agents, static obstacles, arena and solver settings.
// No Box2D here: controllers and scenarios build these without seeing the physics engine.
#include <string>
#include <vector>

#include "core/math_types.hpp"

namespace flockbox {

/// Box2D's b2_maxPolygonVertices (checked by a static_assert in world_defs.cpp).
inline constexpr int kMaxPolygonVertices = 8;

/// How World::command_* drives the agents.
enum class ActuationMode {
  kVelocity,  ///< set (v, ω) directly: the kinematic unicycle (eq:unicycle_model); contacts still resolve
  kForce,     ///< inputs (a, ω_target) as force and torque; no-slip wheels; contacts push for real
};

/// One agent: a dynamic disc.
struct AgentBodyDef {
  Vec2 position{0.0, 0.0};  ///< m
  double theta = 0.0;       ///< rad, heading o(θ) = [cos θ, sin θ]
  double radius = 0.1;      ///< m, > 0, typ 0.05–0.2
  double density = 1.0;     ///< kg/m², > 0, typ 1 (mass = density·π r²)
  double v0 = 0.0;          ///< m/s, initial speed along the heading
};
AgentBodyDef DefaultAgentBodyDef();

/// One static obstacle. Fields that do not belong to `kind` are ignored.
struct ObstacleDef {
  enum class Kind { kCircle, kBox, kPolygon };
  Kind kind = Kind::kCircle;
  Vec2 center{0.0, 0.0};        ///< m (circle, box)
  double radius = 0.5;          ///< m, > 0 (circle)
  Vec2 half_extents{0.5, 0.5};  ///< m, both > 0 (box)
  double angle = 0.0;           ///< rad, box rotation about its centre
  std::vector<Vec2> vertices;   ///< m, world coords, strictly convex, CCW, 3..kMaxPolygonVertices (polygon)
};
ObstacleDef DefaultObstacleDef();  ///< circle of radius 0.5 m at the origin
ObstacleDef CircleObstacle(const Vec2& center, double radius);
ObstacleDef BoxObstacle(const Vec2& center, const Vec2& half_extents, double angle = 0.0);
ObstacleDef PolygonObstacle(std::vector<Vec2> vertices);

/// Optional rectangular arena: four static wall boxes just outside [xmin, xmax] x [ymin, ymax].
struct ArenaDef {
  bool enabled = false;
  double xmin = -10.0, ymin = -10.0, xmax = 10.0, ymax = 10.0;  ///< m, interior
  double wall_thickness = 0.2;                                  ///< m, > 0, typ 0.1–1
};
ArenaDef DefaultArenaDef();  ///< disabled; when enabled, a 20 m x 20 m square around the origin

/// Solver and actuation settings.
struct WorldDef {
  ActuationMode mode = ActuationMode::kVelocity;
  double friction = 0.3;          ///< Coulomb coefficient on every fixture, ≥ 0, typ 0–0.5
  double restitution = 0.0;       ///< in [0, 1], typ 0 (inelastic bumps)
  int velocity_iterations = 8;    ///< Box2D solver iterations, ≥ 1, typ 8
  int position_iterations = 3;    ///< Box2D solver iterations, ≥ 1, typ 3
  double torque_gain = 50.0;      ///< 1/s, > 0, force mode ω tracking; k·dt ≥ 1 is deadbeat (typ 10–1000)
  double max_force_accel = 10.0;  ///< m/s², > 0, |a| is clamped to this in force mode (typ 1–20)
  double max_angular_accel = 1000.0;  ///< rad/s², > 0, |τ/I| is clamped to this in force mode
  bool exact_turn_rate = false;   ///< force mode: set the angular velocity to ω_target (no torque lag)
};
WorldDef DefaultWorldDef();

/// Throw std::invalid_argument with the offending numbers. `index` names the item in messages.
void validate(const WorldDef& def);
void validate(const AgentBodyDef& def, int index);
void validate(const ObstacleDef& def, int index);
void validate(const ArenaDef& def);

}  // namespace flockbox
