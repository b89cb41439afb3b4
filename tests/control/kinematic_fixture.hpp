#pragma once
// Test-only double-precision kinematics: unicycles ẋ = v cos θ, ẏ = v sin θ, θ̇ = ω in a quadratic
// field J = −(p−c)ᵀH(p−c) (∇J = −2H(p−c), ∇²J = −2H), static complete graph, agent 0 the leader
// (eq:SS), followers on one flocking law, implicit speeds solved by the Jacobi fixed point every
// RK4 stage (direct solve as a counted fallback). Independent of src/field on purpose.
#include <cmath>
#include <numbers>
#include <vector>

#include "control/implicit_speed.hpp"
#include "control/leader_law.hpp"
#include "control/orientation_based_law.hpp"
#include "control/orientation_free_law.hpp"
#include "core/random.hpp"

namespace flockbox::test {

struct QuadField {
  Vec2 c = Vec2::Zero();
  Mat2 H = Mat2::Identity();
  Vec2 grad(const Vec2& p) const { return -2.0 * H * (p - c); }
  Mat2 hess() const { return -2.0 * H; }
  double value(const Vec2& p) const { return -(p - c).dot(H * (p - c)); }
};

/// Rotated anisotropic H = R(φ) diag(1, kappa) R(φ)ᵀ, random φ and source c in [−1, 1]².
inline QuadField random_field(Rng& rng, double kappa) {
  const double phi = rng.uniform(0.0, std::numbers::pi);
  Mat2 R;
  R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  QuadField f;
  f.H = R * Eigen::Vector2d(1.0, kappa).asDiagonal() * R.transpose();
  f.c = Vec2(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
  return f;
}

struct Agent {
  Vec2 p = Vec2::Zero();
  double theta = 0.0;
};

enum class FollowerLaw { kFree, kBased };

struct Group {
  QuadField field;
  FollowerLaw law = FollowerLaw::kFree;
  LeaderGains lg = DefaultLeaderGains();
  OrientationFreeGains fg = DefaultOrientationFreeGains();
  OrientationBasedGains bg = DefaultOrientationBasedGains();
  std::vector<double> v_warm;  ///< warm start for the fixed point
  int fallbacks = 0;           ///< stages where Jacobi did not converge and the direct solve was used
  long iters = 0;   ///< total Jacobi sweeps (diagnostic)
  long solves = 0;  ///< fixed-point solves
  int unsolved = 0;            ///< stages where neither worked

  OwnMeasurement measure(const Agent& a, int id) const {
    OwnMeasurement s;
    s.id = id;
    s.grad = field.grad(a.p);
    s.hess = field.hess();
    s.grad_offset = field.grad(a.p + fg.d_o * heading(a.theta));
    s.hess_offset = field.hess();
    s.theta = a.theta;
    s.is_leader = id == 0;
    return s;
  }

  NominalCommand law_of(int i, const LocalView& view) const {
    if (i == 0) return leader_law(view.self, lg);
    return law == FollowerLaw::kFree ? orientation_free_law(view, fg) : orientation_based_law(view, bg);
  }

  /// Commands of all agents with the implicit speeds solved.
  std::vector<NominalCommand> commands(const std::vector<Agent>& x) {
    const int n = static_cast<int>(x.size());
    std::vector<OwnMeasurement> selves;
    std::vector<std::vector<NeighborMessage>> nbrs(x.size());
    for (int i = 0; i < n; ++i) selves.push_back(measure(x[static_cast<std::size_t>(i)], i));
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        if (j == i) continue;
        const auto& sj = selves[static_cast<std::size_t>(j)];
        NeighborMessage m;
        m.id = j;
        m.grad = sj.grad;
        m.hess = sj.hess;
        m.theta = sj.theta;
        m.rel_pos = x[static_cast<std::size_t>(j)].p - x[static_cast<std::size_t>(i)].p;
        m.is_leader = j == 0;
        nbrs[static_cast<std::size_t>(i)].push_back(m);
      }
    }
    auto law = [this](int i, const LocalView& v) { return law_of(i, v); };
    if (v_warm.size() != x.size()) v_warm.assign(x.size(), 0.0);
    const SpeedSweep sweep = make_speed_sweep(selves, nbrs, law);
    const FixedPointResult r = iterate_fixed_point(v_warm, 200, 1e-10, sweep);
    iters += r.iterations;
    ++solves;
    if (!r.converged) {
      const AffineSpeedSystem sys = probe_affine_sweep(n, sweep);
      if (solve_affine_direct(sys, v_warm)) ++fallbacks; else ++unsolved;
    }
    return evaluate_commands(selves, nbrs, law, v_warm);
  }

  struct Deriv {
    std::vector<Vec2> pd;
    std::vector<double> thd;
  };
  Deriv deriv(const std::vector<Agent>& x) {
    const auto cmd = commands(x);
    Deriv d;
    for (std::size_t i = 0; i < x.size(); ++i) {
      d.pd.push_back(cmd[i].v * heading(x[i].theta));
      d.thd.push_back(cmd[i].omega);
    }
    return d;
  }
  static std::vector<Agent> add(const std::vector<Agent>& x, const Deriv& d, double h) {
    std::vector<Agent> y = x;
    for (std::size_t i = 0; i < x.size(); ++i) {
      y[i].p += h * d.pd[i];
      y[i].theta += h * d.thd[i];
    }
    return y;
  }
  void rk4(std::vector<Agent>& x, double dt) {
    const Deriv k1 = deriv(x);
    const Deriv k2 = deriv(add(x, k1, dt / 2));
    const Deriv k3 = deriv(add(x, k2, dt / 2));
    const Deriv k4 = deriv(add(x, k3, dt));
    for (std::size_t i = 0; i < x.size(); ++i) {
      x[i].p += dt / 6 * (k1.pd[i] + 2 * k2.pd[i] + 2 * k3.pd[i] + k4.pd[i]);
      x[i].theta += dt / 6 * (k1.thd[i] + 2 * k2.thd[i] + 2 * k3.thd[i] + k4.thd[i]);
    }
  }
};

/// e_io of follower i from the definitions (eq:ori_uncon_error), complete graph.
inline double e_io_of(const Group& g, const std::vector<Agent>& x, std::size_t i) {
  Vec2 m = Vec2::Zero();
  for (std::size_t j = 0; j < x.size(); ++j) if (j != i) m += g.field.grad(x[j].p);
  m /= static_cast<double>(x.size() - 1);
  return (m - g.field.grad(x[i].p + g.fg.d_o * heading(x[i].theta))).norm() - g.fg.d_star;
}

/// ẽ_i of follower i from the definitions (eq:ori_con_error), complete graph.
inline Vec2 e_tilde_of(const Group& g, const std::vector<Agent>& x, std::size_t i) {
  Vec2 m = Vec2::Zero();
  for (std::size_t j = 0; j < x.size(); ++j) if (j != i) m += g.field.grad(x[j].p);
  m /= static_cast<double>(x.size() - 1);
  return m - g.field.grad(x[i].p) - g.bg.d_star * heading(x[i].theta);
}

/// n agents with positions in [−L, L]² and uniform headings.
inline std::vector<Agent> random_agents(Rng& rng, int n, double L) {
  std::vector<Agent> x(static_cast<std::size_t>(n));
  for (auto& a : x) {
    a.p = Vec2(rng.uniform(-L, L), rng.uniform(-L, L));
    a.theta = rng.uniform(-std::numbers::pi, std::numbers::pi);
  }
  return x;
}

}  // namespace flockbox::test
