#pragma once
// What one agent may use (Assumptions ass:sensing, ass:communication): its own measurements and
// its neighbours' messages. Every law and filter is a pure function of a LocalView.
#include <span>

#include "core/math_types.hpp"

namespace flockbox {

/// One neighbour's broadcast, plus the relative position agent i measures to it.
struct NeighborMessage {
  int id = -1;
  Vec2 grad = Vec2::Zero();   ///< ∇J_j measured at j's centre
  Mat2 hess = Mat2::Zero();   ///< ∇²J_j at j's centre
  double v = 0.0;             ///< j's longitudinal speed (m/s)
  double theta = 0.0;         ///< j's heading (rad)
  Vec2 rel_pos = Vec2::Zero();///< p_j − p_i (m); bearing b_ij = rel_pos / ‖rel_pos‖
  bool is_leader = false;
  /// flockbox mode's relays (safety.liveness), sent with the rest of the message: j's flow (∇J-velocity, 2 doubles)
  /// and its hop count to the leader, as j had computed them in the step before it broadcast.
  Vec2 flow = Vec2::Zero();
  int hops = kNoHops;
  static constexpr int kNoHops = 1 << 20;
  /// Steps since j broadcast what grad, hess, v and theta hold (0: this step's; comm models). kNever: j is in
  /// range but nothing from it has arrived yet: the fields are i's own estimate (own ∇J + ∇²J_i rel_pos).
  int age = 0;
  static constexpr int kNever = 1 << 30;
};

/// Agent i's own sensing.
struct OwnMeasurement {
  int id = -1;
  Vec2 grad = Vec2::Zero();         ///< ∇J_i at the centre
  Mat2 hess = Mat2::Zero();         ///< ∇²J_i at the centre
  Vec2 grad_offset = Vec2::Zero();  ///< ∇J_io at the offset point P_io = p_i + d_o o_i (orientation-free law)
  Mat2 hess_offset = Mat2::Zero();  ///< ∇²J_io
  double theta = 0.0;               ///< heading (rad)
  double v = 0.0;                   ///< longitudinal speed (m/s)
  bool is_leader = false;
};

/// One static obstacle near an agent, as measured by World::sense_obstacles (beyond the paper).
struct SensedObstacle {
  int id = -1;                          ///< obstacle index (arena walls after the obstacle defs)
  Vec2 closest_point = Vec2::Zero();    ///< m, point of the obstacle's outline closest to the agent centre
  double distance = 0.0;                ///< m, obstacle surface to agent surface; < 0 when overlapping
};

struct LocalView {
  OwnMeasurement self;
  std::span<const NeighborMessage> neighbors;  ///< (N_i) current neighbours
};

/// A nominal command u_nom = [v_nom, ω_nom] from one of the paper's laws.
struct NominalCommand {
  double v = 0.0;       ///< m/s
  double omega = 0.0;   ///< rad/s
  double flock_err = 0.0;  ///< |e_io| or ‖ẽ_i‖ (followers), distance proxy 0 for the leader
  bool no_neighbors = false;  ///< follower without neighbours: v = ω = 0 (docs/math.md edge case)
  bool invalid_input = false; ///< non-finite input, singular Hessian or bad gain: v = ω = 0, diagnostics 0

  // Diagnostics (zero unless the law that produced the command sets them).
  double e_io = 0.0;     ///< orientation-free: signed e_io = μ_io − d* (eq:ori_uncon_error)
  double mu_io = 0.0;    ///< orientation-free: μ_io = ‖m_i − ∇J_io‖ (offset point)
  double mu_i = 0.0;     ///< orientation-free: μ_i = ‖m_i − ∇J_i‖ (centre); Fig. 3c plots μ_i − μ_io
  Vec2 mu_tilde = Vec2::Zero();  ///< orientation-based: μ̃_i = m_i − ∇J_i (eq:ori_con_error)
  Vec2 e_tilde = Vec2::Zero();   ///< orientation-based: ẽ_i = μ̃_i − d* o_i
};

}  // namespace flockbox
