#include "sim/safety_params.hpp"

#include <algorithm>

#include "scenario/certificate_room.hpp"

namespace flockbox {

void apply_robust_margins(const Scenario& s, SafetyParams& p) {
  const SafetySpec::Flockbox::Robust& b = s.safety.flockbox.robust;
  if (!s.safety.traits().certified || !b.enabled) return;
  p.meas_error = assumed_noise(s).certified_error(b.gaussian_k);
  p.one_sided = !CommChannel(s.radio, 0).ideal();
  p.bearing_lower = b.lower_rows == SafetySpec::Flockbox::Robust::LowerRows::kBearing;
  p.bearing_reserve_speed = b.reserve_speed;
}

bool exact_turn_rate_of(const Scenario& s) {
  return s.exact_turn_rate.value_or(s.safety.traits().exact_turn_rate);
}

SafetyParams safety_params_of(const Scenario& s, double lipschitz, double curvature_lower) {
  const SafetySpec& q = s.safety;
  SafetyParams p = DefaultSafetyParamsDef();
  p.r = s.r;
  p.d_r = q.d_r;
  p.epsilon = q.epsilon;
  p.gamma_ref = q.gamma_ref;
  p.alpha_kind = q.alpha == AlphaChoice::kCubic ? AlphaKind::kCubic : AlphaKind::kLinear;
  p.alpha_gain = q.alpha_gain;
  p.a_min = q.a_min;
  p.a_max = q.a_max;
  p.omega_min = q.omega_min;
  p.omega_max = q.omega_max;
  p.gamma_max = q.gamma_max;
  p.dt_guard = q.dt_guard;
  p.dt = s.dt;
  p.k_a = s.k_a;
  p.lipschitz = lipschitz;
  // The flockbox filter's exact (affine) model needs constant Hessians; other fields use the
  // curvature-bound model (docs/safety.md).
  // Noisy measured Hessians are not trusted either: the curvature-bound model needs only the field's bounds.
  p.affine_gradient = s.field.type == "quadratic" && !(s.sensing.hessian_noise > 0.0);
  p.curvature_lower = p.affine_gradient ? 0.0 : std::min(curvature_lower, lipschitz);
  p.brake = q.flockbox.braking.value_or(std::min(-q.a_min, q.a_max));
  p.steer_search = q.flockbox.steer_search;
  p.adopt_new_edges = !q.flockbox.protect_initial_only;
  p.directional_obstacles = q.flockbox.obstacle_halfplanes;
  p.band_margin = band_margin_of(s);
  // Box2D stores positions in float32: sliding along a margin, per-step rounding (~1e-7 m) random-walks
  // the certificates by ~1e-5 gradient units. Treated as 0 up to 10 % of δ (docs/safety.md §Floating point).
  p.roundoff_tol = q.flockbox.roundoff_allowance ? 0.1 * p.band_margin : 0.0;
  apply_robust_margins(s, p);
  return p;
}

SafetyStageDef safety_stage_def_of(const Scenario& s, double lipschitz, double curvature_lower) {
  SafetyStageDef d = DefaultSafetyStageDef();
  d.filter = s.safety.filter;
  d.filter_def.params = safety_params_of(s, lipschitz, curvature_lower);
  d.filter_def.qp = s.safety.qp == QpBackendChoice::kCgal ? QpBackend::kCgal : QpBackend::kFast;
  d.filter_def.agents = s.n;
  d.obstacles = s.safety.obstacles;
  d.obstacle.margin = s.safety.obstacle_margin;
  d.obstacle.sensing_range = s.safety.sensing_range;
  d.obstacle.radius = s.radius;
  return d;
}

}  // namespace flockbox
