#pragma once
// Static-obstacle constraints for the two safety filters (docs/obstacles.md). Beyond the paper.
// This layer never sees Box2D: the sim layer (sim/obstacle_sensing.hpp) converts what
// World::sense_obstacles measured into SensedObstacle.
//
// filter "paper": one extra CBF row per sensed obstacle, from the agent–obstacle ZCBF
//   h_io = (‖q − p_i‖ − radius − margin) e^{−(⟨o_i, b_io⟩ + ε v_i)}      (safety/obstacle_zcbf.hpp)
//   row  Lf h_io + Lg h_io u + γ_io α(h_io) ≥ 0, with the same α, γ_ref and γ_max as the inter-agent rows.
//
// filter "flockbox": a discrete-time speed cap. The surface slack s_o = distance − margin of a static
// obstacle is 1-Lipschitz in the agent's position, and |Δp| ≤ |v'| dt per step, so with
//   c(v) = v²/(2b) + |v| dt,  g(v') = v'²/(2b) + 2|v'| dt = c(v') + |v'| dt
// the row g(v') ≤ s_o keeps the invariant c(v) ≤ s_o (hence s_o ≥ 0: the margin is never entered):
//   s_o' ≥ s_o − |v'| dt ≥ g(v') − |v'| dt = c(v').
// Obstacles not sensed (distance > R) are covered by the sensing cap g(v') ≤ R − margin: one step
// later such an obstacle still has s_o' > R − margin − |v'| dt ≥ c(v'), i.e. it enters the sensing
// range with the invariant. Braking a_b = −sign(v) min(b, |v|/dt) gives g(v') ≤ c(v) ≤ s_o, so the
// rows are never empty while the invariant holds. Each row is |v'| ≤ v_cap(s_o): an interval in a.
#include <limits>
#include <span>
#include <vector>

#include "control/local_view.hpp"
#include "core/math_types.hpp"
#include "safety/braking_envelope.hpp"
#include "safety/cbf_qp_problem.hpp"
#include "safety/filter_types.hpp"
#include "safety/obstacle_zcbf.hpp"

namespace flockbox {

// ----------------------------------------------------------------------------- filter "paper"

/// Agent pose for the obstacle rows (world frame).
struct ObstacleRowAgent {
  Vec2 p = Vec2::Zero();  ///< m, centre
  double theta = 0.0;     ///< rad
  double v = 0.0;         ///< m/s, signed forward speed
  double radius = 0.05;   ///< m
};

/// One CbfRow per obstacle, same order: c = Lf h_io, g = [Lg_a, Lg_ω], α = alpha_of(p, h_io),
/// γ_ref = p.gamma_ref, γ_max = p.gamma_max (ZCBF shape from `zp`: margin and ε).
/// `rows` (and `terms`, if given) are cleared first. Non-finite input (ObstacleZcbfTerms::non_finite)
/// gives a row with c = NaN, so PaperFilter::filter brakes with nan_input instead of ignoring it.
void build_obstacle_rows(const ObstacleRowAgent& agent, std::span<const SensedObstacle> obstacles,
                         const SafetyParams& p, const ObstacleZcbfParams& zp, std::vector<CbfRow>& rows,
                         std::vector<ObstacleZcbfTerms>* terms = nullptr);

// ----------------------------------------------------------------------------- filter "flockbox"

struct ObstacleCapParams {
  double brake = 1.0;          ///< b (m/s²), 0 < b ≤ min(−a_min, a_max) (the flockbox filter's b)
  double dt = 0.01;            ///< s, the filter's step
  double margin = 0.05;        ///< m, kept between the agent's and the obstacle's surfaces
  double sensing_range = 2.0;  ///< m, R > margin: obstacles with distance ≤ R are sensed (sensing cap R − margin)
  double a_min = -2.0;         ///< m/s²
  double a_max = 2.0;          ///< m/s²
  double slack_tol = 1e-5;     ///< m: s_o ∈ [−tol, 0) is treated as 0 (Box2D float32 positions/distances, round-off at s_o = 0)
};
/// brake, dt, a_min, a_max from the flockbox SafetyParams (brake as the flockbox filter uses it).
ObstacleCapParams obstacle_cap_params(const SafetyParams& p, double margin, double sensing_range);
/// Throws std::invalid_argument (with the numbers) unless dt > 0, 0 < brake ≤ min(−a_min, a_max),
/// margin ≥ 0, sensing_range > margin, slack_tol ≥ 0.
void validate(const ObstacleCapParams& p);

/// The braking envelope of these parameters (safety/braking_envelope.hpp): b = brake, dt.
/// Throws std::invalid_argument unless brake and dt are finite and > 0.
BrakingEnvelope obstacle_envelope(const ObstacleCapParams& p);
double obstacle_commitment(double v, const ObstacleCapParams& p);  ///< c(v) = v²/(2b) + |v| dt (m)
double obstacle_next_cost(double v_next, const ObstacleCapParams& p);  ///< g(v') = v'²/(2b) + 2|v'| dt (m)
/// Largest |v'| with g(v') ≤ slack (m/s): 2b·s / (2b dt + √(4b²dt² + 2b s)). Slack in [−tol, 0) → 0;
/// slack < −tol (margin already entered) → −1 (no speed satisfies the row); +inf → +inf.
double obstacle_speed_cap(double slack, const ObstacleCapParams& p);
/// a_b = −sign(v) min(b, |v|/dt) (0 for v = 0 or non-finite v).
double obstacle_brake_accel(double v, const ObstacleCapParams& p);

struct ObstacleCap {
  double v_cap = std::numeric_limits<double>::infinity();      ///< m/s, min over the rows and the sensing cap; −1: empty
  int binding = -1;          ///< index into the obstacles of the tightest row; −1: the sensing cap
  double min_slack = std::numeric_limits<double>::infinity();  ///< m, min s_o = distance − margin (+inf: none sensed)
  int violated = 0;          ///< obstacles with s_o < −slack_tol (invariant broken, e.g. a push by a contact)
};
/// The tightest of g(v') ≤ s_o over `obstacles` and g(v') ≤ R − margin. Obstacles farther than R are
/// rejected (std::invalid_argument): the sensing cap covers them only if the sensing range really is R.
ObstacleCap obstacle_cap(std::span<const SensedObstacle> obstacles, const ObstacleCapParams& p);

/// {a : |v + a dt| ≤ v_cap} ∩ [a_min, a_max]; empty (lo > hi) when v_cap < 0 or out of reach.
struct AccelInterval {
  double lo = 0.0, hi = 0.0;
  bool empty() const { return !(lo <= hi); }
};
AccelInterval obstacle_accel_interval(double v, double v_cap, const ObstacleCapParams& p);

struct ObstacleClamp {
  double a = 0.0;          ///< m/s², the command after the obstacle rows
  bool clipped = false;    ///< the obstacle interval moved a
  bool infeasible = false; ///< the interval was empty: a = a_b (braking)
};
/// Projects a filtered acceleration onto the obstacle interval. If the filter's own feasible set (at its
/// chosen ω) is an interval A ∋ a_b and `a_filtered` = clamp(a_nom, A), then, since the obstacle
/// interval B ∋ a_b too (invariant), A ∩ B ≠ ∅ and clamp(clamp(a_nom, A), B) = clamp(a_nom, A ∩ B):
/// the result is the exact projection of a_nom onto both sets. Empty B → a_b.
ObstacleClamp clamp_to_obstacles(double v, double a_filtered, double v_cap, const ObstacleCapParams& p);

/// clamp_to_obstacles on a FilterResult: fr.a is replaced; a clip adds 1 to fr.active_rows; an empty
/// interval brakes (a = a_b, ω = clamp(0) to [omega_min, omega_max]) and sets fr.infeasible and
/// status kInfeasible, like the flockbox filter's own defined behaviour.
ObstacleClamp apply_obstacle_cap(double v, const ObstacleCap& cap, const ObstacleCapParams& p, double omega_min,
                                 double omega_max, FilterResult& fr);

}  // namespace flockbox
