#include "safety/obstacle_rows.hpp"

#include "safety/braking_envelope.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "safety/paper_filter.hpp"

namespace flockbox {

void build_obstacle_rows(const ObstacleRowAgent& agent, std::span<const SensedObstacle> obstacles,
                         const SafetyParams& p, const ObstacleZcbfParams& zp, std::vector<CbfRow>& rows,
                         std::vector<ObstacleZcbfTerms>* terms) {
  rows.clear();
  if (terms) terms->clear();
  for (const SensedObstacle& o : obstacles) {
    const ObstacleZcbfTerms t = obstacle_zcbf(agent.p, agent.theta, agent.v, o.closest_point, agent.radius, zp);
    CbfRow row;
    row.c = t.non_finite ? std::numeric_limits<double>::quiet_NaN() : t.Lf;
    row.g = Vec2(t.Lg_a, t.Lg_omega);
    row.alpha = alpha_of(p, t.h);
    row.gamma_ref = p.gamma_ref;
    row.gamma_max = p.gamma_max;
    rows.push_back(row);
    if (terms) terms->push_back(t);
  }
}

ObstacleCapParams obstacle_cap_params(const SafetyParams& p, double margin, double sensing_range) {
  ObstacleCapParams c;
  c.brake = p.brake;
  c.dt = p.dt;
  c.margin = margin;
  c.sensing_range = sensing_range;
  c.a_min = p.a_min;
  c.a_max = p.a_max;
  return c;
}

void validate(const ObstacleCapParams& p) {
  std::ostringstream os;
  if (!(p.dt > 0.0) || !std::isfinite(p.dt)) os << "dt=" << p.dt << " must be finite and > 0; ";
  if (!(p.brake > 0.0) || !(p.brake <= -p.a_min) || !(p.brake <= p.a_max))
    os << "need 0 < brake <= min(-a_min, a_max), got brake=" << p.brake << " a_min=" << p.a_min
       << " a_max=" << p.a_max << "; ";
  if (!(p.margin >= 0.0) || !std::isfinite(p.margin)) os << "margin=" << p.margin << " must be finite and >= 0; ";
  if (!(p.sensing_range > p.margin) || !std::isfinite(p.sensing_range))
    os << "sensing_range=" << p.sensing_range << " must be finite and > margin=" << p.margin << "; ";
  if (!(p.slack_tol >= 0.0)) os << "slack_tol=" << p.slack_tol << " must be >= 0; ";
  if (!os.str().empty()) throw std::invalid_argument("ObstacleCapParams: " + os.str());
}

BrakingEnvelope obstacle_envelope(const ObstacleCapParams& p) { return BrakingEnvelope(p.brake, p.dt); }

double obstacle_commitment(double v, const ObstacleCapParams& p) { return obstacle_envelope(p).commitment(v); }

double obstacle_next_cost(double v_next, const ObstacleCapParams& p) { return obstacle_envelope(p).next_cost(v_next); }

double obstacle_speed_cap(double slack, const ObstacleCapParams& p) {
  // Round-off at s_o = 0 (Box2D float32 distances): a slack in [−tol, 0) is treated as 0.
  if (slack < 0.0 && slack >= -p.slack_tol) return 0.0;
  return obstacle_envelope(p).speed_cap(slack);
}

double obstacle_brake_accel(double v, const ObstacleCapParams& p) { return obstacle_envelope(p).brake_accel(v); }

ObstacleCap obstacle_cap(std::span<const SensedObstacle> obstacles, const ObstacleCapParams& p) {
  ObstacleCap cap;
  cap.v_cap = obstacle_speed_cap(p.sensing_range - p.margin, p);
  for (std::size_t k = 0; k < obstacles.size(); ++k) {
    const SensedObstacle& o = obstacles[k];
    if (o.distance > p.sensing_range) {
      std::ostringstream os;
      os << "obstacle_cap: obstacle " << o.id << " at distance " << o.distance << " m is beyond sensing_range "
         << p.sensing_range << " m (the sensing cap assumes obstacles within range are all sensed)";
      throw std::invalid_argument(os.str());
    }
    const double slack = o.distance - p.margin;  // NaN distance → NaN slack → cap −1
    if (std::isnan(slack) || slack < -p.slack_tol) ++cap.violated;
    cap.min_slack = std::isnan(slack) ? -std::numeric_limits<double>::infinity() : std::min(cap.min_slack, slack);
    const double vc = obstacle_speed_cap(slack, p);
    if (vc < cap.v_cap) {
      cap.v_cap = vc;
      cap.binding = static_cast<int>(k);
    }
  }
  return cap;
}

AccelInterval obstacle_accel_interval(double v, double v_cap, const ObstacleCapParams& p) {
  AccelInterval iv;
  if (!(v_cap >= 0.0) || !std::isfinite(v)) {
    iv.lo = 1.0;
    iv.hi = 0.0;
    return iv;
  }
  iv.lo = std::max(p.a_min, (-v_cap - v) / p.dt);
  iv.hi = std::min(p.a_max, (v_cap - v) / p.dt);
  return iv;
}

ObstacleClamp clamp_to_obstacles(double v, double a_filtered, double v_cap, const ObstacleCapParams& p) {
  ObstacleClamp out;
  const AccelInterval iv = obstacle_accel_interval(v, v_cap, p);
  if (iv.empty() || !std::isfinite(a_filtered)) {
    out.a = obstacle_brake_accel(v, p);
    out.infeasible = true;
    out.clipped = out.a != a_filtered;
    return out;
  }
  out.a = std::clamp(a_filtered, iv.lo, iv.hi);
  out.clipped = out.a != a_filtered;
  return out;
}

ObstacleClamp apply_obstacle_cap(double v, const ObstacleCap& cap, const ObstacleCapParams& p, double omega_min,
                                 double omega_max, FilterResult& fr) {
  const ObstacleClamp c = clamp_to_obstacles(v, fr.a, cap.v_cap, p);
  fr.a = c.a;
  if (c.infeasible) {
    fr.infeasible = true;
    fr.status = QpStatus::kInfeasible;
    fr.omega = std::clamp(0.0, omega_min, omega_max);
  } else if (c.clipped) {
    ++fr.active_rows;
  }
  return c;
}

}  // namespace flockbox
