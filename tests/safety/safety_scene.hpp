#pragma once
// A random flock in a rotated anisotropic quadratic field, as the safety stage sees it: own
// measurements, neighbour messages (μ_ij < r), nominal commands and positions. Shared by the
// safety-stage and baseline-filter tests.
#include <cmath>
#include <numbers>
#include <vector>

#include "control/local_view.hpp"
#include "core/random.hpp"
#include "safety/safety_stage.hpp"

namespace flockbox::test {

struct SafetyScene {
  Mat2 H;  // J = −pᵀHp: ∇J = −2Hp, ∇²J = −2H
  std::vector<OwnMeasurement> selves;
  std::vector<std::vector<NeighborMessage>> msgs;
  std::vector<SafetyNominal> nominal;
  std::vector<Vec2> positions;
  std::vector<std::vector<SensedObstacle>> sensed;
  SafetyInput input() const { return SafetyInput{selves, msgs, nominal, positions, sensed}; }
  double lipschitz() const { return 2.0 * H.eigenvalues().real().maxCoeff(); }
};

inline SafetyScene random_safety_scene(Rng& rng, int n, double r, double span) {
  SafetyScene s;
  const double phi = rng.uniform(0.0, std::numbers::pi);
  Mat2 R;
  R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  const Vec2 lam(rng.uniform(0.3, 1.0), rng.uniform(0.3, 1.0));
  s.H = R * lam.asDiagonal() * R.transpose();
  for (int i = 0; i < n; ++i) {
    const Vec2 p(rng.uniform(-span, span), rng.uniform(-span, span));
    OwnMeasurement o;
    o.id = i;
    o.grad = -2.0 * s.H * p;
    o.hess = -2.0 * s.H;
    o.grad_offset = o.grad;
    o.hess_offset = o.hess;
    o.theta = rng.uniform(-std::numbers::pi, std::numbers::pi);
    o.v = rng.uniform(-0.3, 0.6);
    o.is_leader = i == 0;
    s.selves.push_back(o);
    s.positions.push_back(p);
    s.nominal.push_back(SafetyNominal{rng.uniform(-0.5, 1.0), rng.uniform(-2.0, 2.0)});
  }
  s.msgs.resize(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      if (i == j || (s.selves[j].grad - s.selves[i].grad).norm() >= r) continue;
      NeighborMessage m;
      m.id = j;
      m.grad = s.selves[j].grad;
      m.hess = s.selves[j].hess;
      m.v = s.selves[j].v;
      m.theta = s.selves[j].theta;
      m.rel_pos = s.positions[j] - s.positions[i];
      m.is_leader = j == 0;
      s.msgs[i].push_back(m);
    }
  return s;
}

/// Agent i's filter input in the scene (no obstacles).
inline AgentSafetyInput agent_input(const SafetyScene& sc, int i) {
  AgentSafetyInput in;
  in.agent = i;
  in.view = LocalView{sc.selves[i], sc.msgs[i]};
  in.v_nom = sc.nominal[i].v;
  in.omega_nom = sc.nominal[i].omega;
  in.position = sc.positions[i];
  return in;
}

}  // namespace flockbox::test
