#pragma once
// Boundary following for the leader's gradient ascent (a Bug-style local planner; docs/safety.md
// §flockbox liveness additions, `boundary_following`). A nominal-side modifier: in free space it returns
// nothing and the leader's own law (eq:SS or leader_newton) runs unchanged.
//
// Law. Progress is the field value along the path, integrated from the agent's own measurements,
// J_est += ⟨(∇J + ∇J_prev)/2, p − p_prev⟩ (exact on quadratic fields). Two modes:
//   goal    the leader's own law. If J_est has not risen by progress_distance·‖∇J‖ for stall_time while a
//           sensed obstacle within hit_range lies across the goal direction d (⟨d, n⟩ < 0, n its outward
//           normal): a local minimum. Record J_hit = J_est, pick the side d leans to, switch to follow.
//   follow  slide along the nearest sensed obstacle at follow_distance (surface to surface): planar velocity
//           U = s (√(1 − w²) t − w n), t = side·(n turned clockwise), w = clamp(follow_gain (dist −
//           follow_distance), −1, 1), s = follow_speed. The nearest obstacle may change on the way, so the
//           agent follows the boundary of the union of what it senses. Leave (back to goal) once
//           J_est > J_hit + progress_distance·‖∇J‖ (progress beyond the hit point: a local minimum is never
//           revisited) and d points away from every obstacle within hit_range. After follow_timeout s
//           without leaving, turn back (the other side) with twice the budget.
// Inputs: the goal direction d (unit, planar), own ∇J, own position (odometry: only differences are used),
// the sensed obstacles (nearest first), the step. Output: U (m/s, the look-ahead point's planar velocity)
// while following. Memory: NavigationState (no map; the last hit's J and side).
#include <span>

#include "control/local_view.hpp"

namespace flockbox {

struct NavigationOptions {
  double stall_time = 1.0;         ///< s without progress before a blocked leader follows the boundary
  double progress_distance = 0.05; ///< m: progress means J_est rising by this × ‖∇J‖
  double hit_range = 0.5;          ///< m (surface): obstacles this close can block the goal direction
  double follow_distance = 0.3;    ///< m (surface) kept while following
  double follow_gain = 4.0;        ///< 1/m: distance error → inward/outward share w
  double follow_speed = 0.5;       ///< m/s (capped by the caller at the flow speed)
  double follow_timeout = 20.0;    ///< s of following before turning back (doubles each time)
};
NavigationOptions DefaultNavigationOptionsDef();
/// Throws std::invalid_argument naming the field and the value.
void validate(const NavigationOptions& o);

struct NavigationState {
  bool following = false;
  bool has_prev = false;
  Vec2 p_prev = Vec2::Zero(), g_prev = Vec2::Zero();
  double j_est = 0.0;     ///< field value gained since the first call (signal)
  double j_ref = 0.0;     ///< J_est at the last progress mark
  double stalled = 0.0;   ///< s since the last progress mark
  double j_hit = 0.0;     ///< J_est when the current boundary was hit
  double side = 1.0;      ///< +1: obstacle on the right (n turned clockwise), −1: on the left
  double follow_time = 0.0, budget = 0.0;  ///< s followed on this side, s allowed
  long hits = 0;          ///< boundary-following episodes started (counter)
};

/// One step of the planner. Returns true and sets `U` while following; false: keep the leader's own law.
bool navigate(const Vec2& goal_dir, const Vec2& grad, const Vec2& position, std::span<const SensedObstacle> obstacles,
              double speed, double dt, const NavigationOptions& opt, NavigationState& state, Vec2& U);

}  // namespace flockbox
