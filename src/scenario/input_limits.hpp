#pragma once
// The stated limits of scenario input (docs/scenario-schema.md, "Limits"). Every number is checked
// against them at load, before it reaches Box2D (float32) or an integer type.
namespace flockbox {

/// m: every position (agents, obstacles, arena, source, clutter regions) lies within |x|, |y| <= this.
/// Box2D's float32 resolution there is 6e-5 m, well below any body; beyond it bodies lose precision.
inline constexpr double kWorldExtent = 1000.0;
/// m: smallest length of a body or obstacle (radius, half extent, clutter sizes).
inline constexpr double kMinLength = 1e-3;
/// Gains, rates, accelerations and curvatures: magnitudes up to this (1/s, m/s², signal/m², ...).
inline constexpr double kMaxMagnitude = 1e6;
/// rad: initial headings |θ| <= this (Box2D wraps angles in float32).
inline constexpr double kMaxAngle = 1000.0;
/// Agents per scenario (agents.count).
inline constexpr long kMaxAgents = 100000;
/// Obstacles per scenario, listed and generated together.
inline constexpr long kMaxObstacles = 100000;
/// Attempts a random start or a clutter generator may try.
inline constexpr long kMaxAttempts = 10000000;
/// Box2D 2.4's per-step caps (b2_maxTranslation = 2 m, b2_maxRotation = π/2): an initial speed or a
/// leader's first step that would exceed half of them is refused at load; a later command that exceeds
/// them (an unbounded unfiltered law, a far-away follower) is held by the world and counted (StepCapStats).
/// The smallest time step (s): below it a step does nothing measurable in float32 and 1e8 steps
/// cover under 100 s (a denormal such as 1e-320 was accepted).
inline constexpr double kMinDt = 1e-6;
inline constexpr double kMaxDt = 0.1;
inline constexpr double kBox2dMaxTranslation = 2.0;
inline constexpr double kBox2dMaxRotation = 1.5707963267948966;

}  // namespace flockbox
