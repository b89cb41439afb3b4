#pragma once
// The physical world: Box2D behind a pimpl. Agents are dynamic discs, obstacles and arena walls
// are static. Box2D contacts are flockbox's ground truth for "collision".
//
// Precision: Box2D stores positions, angles and velocities as float32 (~1e-7 relative, so ~1e-6 m at
// 10 m from the origin). Box2D caps translation at b2_maxTranslation = 2 m and rotation at π/2 per
// step, so |v| ≤ 2/dt and |ω| ≤ (π/2)/dt. A command given with its dt that would exceed a cap is
// held at kStepCapFraction of it and counted (StepCapStats: the run goes on and says so); step()
// throws for a body still over a cap (a command without dt) instead of letting Box2D clip silently.
// Agent–agent contacts are discrete (bullet off): agents faster than ~radius/dt can tunnel through
// each other; agent–static contacts are continuous (Box2D TOI).
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include "core/math_types.hpp"
#include "world/world_defs.hpp"

namespace flockbox {

/// State of one agent. Pose and velocity are read back from Box2D (float32 rounded to double).
/// The forward speed v is the unicycle's state: in velocity mode it is the speed last commanded
/// (exact, in double: the body follows it, not the other way round; a contact that pushes the
/// body changes its velocity and pose, not v); in force mode it is read back from the body.
struct AgentKinematics {
  Vec2 position{0.0, 0.0};  ///< m
  double theta = 0.0;       ///< rad, wrapped to (−π, π]
  Vec2 velocity{0.0, 0.0};  ///< m/s, world frame
  double v = 0.0;           ///< m/s, signed forward speed (velocity mode: commanded; force mode: ⟨velocity, o(θ)⟩)
  double body_v = 0.0;      ///< m/s, ⟨velocity, o(θ)⟩ read back in both modes (velocity mode: the chord, ≠ v when turning)
  double omega = 0.0;       ///< rad/s, velocity mode: last commanded ω (double); force mode: the body's (float32)
  double lateral_speed = 0.0;  ///< m/s, ⟨velocity, o⊥(θ)⟩; the nonholonomic constraint wants 0
};

/// Contact BEGIN events since construction (Box2D BeginContact). Walls count as obstacles.
/// Times are the sim time at the start of the step in which Box2D reported the begin, so the
/// first overlap happened within one step before it (discrete) or during that step (TOI).
struct ContactStats {
  static constexpr double kNever = std::numeric_limits<double>::quiet_NaN();
  long agent_agent_begins = 0;
  long agent_obstacle_begins = 0;
  double first_agent_agent_time = kNever;     ///< s, NaN if none
  double first_agent_obstacle_time = kNever;  ///< s, NaN if none
  int first_pair_a = -1, first_pair_b = -1;   ///< first agent–agent pair, a < b; −1 if none
  int first_obstacle_agent = -1, first_obstacle = -1;  ///< first agent–obstacle pair (obstacle index, walls after obstacles)
};

/// A held command stays this fraction of Box2D's cap, so float32 rounding of v·dt never reaches Box2D's own clip.
inline constexpr double kStepCapFraction = 0.999;

/// Commands held at Box2D's per-step caps since construction (command_velocity with dt > 0,
/// command_force). Each held agent-step counts once; the first is described.
struct StepCapStats {
  static constexpr double kNever = std::numeric_limits<double>::quiet_NaN();
  long held_commands = 0;        ///< agent-steps whose speed or turn rate was held at the cap
  double first_time = kNever;    ///< s, sim time at the start of the first held step; NaN if none
  int first_agent = -1;          ///< −1 if none
  double first_move = 0.0;       ///< m, what the first held command asked to move in one step
  double first_turn = 0.0;       ///< rad, what it asked to turn in one step
};

/// One static obstacle near an agent.
struct ObstacleProximity {
  int obstacle = -1;  ///< index into the obstacle defs; walls are obstacle_count() + 0..3 (xmin, xmax, ymin, ymax)
  Vec2 closest_point{0.0, 0.0};  ///< m, point of the obstacle's outline closest to the agent centre
  double distance = 0.0;  ///< m, obstacle surface to agent surface; negative when overlapping
};

class World {
 public:
  /// Validates every def (std::invalid_argument with the numbers; agents must lie inside an enabled arena).
  World(const WorldDef& def, std::span<const AgentBodyDef> agents, std::span<const ObstacleDef> obstacles,
        const ArenaDef& arena);
  ~World();
  World(World&&) noexcept;
  World& operator=(World&&) noexcept;  ///< a moved-from World may only be destroyed or assigned
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  /// Velocity mode. dt == 0: linear velocity v·o(θ), angular velocity ω (Box2D then integrates
  /// semi-implicit Euler). dt > 0: zero-order-hold exact unicycle, the chord velocity
  /// v·sinc(ωdt/2)·o(θ + ωdt/2), so that a contact-free step(dt) lands exactly on the unicycle flow.
  /// v and ω are kept (in double) as the agent's kinematic state, returned by agent(). With dt > 0,
  /// |v|·dt > 2 m or |ω|·dt > π/2 are held at kStepCapFraction of the cap (StepCapStats).
  void command_velocity(int i, double v, double omega, double dt = 0.0);

  /// Force mode. (1) no-slip wheels: impulse −m⟨vel, o⊥⟩o⊥ removes the lateral velocity;
  /// (2) force m·a o(θ) at the centre, |a| clamped to max_force_accel;
  /// (3) torque τ = I (ω_target − ω)/dt · min(1, torque_gain·dt), |τ/I| clamped to max_angular_accel
  /// (deadbeat when torque_gain·dt ≥ 1). Forces last for the next step(dt) only. A step that would
  /// exceed Box2D's caps gets the velocity the force would give, held at kStepCapFraction of the cap,
  /// and no force (StepCapStats).
  void command_force(int i, double a, double omega_target, double dt);

  /// b2World::Step(dt, velocity_iterations, position_iterations); dt > 0 finite.
  void step(double dt);

  AgentKinematics agent(int i) const;
  int agent_count() const;
  double agent_radius(int i) const;  ///< m
  int obstacle_count() const;        ///< obstacle defs, without walls
  int wall_count() const;            ///< 4 with an enabled arena, else 0
  double time() const;               ///< s, sum of the dt passed to step()
  const WorldDef& def() const;

  ContactStats contacts() const;
  StepCapStats step_cap() const;
  int touching_agent_pairs() const;     ///< agent–agent contacts touching now
  int touching_obstacle_pairs() const;  ///< agent–obstacle (incl. wall) contacts touching now

  /// Min over agent pairs of |p_i − p_j| − r_i − r_j (negative when overlapping); +inf for n < 2.
  double min_agent_surface_gap() const;
  /// Obstacles (incl. walls) with surface distance ≤ range, sorted by obstacle index. Uses a Box2D
  /// AABB query and b2Distance. `out` is cleared first.
  void sense_obstacles(int agent, double range, std::vector<ObstacleProximity>& out) const;
  /// Min surface distance from the agent to any obstacle or wall; +inf if there are none.
  double min_obstacle_clearance(int agent) const;
  /// False if the segment a→b crosses a static shape (obstacle or wall). Agents never block.
  /// Box2D ray casts do not report a shape the segment starts inside.
  bool line_of_sight(const Vec2& a, const Vec2& b) const;

  /// Teleport agent i (tests, resets): velocity v·o(θ) + lateral·o⊥(θ), angular velocity omega.
  void set_agent_state(int i, const Vec2& p, double theta, double v, double omega = 0.0, double lateral = 0.0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flockbox
