// filter: "flockbox" — discrete-time band invariance by randomized simulation (semi-implicit Euler,
// double precision), plus the algebra the proof rests on (docs/safety.md §flockbox).
#include "safety/flockbox_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "core/random.hpp"

namespace flockbox {
namespace {

constexpr double kPi = std::numbers::pi;

SafetyParams test_params() {
  SafetyParams p = DefaultSafetyParamsDef();
  p.r = 1.0;
  p.d_r = 0.2;
  p.band_margin = 0.02;
  p.a_min = -2.0;
  p.a_max = 2.0;
  p.omega_min = -3.0;
  p.omega_max = 3.0;
  p.brake = 1.5;
  p.dt = 0.02;
  p.k_a = 4.0;
  p.kappa = 0.9;
  return p;
}

// J = −(p−c)ᵀH(p−c) − β Σ s_k log cosh(w_kᵀ(p−c)/s_k): quadratic when β = 0, else a non-quadratic
// strongly concave field with −A·I ≤ ∇²J ≤ −B·I, A = 2λ_max(H) + β Σ‖w_k‖²/s_k, B = 2λ_min(H).
struct Field {
  Mat2 H;
  Vec2 c;
  double beta = 0.0;
  std::vector<std::pair<Vec2, double>> ridges;  // (w_k, s_k)
  Vec2 grad(const Vec2& p) const {
    Vec2 g = -2.0 * H * (p - c);
    for (const auto& [w, sk] : ridges) g -= beta * std::tanh(w.dot(p - c) / sk) * w;
    return g;
  }
  Mat2 hess(const Vec2& p) const {
    Mat2 M = -2.0 * H;
    for (const auto& [w, sk] : ridges) {
      const double ch = std::cosh(w.dot(p - c) / sk);
      M -= beta / (sk * ch * ch) * w * w.transpose();
    }
    return M;
  }
  double lipschitz() const {
    double A = 2.0 * H.eigenvalues().real().maxCoeff();
    for (const auto& [w, sk] : ridges) A += beta * w.squaredNorm() / sk;
    return A;
  }
  double curvature_lower() const { return 2.0 * H.eigenvalues().real().minCoeff(); }
};

Field random_field(Rng& rng) {
  const double phi = rng.uniform(0.0, kPi);
  Mat2 R;
  R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  const Vec2 lam(rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5));
  Field f;
  f.H = R * lam.asDiagonal() * R.transpose();
  f.c = Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2));
  return f;
}

Field random_nonquadratic_field(Rng& rng) {
  Field f = random_field(rng);
  f.beta = rng.uniform(0.3, 1.0);
  for (int k = 0; k < 2; ++k) {
    const double a = rng.uniform(-kPi, kPi);
    f.ridges.emplace_back(Vec2(std::cos(a), std::sin(a)), rng.uniform(0.2, 0.6));
  }
  return f;
}

struct Agent {
  Vec2 p = Vec2::Zero();
  double theta = 0.0;
  double v = 0.0;
  FlockboxFilterState mem;
  // Adversarial nominal: mode, target, hold time.
  int mode = 0;
  int target = 0;
  int hold = 0;
  double v_cmd = 0.0;
  double w_cmd = 0.0;
};

double mu_of(const Field& f, const Agent& a, const Agent& b) { return (f.grad(b.p) - f.grad(a.p)).norm(); }

// Nominal [v_nom, ω_nom]: random, toward a target (pushes the lower edge), away from it (upper edge),
// or full speed circling. Re-drawn every few dozen steps.
void nominal(const std::vector<Agent>& ag, std::size_t i, Rng& rng, double& v_nom, double& w_nom) {
  Agent& a = const_cast<Agent&>(ag[i]);
  if (a.hold-- <= 0) {
    a.mode = static_cast<int>(rng.index(4));
    a.target = static_cast<int>(rng.index(ag.size()));
    if (a.target == static_cast<int>(i)) a.target = static_cast<int>((i + 1) % ag.size());
    a.hold = 10 + static_cast<int>(rng.index(150));
    a.v_cmd = rng.uniform(-4.0, 4.0);
    a.w_cmd = rng.uniform(-4.0, 4.0);
  }
  const Vec2 to = ag[a.target].p - a.p;
  const double bearing = std::atan2(to.y(), to.x());
  switch (a.mode) {
    case 0: v_nom = a.v_cmd; w_nom = a.w_cmd; break;
    case 1: v_nom = 4.0; w_nom = 6.0 * wrap_angle(bearing - a.theta); break;        // ram
    case 2: v_nom = 4.0; w_nom = 6.0 * wrap_angle(bearing + kPi - a.theta); break;  // flee
    default: v_nom = -4.0; w_nom = 6.0 * wrap_angle(bearing + kPi - a.theta); break; // reverse into it
  }
}

LocalView view_of(const Field& f, const std::vector<Agent>& ag, std::size_t i, double r,
                  std::vector<NeighborMessage>& buf) {
  buf.clear();
  for (std::size_t j = 0; j < ag.size(); ++j) {
    if (j == i || !(mu_of(f, ag[i], ag[j]) < r)) continue;
    NeighborMessage nb;
    nb.id = static_cast<int>(j);
    nb.grad = f.grad(ag[j].p);
    nb.hess = f.hess(ag[j].p);
    nb.v = ag[j].v;
    nb.theta = ag[j].theta;
    nb.rel_pos = ag[j].p - ag[i].p;
    buf.push_back(nb);
  }
  LocalView v;
  v.self.id = static_cast<int>(i);
  v.self.grad = f.grad(ag[i].p);
  v.self.hess = f.hess(ag[i].p);
  v.self.theta = ag[i].theta;
  v.self.v = ag[i].v;
  v.neighbors = std::span<const NeighborMessage>(buf.data(), buf.size());
  return v;
}

// Initial configuration satisfying the assumptions: v = 0, every pair either an edge with
// μ ∈ [d_r + δ, r − δ] or a non-edge with μ ≥ r, graph connected (chain placement).
std::vector<Agent> initial(const Field& f, int n, const SafetyParams& p, Rng& rng, bool isolated) {
  if (isolated) {  // every pair μ ≥ r: no edges, agents meet only by driving into each other
    std::vector<Agent> ag(n);
    for (int k = 0; k < n; ++k) {
      for (bool ok = false; !ok;) {
        ag[k].p = Vec2(rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5));
        ok = true;
        for (int j = 0; j < k; ++j) ok = ok && mu_of(f, ag[j], ag[k]) >= p.r;
      }
      ag[k].theta = rng.uniform(-kPi, kPi);
    }
    return ag;
  }
  for (;;) {
    std::vector<Agent> ag(n);
    ag[0].p = Vec2(rng.uniform(-3, 3), rng.uniform(-3, 3));
    bool ok = true;
    for (int k = 1; k < n && ok; ++k) {
      bool placed = false;
      for (int tries = 0; tries < 200 && !placed; ++tries) {
        const Agent& anchor = ag[rng.index(k)];
        const double ang = rng.uniform(-kPi, kPi);
        const Vec2 u(std::cos(ang), std::sin(ang));
        const double mu = rng.uniform(p.d_r + p.band_margin, p.r - p.band_margin);
        ag[k].p = anchor.p + mu / (f.hess(anchor.p) * u).norm() * u;
        placed = true;
        for (int j = 0; j < k; ++j) {
          const double m = mu_of(f, ag[j], ag[k]);
          if (m < p.d_r + p.band_margin || (m > p.r - p.band_margin && m < p.r)) placed = false;
        }
      }
      ok = placed;
    }
    if (!ok) continue;
    for (auto& a : ag) a.theta = rng.uniform(-kPi, kPi);
    return ag;
  }
}

struct SimStats {
  long steps = 0;
  long lower_violations = 0;   // neighbour pair with μ < d_r + δ (and any pair with μ ≤ d_r)
  long upper_violations = 0;   // adopted pair (or initial edge, nominal-only run) with μ ≥ r − δ
  long box_violations = 0;
  long nan = 0;
  long infeasible = 0;
  long asym_adoption = 0;
  long band_conflicts = 0;
  long tentative = 0;
  long band_edge = 0;
  long hessian_mismatch = 0;
  long wanting = 0;  // agent-steps with |v_nom| > 0.1
  long frozen = 0;   // ... of which |v'| < 1e-3
  long frozen_unjustified = 0;  // ... while the nominal motion is compatible with every active margin
  double min_mu = std::numeric_limits<double>::infinity();
  double max_adopted_mu = 0.0;
};

struct SimOpts {
  bool directional = true;   // SafetyParams::directional
  bool affine = true;        // SafetyParams::affine_gradient (false: curvature-bound model)
  bool nonquadratic = false; // log-cosh field (needs affine = false)
  bool chord = false;        // exact unicycle arc per step (the simulator's velocity mode) instead of o(θ')
  bool goals = false;        // "reasonable" nominal: drive toward random goals near the flock
};

// Goal-seeking nominal: forward or reverse toward the goal, turn toward it (gains chosen for dt = 0.02).
void goal_nominal(const Agent& a, const Vec2& goal, double& v_nom, double& w_nom) {
  const Vec2 to = goal - a.p;
  const double dist = to.norm();
  double err = wrap_angle(std::atan2(to.y(), to.x()) - a.theta);
  double sgn = 1.0;
  if (std::abs(err) > 0.5 * kPi) {
    sgn = -1.0;
    err = wrap_angle(err - kPi);
  }
  v_nom = sgn * std::min(0.8, 2.0 * dist) * std::cos(err);
  w_nom = 4.0 * err;
}

SimStats simulate(std::uint64_t seed, int n, int steps, bool use_filter, bool isolated = false,
                  const SimOpts& opt = SimOpts{}) {
  Rng rng(seed);
  const Field f = opt.nonquadratic ? random_nonquadratic_field(rng) : random_field(rng);
  SafetyParams p = test_params();
  p.lipschitz = f.lipschitz();
  p.directional = opt.directional;
  p.affine_gradient = opt.affine;
  p.curvature_lower = f.curvature_lower();
  const FlockboxFilter filt(p);
  std::vector<Agent> ag = initial(f, n, p, rng, isolated);
  std::vector<std::vector<bool>> initial_edge(n, std::vector<bool>(n, false));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) initial_edge[i][j] = i != j && mu_of(f, ag[i], ag[j]) < p.r;
  SimStats st;
  std::vector<NeighborMessage> buf;
  std::vector<double> a_cmd(n), w_cmd(n);
  const double tol = 1e-12;
  std::vector<Vec2> goal(n, Vec2::Zero());
  std::vector<int> goal_hold(n, 0);
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < n; ++i) {
      double v_nom = 0, w_nom = 0;
      if (opt.goals) {
        // "Reasonable" nominal: every 3–8 s the flock is sent by a common random displacement (≤ 1 m),
        // each goal jittered by ≤ 0.1 gradient units, so pairs approach and leave their margins.
        if (i == 0 && goal_hold[0]-- <= 0) {
          const double ang = rng.uniform(-kPi, kPi), rad = std::sqrt(rng.uniform(0.0, 1.0));
          const Vec2 d = rad * Vec2(std::cos(ang), std::sin(ang));
          for (int k = 0; k < n; ++k) {
            const double aj = rng.uniform(-kPi, kPi), rj = 0.1 * std::sqrt(rng.uniform(0.0, 1.0));
            goal[k] = ag[k].p + d + f.hess(ag[k].p).inverse() * Vec2(rj * std::cos(aj), rj * std::sin(aj));
          }
          goal_hold[0] = 150 + static_cast<int>(rng.index(250));
        }
        goal_nominal(ag[i], goal[i], v_nom, w_nom);
      } else {
        nominal(ag, i, rng, v_nom, w_nom);
      }
      if (use_filter) {
        const LocalView view = view_of(f, ag, i, p.r, buf);
        const FilterResult res = filt.filter(view, v_nom, w_nom, ag[i].mem);
        a_cmd[i] = res.a;
        w_cmd[i] = res.omega;
        st.infeasible += res.infeasible ? 1 : 0;
        st.band_conflicts += res.band_conflict ? 1 : 0;
        st.tentative += res.tentative;
        st.nan += res.nan_input ? 1 : 0;
        st.band_edge += res.band_edge;
        st.hessian_mismatch += res.hessian_mismatch;
      } else {
        a_cmd[i] = std::clamp(p.k_a * (v_nom - ag[i].v), p.a_min, p.a_max);
        w_cmd[i] = std::clamp(w_nom, p.omega_min, p.omega_max);
      }
      if (!(a_cmd[i] >= p.a_min && a_cmd[i] <= p.a_max && w_cmd[i] >= p.omega_min && w_cmd[i] <= p.omega_max)) {
        ++st.box_violations;
      }
      const double v1 = ag[i].v + a_cmd[i] * p.dt;
      if (std::abs(v_nom) > 0.1) {
        ++st.wanting;
        if (std::abs(v1) < 1e-3) {
          ++st.frozen;
          // Justified when the nominal motion pushes into an active margin (within 0.02 of it).
          const Vec2 u = (v_nom > 0 ? 1.0 : -1.0) * heading(ag[i].theta);
          bool justified = false;
          for (int j = 0; j < n; ++j) {
            const double mu = j == i ? p.r : mu_of(f, ag[i], ag[j]);
            if (!(mu < p.r)) continue;
            const double rate = ((f.grad(ag[j].p) - f.grad(ag[i].p)) / mu).dot(f.hess(ag[i].p) * u);  // > 0: approach
            if ((mu < p.d_r + p.band_margin + 0.02 && rate > 0) || (mu > p.r - p.band_margin - 0.02 && rate < 0))
              justified = true;
          }
          if (!justified) ++st.frozen_unjustified;
        }
      }
    }
    // Semi-implicit Euler (Box2D order): velocity, heading, then position with the new velocity.
    // Or the exact unicycle arc (chord along θ + ω dt/2, length v' dt sinc), as World::command_velocity.
    for (int i = 0; i < n; ++i) {
      ag[i].v += a_cmd[i] * p.dt;
      if (opt.chord) {
        const double h = 0.5 * w_cmd[i] * p.dt;
        const double sinc = std::abs(h) < 1e-8 ? 1.0 - h * h / 6.0 : std::sin(h) / h;
        ag[i].p += ag[i].v * sinc * p.dt * heading(ag[i].theta + h);
        ag[i].theta = wrap_angle(ag[i].theta + w_cmd[i] * p.dt);
      } else {
        ag[i].theta = wrap_angle(ag[i].theta + w_cmd[i] * p.dt);
        ag[i].p += ag[i].v * p.dt * heading(ag[i].theta);
      }
      if (!ag[i].p.allFinite() || !std::isfinite(ag[i].v)) ++st.nan;
    }
    for (int i = 0; i < n; ++i) {
      for (int j = i + 1; j < n; ++j) {
        const double mu = mu_of(f, ag[i], ag[j]);
        st.min_mu = std::min(st.min_mu, mu);
        if (mu <= p.d_r || (mu < p.r && mu < p.d_r + p.band_margin - tol)) ++st.lower_violations;
        const bool ai = std::binary_search(ag[i].mem.adopted.begin(), ag[i].mem.adopted.end(), j);
        const bool aj = std::binary_search(ag[j].mem.adopted.begin(), ag[j].mem.adopted.end(), i);
        if (ai != aj) ++st.asym_adoption;
        const bool prot = use_filter ? ai : static_cast<bool>(initial_edge[i][j]);
        if (prot) {
          st.max_adopted_mu = std::max(st.max_adopted_mu, mu);
          if (mu > p.r - p.band_margin + tol) ++st.upper_violations;
        }
        if (initial_edge[i][j] && mu >= p.r) ++st.upper_violations;  // initial edge broken
      }
    }
    ++st.steps;
  }
  return st;
}

TEST(FlockboxFilter, ProofAlgebra) {
  const FlockboxFilter f(test_params());
  const SafetyParams& p = f.params();
  Rng rng(1);
  for (int k = 0; k < 10000; ++k) {
    const double v = rng.uniform(-5, 5);
    // Braking: g(v') = c(v) − 1.5 b dt² when |v| ≥ b dt, else 0; always ≤ c(v).
    const double vb = v + f.brake_accel(v) * p.dt;
    const double g = f.next_cost(vb);
    if (std::abs(v) >= p.brake * p.dt) EXPECT_NEAR(g, f.commitment(v) - 1.5 * p.brake * p.dt * p.dt, 1e-12);
    else EXPECT_EQ(vb, 0.0);
    EXPECT_LE(g, f.commitment(v) + 1e-15);
    EXPECT_LE(std::abs(f.brake_accel(v)), p.brake);
    // g(v') = c(v') + |v'| dt, and speed_cap inverts g.
    EXPECT_NEAR(f.next_cost(v), f.commitment(v) + std::abs(v) * p.dt, 1e-12);
    const double K = rng.uniform(0, 3);
    EXPECT_NEAR(f.next_cost(f.speed_cap(K)), K, 1e-12 * (1 + K));
  }
  EXPECT_EQ(f.speed_cap(0.0), 0.0);
  EXPECT_EQ(f.speed_cap(-1e-3), -1.0);
}

TEST(FlockboxFilter, RejectsBadParams) {
  SafetyParams p = test_params();
  p.brake = 2.5;  // > −a_min
  EXPECT_THROW(FlockboxFilter{p}, std::invalid_argument);
  p = test_params();
  p.band_margin = 0.0;
  EXPECT_THROW(FlockboxFilter{p}, std::invalid_argument);
  p = test_params();
  p.band_margin = 0.5;  // r − d_r − 2δ < 0
  EXPECT_THROW(FlockboxFilter{p}, std::invalid_argument);
  p = test_params();
  p.lipschitz = 0.0;
  EXPECT_THROW(FlockboxFilter{p}, std::invalid_argument);
}

TEST(FlockboxFilter, NoNeighboursIsAClampToBoxAndFormationCap) {
  const FlockboxFilter f(test_params());
  const SafetyParams& p = f.params();
  FlockboxFilterState st;
  LocalView view;
  view.self.grad = Vec2(0.3, 0.1);
  view.self.hess = -2.0 * Mat2::Identity();
  view.self.v = 0.1;
  FilterResult r = f.filter(view, 0.15, 10.0, st);
  EXPECT_NEAR(r.a, p.k_a * 0.05, 1e-15);  // unconstrained: a_nom itself
  EXPECT_EQ(r.omega, p.omega_max);
  r = f.filter(view, 100.0, 0.0, st);
  const double vmax = f.speed_cap(f.formation_cap());
  EXPECT_NEAR(view.self.v + r.a * p.dt, std::min(vmax, view.self.v + p.a_max * p.dt), 1e-12);
  EXPECT_FALSE(r.infeasible);
  EXPECT_EQ(r.min_h, 0.0);
}

TEST(FlockboxFilter, NanInputBrakes) {
  const FlockboxFilter f(test_params());
  FlockboxFilterState st;
  LocalView view;
  view.self.v = 1.0;
  view.self.grad = Vec2(NAN, 0.0);
  const FilterResult r = f.filter(view, 1.0, 1.0, st);
  EXPECT_TRUE(r.nan_input);
  EXPECT_EQ(r.status, QpStatus::kInvalidInput);
  EXPECT_DOUBLE_EQ(r.a, -f.params().brake);
  EXPECT_EQ(r.omega, 0.0);
}

TEST(FlockboxFilter, AdoptionIsSymmetricAndTentativeUntilInvariantHolds) {
  SafetyParams adopting = test_params();
  adopting.adopt_new_edges = true;  // new edges join the upper band once their invariant holds (off by default)
  const FlockboxFilter f(adopting);
  const SafetyParams& p = f.params();
  FlockboxFilterState si, sj;
  si.initialized = sj.initialized = true;  // not the first step: no initial-edge adoption
  auto make = [&](double mu, double vi, double vj, LocalView& vw_i, LocalView& vw_j, NeighborMessage& ni,
                  NeighborMessage& nj) {
    vw_i.self.id = 0;
    vw_i.self.grad = Vec2(0.0, 0.0);
    vw_i.self.v = vi;
    vw_j.self.id = 1;
    vw_j.self.grad = Vec2(mu, 0.0);
    vw_j.self.v = vj;
    nj = NeighborMessage{1, vw_j.self.grad, Mat2::Zero(), vj, 0.0, Vec2(mu / p.lipschitz, 0), false};
    ni = NeighborMessage{0, vw_i.self.grad, Mat2::Zero(), vi, 0.0, Vec2(-mu / p.lipschitz, 0), false};
    vw_i.neighbors = std::span<const NeighborMessage>(&nj, 1);
    vw_j.neighbors = std::span<const NeighborMessage>(&ni, 1);
  };
  LocalView vi, vj;
  NeighborMessage ni, nj;
  make(p.r - 0.5 * p.band_margin, 0.0, 0.0, vi, vj, ni, nj);  // σ_up < 0
  FilterResult ri = f.filter(vi, 1.0, 0.0, si), rj = f.filter(vj, 1.0, 0.0, sj);
  EXPECT_EQ(ri.tentative, 1);
  EXPECT_EQ(rj.tentative, 1);
  EXPECT_FALSE(ri.neighbors[0].adopted);
  EXPECT_TRUE(si.adopted.empty() && sj.adopted.empty());
  make(0.7, 0.3, 0.2, vi, vj, ni, nj);  // σ_up = 0.28 − L c ≥ 0
  ri = f.filter(vi, 1.0, 0.0, si);
  rj = f.filter(vj, 1.0, 0.0, sj);
  EXPECT_EQ(ri.neighbors[0].sigma_up, rj.neighbors[0].sigma_up);  // bitwise: same shared data
  EXPECT_EQ(si.adopted, std::vector<int>{1});
  EXPECT_EQ(sj.adopted, std::vector<int>{0});
  // The neighbour leaves the view: counted, forgotten.
  vi.neighbors = {};
  ri = f.filter(vi, 1.0, 0.0, si);
  EXPECT_EQ(ri.adopted_lost, 1);
  EXPECT_TRUE(si.adopted.empty());
}

TEST(FlockboxFilter, TwoAgentRandomizedBandInvariance) {
  SimStats tot;
  int seeds = 300;
  for (int s = 0; s < seeds; ++s) {
    const SimStats st = simulate(1000 + s, 2, 3000, true);
    tot.steps += st.steps;
    EXPECT_EQ(st.lower_violations, 0) << "seed " << 1000 + s << " min mu " << st.min_mu;
    EXPECT_EQ(st.upper_violations, 0) << "seed " << 1000 + s << " max mu " << st.max_adopted_mu;
    EXPECT_EQ(st.box_violations, 0);
    EXPECT_EQ(st.nan, 0);
    EXPECT_EQ(st.infeasible, 0) << "seed " << 1000 + s;
    EXPECT_EQ(st.asym_adoption, 0);
    tot.band_conflicts += st.band_conflicts;
    tot.min_mu = std::min(tot.min_mu, st.min_mu);
  }
  EXPECT_EQ(tot.steps, 300L * 3000L);
  EXPECT_GT(tot.band_conflicts, 0);  // the adversary does reach the edges
  const SafetyParams p = test_params();
  EXPECT_LT(tot.min_mu, p.d_r + 2.0 * p.band_margin);  // and gets close: the test is not vacuous
}

TEST(FlockboxFilter, MultiAgentRandomizedBandInvariance) {
  long tentative = 0;
  for (int s = 0; s < 100; ++s) {
    const SimStats st = simulate(5000 + s, 6, 2000, true);
    EXPECT_EQ(st.lower_violations, 0) << "seed " << 5000 + s << " min mu " << st.min_mu;
    EXPECT_EQ(st.upper_violations, 0) << "seed " << 5000 + s << " max mu " << st.max_adopted_mu;
    EXPECT_EQ(st.box_violations, 0);
    EXPECT_EQ(st.nan, 0);
    EXPECT_EQ(st.infeasible, 0) << "seed " << 5000 + s;
    EXPECT_EQ(st.asym_adoption, 0) << "seed " << 5000 + s;
    tentative += st.tentative;
  }
  EXPECT_GT(tentative, 0);  // new edges did appear and were first tentative
}

TEST(FlockboxFilter, IsolatedAgentsMeetInsideTheBand) {
  // No initial edges: every edge is new, so only the formation cap makes them enter with σ_lo ≥ 0.
  long tentative = 0, nominal_bad = 0;
  for (int s = 0; s < 100; ++s) {
    const SimStats st = simulate(9000 + s, 5, 2000, true, true);
    EXPECT_EQ(st.lower_violations, 0) << "seed " << 9000 + s << " min mu " << st.min_mu;
    EXPECT_EQ(st.upper_violations, 0) << "seed " << 9000 + s << " max mu " << st.max_adopted_mu;
    EXPECT_EQ(st.box_violations + st.nan + st.infeasible + st.asym_adoption, 0) << "seed " << 9000 + s;
    tentative += st.tentative;
    nominal_bad += simulate(9000 + s, 5, 2000, false, true).lower_violations > 0 ? 1 : 0;
  }
  EXPECT_GT(tentative, 0);
  EXPECT_GT(nominal_bad, 50);
}

TEST(FlockboxFilter, NominalOnlyViolatesTheBandOnTheSameSeeds) {
  int two_bad = 0, multi_bad = 0;
  for (int s = 0; s < 300; ++s) {
    const SimStats st = simulate(1000 + s, 2, 3000, false);
    two_bad += (st.lower_violations + st.upper_violations) > 0 ? 1 : 0;
  }
  for (int s = 0; s < 100; ++s) {
    const SimStats st = simulate(5000 + s, 6, 2000, false);
    multi_bad += (st.lower_violations + st.upper_violations) > 0 ? 1 : 0;
  }
  EXPECT_GT(two_bad, 150);
  EXPECT_GT(multi_bad, 50);
  std::printf("nominal-only band violations: %d/300 two-agent seeds, %d/100 six-agent seeds\n", two_bad, multi_bad);
}

TEST(FlockboxFilter, BandConflictIsReportedWhenHeldAtTheEdge) {
  // Two agents driven head-on: they stop at the lower edge and the filter says why.
  SafetyParams p = test_params();
  p.lipschitz = 2.0;  // H = I
  const FlockboxFilter f(p);
  FlockboxFilterState si, sj;
  Vec2 pi(0, 0), pj(0.4, 0);  // μ = 0.8
  double vi = 0, vj = 0, ti = 0, tj = kPi;
  bool conflict = false;
  double min_mu = 1e9;
  for (int s = 0; s < 4000; ++s) {
    NeighborMessage ni{0, -2.0 * pi, -2.0 * Mat2::Identity(), vi, ti, pi - pj, false};
    NeighborMessage nj{1, -2.0 * pj, -2.0 * Mat2::Identity(), vj, tj, pj - pi, false};
    LocalView wi, wj;
    wi.self.grad = -2.0 * pi;
    wi.self.v = vi;
    wi.self.theta = ti;
    wi.neighbors = std::span<const NeighborMessage>(&nj, 1);
    wj.self.grad = -2.0 * pj;
    wj.self.v = vj;
    wj.self.theta = tj;
    wj.neighbors = std::span<const NeighborMessage>(&ni, 1);
    const FilterResult ri = f.filter(wi, 2.0, 0.0, si);
    const FilterResult rj = f.filter(wj, 2.0, 0.0, sj);
    conflict = conflict || (s > 1000 && ri.band_conflict && rj.band_conflict);
    vi += ri.a * p.dt;
    vj += rj.a * p.dt;
    pi += vi * p.dt * heading(ti);
    pj += vj * p.dt * heading(tj);
    min_mu = std::min(min_mu, 2.0 * (pj - pi).norm());
  }
  EXPECT_TRUE(conflict);
  EXPECT_GE(min_mu, p.d_r + p.band_margin - 1e-12);
  EXPECT_LT(min_mu, p.d_r + p.band_margin + 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Directional certificates (docs/safety.md §flockbox "Directional certificates").

TEST(FlockboxFilter, DiskReachAndArcSupportMatchBruteForce) {
  Rng rng(7);
  for (int k = 0; k < 20000; ++k) {
    const double R = rng.uniform(0.2, 2.0);
    const double ang = rng.uniform(-kPi, kPi);
    const double rad = R * std::sqrt(rng.uniform(0.0, 1.0)) * (k % 10 == 0 ? 1.0 : rng.uniform(0.0, 1.0));
    const Vec2 y = (k % 7 == 0 ? R : rad) * Vec2(std::cos(ang), std::sin(ang));  // some exactly on the circle
    const Vec2 n(rng.uniform(-3, 3), rng.uniform(-3, 3));
    const double rho = k % 3 == 0 ? 0.0 : rng.uniform(0.0, 3.0);
    const double T = FlockboxFilter::disk_reach(y, n, rho, R);
    ASSERT_GE(T, 0.0);
    auto f = [&](double t) { return (y - 2.0 * t * n).norm() + 2.0 * t * rho; };
    const double Tcheck = std::isfinite(T) ? T : 50.0;
    for (int i = 0; i <= 200; ++i) ASSERT_LE(f(Tcheck * i / 200.0), R * (1 + 1e-9) + 1e-12) << k;
    if (std::isfinite(T) && T > 0) {  // tight: just beyond T the disk is left
      EXPECT_GT(f(T * (1 + 1e-6) + 1e-9), R * (1 - 1e-12)) << k;
    }
  }
  for (int k = 0; k < 20000; ++k) {
    const Vec2 c(rng.uniform(-3, 3), rng.uniform(-3, 3));
    const double th = rng.uniform(-kPi, kPi), d = rng.uniform(-0.5, 0.5);
    double best = -1e300;
    for (int i = 0; i <= 2000; ++i) best = std::max(best, c.dot(heading(th + d * i / 2000.0)));
    const double s = FlockboxFilter::arc_support(c, th, d);
    EXPECT_GE(s, best - 1e-12);
    EXPECT_LE(s, best + 1e-6 * (1 + c.norm()));
  }
}

TEST(FlockboxFilter, RejectsOmegaBoxWithoutZeroAndBadCurvature) {
  SafetyParams p = test_params();
  p.omega_min = 0.5;
  EXPECT_THROW(FlockboxFilter{p}, std::invalid_argument);
  p = test_params();
  p.curvature_lower = 2.5 * p.lipschitz;
  EXPECT_THROW(FlockboxFilter{p}, std::invalid_argument);
}

// Randomized band invariance for the variants: simulator-like integrator, curvature-bound model on
// quadratic and non-quadratic fields, and the original direction-agnostic rows.
void expect_safe(const SimStats& st, std::uint64_t seed, const char* what) {
  EXPECT_EQ(st.lower_violations, 0) << what << " seed " << seed << " min mu " << st.min_mu;
  EXPECT_EQ(st.upper_violations, 0) << what << " seed " << seed << " max mu " << st.max_adopted_mu;
  EXPECT_EQ(st.box_violations + st.nan + st.asym_adoption, 0) << what << " seed " << seed;
  EXPECT_EQ(st.infeasible, 0) << what << " seed " << seed;
  EXPECT_EQ(st.band_edge, 0) << what << " seed " << seed;
}

TEST(FlockboxFilter, DirectionalVariantsKeepTheBand) {
  SimOpts chord;
  chord.chord = true;
  SimOpts curv;
  curv.affine = false;
  SimOpts nonquad;
  nonquad.affine = false;
  nonquad.nonquadratic = true;
  nonquad.chord = true;
  SimOpts agnostic;
  agnostic.directional = false;
  long conflicts = 0;
  double min_mu = 1e9;
  for (int s = 0; s < 60; ++s) {
    for (const auto& [opt, name] : {std::pair{chord, "chord"}, std::pair{curv, "curvature model"},
                                    std::pair{nonquad, "non-quadratic"}, std::pair{agnostic, "agnostic"}}) {
      const SimStats two = simulate(1000 + s, 2, 3000, true, false, opt);
      const SimStats six = simulate(5000 + s, 6, 2000, true, false, opt);
      expect_safe(two, 1000 + s, name);
      expect_safe(six, 5000 + s, name);
      conflicts += two.band_conflicts;
      min_mu = std::min(min_mu, two.min_mu);
      EXPECT_EQ(two.hessian_mismatch + six.hessian_mismatch, 0);
    }
  }
  const SafetyParams p = test_params();
  EXPECT_GT(conflicts, 0);
  EXPECT_LT(min_mu, p.d_r + 2.0 * p.band_margin);
}

TEST(FlockboxFilter, NonQuadraticFieldIsDetectedInAffineMode) {
  // affine_gradient = true on a non-quadratic field breaks an assumption. Edges whose two Hessians differ
  // are detected and use the curvature model; edges whose Hessians happen to agree (both agents far
  // from the ridges) keep the affine model, which is then unjustified: a safety net, not a proof.
  SimOpts opt;
  opt.nonquadratic = true;
  long mismatch = 0, band_edge = 0, infeasible = 0, violations = 0;
  for (int s = 0; s < 20; ++s) {
    const SimStats st = simulate(5000 + s, 6, 1000, true, false, opt);
    EXPECT_EQ(st.box_violations + st.nan + st.asym_adoption, 0);
    mismatch += st.hessian_mismatch;
    band_edge += st.band_edge;
    infeasible += st.infeasible;
    violations += st.lower_violations + st.upper_violations;
  }
  EXPECT_GT(mismatch, 0);
  std::printf("affine flag on a non-quadratic field (20 six-agent seeds): %ld mismatched edge-steps, %ld band_edge, "
              "%ld infeasible, %ld band violations\n", mismatch, band_edge, infeasible, violations);
}

// Two agents at rest exactly at a band margin, nominal commands with a clear separating (lower) or
// closing (upper) component. Returns μ over time.
struct MarginRun {
  double mu0 = 0, mu_end = 0, min_mu = 1e9, max_mu = 0;
  long infeasible = 0;
};

// Semi-implicit Euler step of both agents of a pair under the filtered commands.
void advance_pair(std::vector<Agent>& ag, const double* a_cmd, const double* w_cmd, double dt) {
  for (int i = 0; i < 2; ++i) {
    ag[i].v += a_cmd[i] * dt;
    ag[i].theta = wrap_angle(ag[i].theta + w_cmd[i] * dt);
    ag[i].p += ag[i].v * dt * heading(ag[i].theta);
  }
}

MarginRun margin_run(std::uint64_t seed, bool upper, bool directional, int steps) {
  Rng rng(seed);
  const Field f = random_field(rng);
  SafetyParams p = test_params();
  p.lipschitz = f.lipschitz();
  p.directional = directional;
  const FlockboxFilter filt(p);
  const double ang = rng.uniform(-kPi, kPi);
  const Vec2 b(std::cos(ang), std::sin(ang));
  const double target = upper ? p.r - p.band_margin - 1e-12 : p.d_r + p.band_margin + 1e-12;
  std::vector<Agent> ag(2);
  ag[0].p = f.c + Vec2(rng.uniform(-1, 1), rng.uniform(-1, 1));
  ag[1].p = ag[0].p + target / (f.hess(ag[0].p) * b).norm() * b;
  const Mat2 M = f.hess(ag[0].p);
  const Vec2 x = f.grad(ag[1].p) - f.grad(ag[0].p);
  const Vec2 e = x / x.norm();
  // Headings within ±60° of "apart" (lower) / "toward" (upper) in metres, redrawn until the motion
  // separates (closes) in gradient space at a rate ≥ 0.3 L per m/s for both agents.
  for (int k = 0; k < 2; ++k) {
    for (;;) {
      const Vec2 base = ((k == 0) == upper ? b : Vec2(-b));
      const double th = std::atan2(base.y(), base.x()) + rng.uniform(-kPi / 3, kPi / 3);
      const double rate = (k == 0 ? -1.0 : 1.0) * e.dot(M * heading(th));  // dμ/ds to first order
      if ((upper ? -rate : rate) >= 0.3 * p.lipschitz) {
        ag[k].theta = th;
        break;
      }
    }
  }
  MarginRun out;
  out.mu0 = mu_of(f, ag[0], ag[1]);
  std::vector<NeighborMessage> buf;
  for (int s = 0; s < steps; ++s) {
    double a_cmd[2], w_cmd[2];
    for (int i = 0; i < 2; ++i) {
      const LocalView view = view_of(f, ag, static_cast<std::size_t>(i), p.r, buf);
      const FilterResult r = filt.filter(view, 1.0, 0.0, ag[i].mem);
      a_cmd[i] = r.a;
      w_cmd[i] = r.omega;
      out.infeasible += r.infeasible ? 1 : 0;
    }
    advance_pair(ag, a_cmd, w_cmd, p.dt);
    const double mu = mu_of(f, ag[0], ag[1]);
    out.min_mu = std::min(out.min_mu, mu);
    out.max_mu = std::max(out.max_mu, mu);
  }
  out.mu_end = mu_of(f, ag[0], ag[1]);
  return out;
}

TEST(FlockboxFilter, LivenessAtLowerMarginSeparates) {
  const SafetyParams p = test_params();
  double sum = 0, worst = 1e9, old_max = 0;
  for (int s = 0; s < 50; ++s) {
    const MarginRun nw = margin_run(300 + s, false, true, 50);  // 1 s
    const MarginRun old = margin_run(300 + s, false, false, 50);
    EXPECT_GE(nw.max_mu - nw.mu0, 0.05) << "seed " << 300 + s;
    EXPECT_GE(nw.min_mu, p.d_r + p.band_margin - 1e-12);
    EXPECT_LE(nw.max_mu, p.r - p.band_margin + 1e-12);
    EXPECT_EQ(nw.infeasible, 0);
    const double old_move = std::max(old.max_mu - old.mu0, old.mu0 - old.min_mu);
    EXPECT_LT(old_move, 1e-3) << "the agnostic filter freezes";
    old_max = std::max(old_max, old_move);
    sum += nw.max_mu - nw.mu0;
    worst = std::min(worst, nw.max_mu - nw.mu0);
  }
  std::printf("lower margin, 1 s: mean max Δμ = %.3f, worst %.3f (agnostic, from σ = 1e-12: max %.1e)\n", sum / 50, worst, old_max);
}

TEST(FlockboxFilter, LivenessAtUpperMarginCloses) {
  const SafetyParams p = test_params();
  double sum = 0, worst = 1e9, old_max = 0;
  for (int s = 0; s < 50; ++s) {
    const MarginRun nw = margin_run(400 + s, true, true, 50);
    const MarginRun old = margin_run(400 + s, true, false, 50);
    EXPECT_GE(nw.mu0 - nw.min_mu, 0.05) << "seed " << 400 + s;
    EXPECT_GE(nw.min_mu, p.d_r + p.band_margin - 1e-12);
    EXPECT_LE(nw.max_mu, p.r - p.band_margin + 1e-12);
    EXPECT_EQ(nw.infeasible, 0);
    const double old_move = std::max(old.max_mu - old.mu0, old.mu0 - old.min_mu);
    EXPECT_LT(old_move, 1e-3) << "the agnostic filter freezes";
    old_max = std::max(old_max, old_move);
    sum += nw.mu0 - nw.min_mu;
    worst = std::min(worst, nw.mu0 - nw.min_mu);
  }
  std::printf("upper margin, 1 s: mean max -Δμ = %.3f, worst %.3f (agnostic, from σ = 1e-12: max %.1e)\n", sum / 50, worst, old_max);
}

TEST(FlockboxFilter, GoalSeekingFlockDoesNotFreeze) {
  // Six agents, goal-seeking nominal (common random displacement + per-agent jitter, redrawn every
  // 3–8 s). Frozen = |v_nom| > 0.1 while |v'| < 1e-3; "unjustified" = frozen although the nominal
  // motion is compatible with every active margin (the liveness flaw). Justified freezes (the nominal
  // pushes into a margin: Lemma lemma:equil) remain with any safe filter.
  SimOpts nw, old;
  nw.goals = old.goals = true;
  old.directional = false;
  SimStats a_tot, b_tot;
  for (int s = 0; s < 40; ++s) {
    const SimStats a = simulate(7000 + s, 6, 3000, true, false, nw);
    const SimStats b = simulate(7000 + s, 6, 3000, true, false, old);
    expect_safe(a, 7000 + s, "goals, directional");
    expect_safe(b, 7000 + s, "goals, agnostic");
    for (auto [t, x] : {std::pair{&a_tot, &a}, std::pair{&b_tot, &b}}) {
      t->wanting += x->wanting;
      t->frozen += x->frozen;
      t->frozen_unjustified += x->frozen_unjustified;
      t->band_conflicts += x->band_conflicts;
      t->min_mu = std::min(t->min_mu, x->min_mu);
    }
  }
  auto frac = [](long k, long n) { return static_cast<double>(k) / static_cast<double>(std::max(1L, n)); };
  std::printf("goal-seeking, 40 seeds x 60 s x 6 agents (agent-steps wanting to move: directional %ld, agnostic %ld)\n",
              a_tot.wanting, b_tot.wanting);
  std::printf("  frozen fraction:             directional %.4f  agnostic %.4f\n", frac(a_tot.frozen, a_tot.wanting),
              frac(b_tot.frozen, b_tot.wanting));
  std::printf("  unjustified frozen fraction: directional %.4f  agnostic %.4f\n",
              frac(a_tot.frozen_unjustified, a_tot.wanting), frac(b_tot.frozen_unjustified, b_tot.wanting));
  std::printf("  min mu: directional %.4f agnostic %.4f\n", a_tot.min_mu, b_tot.min_mu);
  // Measured (40 seeds): frozen 0.147 vs 0.703, unjustified 0.0005 vs 0.212. Thresholds leave ~2x / 10x room.
  EXPECT_LT(frac(a_tot.frozen, a_tot.wanting), 0.25);
  EXPECT_LT(frac(a_tot.frozen_unjustified, a_tot.wanting), 0.005);
  EXPECT_GT(frac(b_tot.frozen, b_tot.wanting), 3.0 * frac(a_tot.frozen, a_tot.wanting));
  EXPECT_GT(frac(b_tot.frozen_unjustified, b_tot.wanting), 50.0 * frac(a_tot.frozen_unjustified, a_tot.wanting));
}

// ---------------------------------------------------------------------------- obstacle half-planes
// One agent among random disc obstacles, adversarial nominals (random, and "ram the nearest disc"), the exact
// unicycle arc as the step: the surface gap never falls below the margin, and at the margin a tangential
// nominal still moves (the direction-agnostic cap froze it).
struct Disc {
  Vec2 c;
  double R;
};

std::vector<SensedObstacle> sense_discs(const std::vector<Disc>& discs, const Vec2& p, double rho, double range) {
  std::vector<SensedObstacle> out;
  for (std::size_t k = 0; k < discs.size(); ++k) {
    const Vec2 d = p - discs[k].c;
    const double dist = d.norm() - discs[k].R - rho;
    if (dist <= range) out.push_back({static_cast<int>(k), Vec2(discs[k].c + discs[k].R * d / d.norm()), dist});
  }
  std::sort(out.begin(), out.end(), [](const SensedObstacle& a, const SensedObstacle& b) { return a.distance < b.distance; });
  return out;
}

void arc_step(Vec2& p, double& theta, double v1, double w, double dt) {
  const double h = 0.5 * w * dt;
  const double sinc = std::abs(h) < 1e-12 ? 1.0 : std::sin(h) / h;
  p += v1 * dt * sinc * heading(theta + h);
  theta += w * dt;
}

TEST(FlockboxFilter, ObstacleHalfPlanesKeepTheMarginUnderAdversarialNominals) {
  SafetyParams p = test_params();
  p.lipschitz = 2.0;
  const FlockboxFilter filt(p);
  const double rho = 0.1, margin = 0.05, range = 2.0;
  double worst = 1e300;
  long steps_at_margin = 0;
  for (std::uint64_t seed = 1; seed <= 60; ++seed) {
    Rng rng(seed);
    std::vector<Disc> discs;
    for (int k = 0; k < 6; ++k) discs.push_back({Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2)), rng.uniform(0.1, 0.4)});
    Vec2 pos(0, 0);
    for (int tries = 0; tries < 100; ++tries) {  // a start at least 0.1 m beyond the margin
      pos = Vec2(rng.uniform(-2.5, 2.5), rng.uniform(-2.5, 2.5));
      const auto s0 = sense_discs(discs, pos, rho, 1e9);
      if (s0.empty() || s0.front().distance > margin + 0.1) break;
    }
    double theta = rng.uniform(-kPi, kPi), v = 0.0;
    FlockboxFilterState mem;
    double v_nom = 0.0, w_nom = 0.0;
    OwnMeasurement self;
    self.hess = -2.0 * Mat2::Identity();
    for (int step = 0; step < 1500; ++step) {
      const auto sensed = sense_discs(discs, pos, rho, range);
      if (step % 25 == 0) {
        if (rng.uniform(0, 1) < 0.5 && !sensed.empty()) {  // ram: head for the nearest disc at full speed
          const Vec2 to = sensed.front().closest_point - pos;
          w_nom = 3.0 * wrap_angle(std::atan2(to.y(), to.x()) - theta);
          v_nom = 2.0;
        } else {
          v_nom = rng.uniform(-2, 2);
          w_nom = rng.uniform(-3, 3);
        }
      }
      self.grad = -2.0 * pos;
      self.theta = theta;
      self.v = v;
      const FlockboxObstacleInput obs{sensed, pos, margin, range};
      const FilterResult r = filt.filter(LocalView{self, {}}, v_nom, w_nom, mem, &obs);
      ASSERT_FALSE(r.infeasible) << "seed " << seed << " step " << step;
      ASSERT_GE(r.a, p.a_min);
      ASSERT_LE(r.a, p.a_max);
      v += r.a * p.dt;
      arc_step(pos, theta, v, r.omega, p.dt);
      for (const auto& o : sense_discs(discs, pos, rho, 1e9)) {
        worst = std::min(worst, o.distance - margin);
        if (o.distance - margin < 1e-3) ++steps_at_margin;
      }
    }
  }
  std::printf("obstacle half-planes: worst gap - margin %.3g m, agent-steps within 1 mm of the margin %ld\n", worst,
              steps_at_margin);
  EXPECT_GE(worst, -1e-9);
  EXPECT_GT(steps_at_margin, 100);  // the margin was really tested
}

TEST(FlockboxFilter, ObstacleHalfPlanesLetAnAgentSlideAlongTheMargin) {
  SafetyParams p = test_params();
  p.lipschitz = 2.0;
  const FlockboxFilter filt(p);
  const double rho = 0.1, margin = 0.05;
  Rng rng(7);
  for (int t = 0; t < 50; ++t) {
    const Disc d{Vec2(0, 0), rng.uniform(0.2, 0.6)};
    const double ang = rng.uniform(-kPi, kPi);
    Vec2 pos = (d.R + rho + margin + 1e-12) * heading(ang);  // on the margin, at rest
    double theta = ang + (t % 2 ? 0.5 : -0.5) * kPi, v = 0.0;  // facing along the tangent
    FlockboxFilterState mem;
    OwnMeasurement self;
    self.hess = -2.0 * Mat2::Identity();
    const Vec2 start = pos;
    for (int step = 0; step < 50; ++step) {  // 1 s, the nominal straight ahead
      const auto sensed = sense_discs({d}, pos, rho, 2.0);
      self.grad = -2.0 * pos;
      self.theta = theta;
      self.v = v;
      const FlockboxObstacleInput obs{sensed, pos, margin, 2.0};
      const FilterResult r = filt.filter(LocalView{self, {}}, 1.0, 0.0, mem, &obs);
      v += r.a * p.dt;
      arc_step(pos, theta, v, r.omega, p.dt);
      ASSERT_GE((pos - d.c).norm() - d.R - rho - margin, -1e-9);
    }
    EXPECT_GT((pos - start).norm(), 0.3) << "case " << t << ": the agent stayed frozen at the margin";
  }
}

// Bearing rows under a delayed radio (docs/safety.md §"Bearing rows", "The reserve"): agent 0 keeps driving
// into agent 1, which is at rest and then tries to pull away. Messages are `kDelay` steps old. Returns how far
// agent 1 got in the pull-away phase, and the smallest true μ.
struct PullAway {
  double moved = 0.0;
  double min_mu = 1e9;
  long infeasible = 0;
};

PullAway pull_away_run(std::uint64_t seed, double reserve_speed) {
  constexpr int kDelay = 3;
  Rng rng(seed);
  const Field f = random_field(rng);
  SafetyParams p = test_params();
  p.lipschitz = f.lipschitz();
  p.one_sided = true;
  p.bearing_lower = true;
  p.bearing_reserve_speed = reserve_speed;
  const FlockboxFilter filt(p);
  const double ang = rng.uniform(-kPi, kPi);
  const Vec2 b(std::cos(ang), std::sin(ang));
  std::vector<Agent> ag(2);
  ag[0].p = f.c + Vec2(rng.uniform(-1, 1), rng.uniform(-1, 1));
  const double mu_start = 0.5 * (p.d_r + p.r);
  ag[1].p = ag[0].p + mu_start / (f.hess(ag[0].p) * b).norm() * b;
  ag[0].theta = ang;
  // Agent 1 faces within ±60° of "apart", redrawn until its motion separates at ≥ 0.3 L per m/s.
  const Vec2 e = (f.grad(ag[1].p) - f.grad(ag[0].p)).normalized();
  for (;;) {
    const double th = ang + rng.uniform(-kPi / 3, kPi / 3);
    if (e.dot(f.hess(ag[1].p) * heading(th)) >= 0.3 * p.lipschitz) {
      ag[1].theta = th;
      break;
    }
  }
  struct Sent { Vec2 grad; Mat2 hess; double v, theta; };
  std::vector<std::array<Sent, 2>> log;
  PullAway out;
  const int ram_steps = 200, pull_steps = 100;  // 4 s, then 2 s (dt = 0.02)
  Vec2 p1_start = ag[1].p;
  for (int s = 0; s < ram_steps + pull_steps; ++s) {
    log.push_back({Sent{f.grad(ag[0].p), f.hess(ag[0].p), ag[0].v, ag[0].theta},
                   Sent{f.grad(ag[1].p), f.hess(ag[1].p), ag[1].v, ag[1].theta}});
    if (s == ram_steps) p1_start = ag[1].p;
    const auto& old = log[static_cast<std::size_t>(std::max(0, s - kDelay))];
    double a_cmd[2], w_cmd[2];
    for (int i = 0; i < 2; ++i) {
      const int j = 1 - i;
      NeighborMessage nb;
      nb.id = j;
      nb.grad = old[j].grad;
      nb.hess = old[j].hess;
      nb.v = old[j].v;
      nb.theta = old[j].theta;
      nb.rel_pos = ag[j].p - ag[i].p;
      nb.age = std::min(s, kDelay);
      LocalView view;
      view.self.id = i;
      view.self.grad = f.grad(ag[i].p);
      view.self.hess = f.hess(ag[i].p);
      view.self.theta = ag[i].theta;
      view.self.v = ag[i].v;
      view.neighbors = std::span<const NeighborMessage>(&nb, 1);
      const Vec2 to = ag[j].p - ag[i].p;
      const double v_nom = i == 0 ? 2.0 : (s >= ram_steps ? 1.0 : 0.0);
      const double w_nom = i == 0 ? 6.0 * wrap_angle(std::atan2(to.y(), to.x()) - ag[i].theta) : 0.0;
      const FilterResult r = filt.filter(view, v_nom, w_nom, ag[i].mem);
      a_cmd[i] = r.a;
      w_cmd[i] = r.omega;
      out.infeasible += r.infeasible ? 1 : 0;
    }
    advance_pair(ag, a_cmd, w_cmd, p.dt);
    out.min_mu = std::min(out.min_mu, mu_of(f, ag[0], ag[1]));
  }
  out.moved = (ag[1].p - p1_start).norm();
  return out;
}

TEST(FlockboxFilter, BearingRowReserveLetsAPressedAgentPullAway) {
  const SafetyParams p = test_params();
  double worst_with = 1e9, best_without = 0.0;
  for (int s = 0; s < 20; ++s) {
    const PullAway with = pull_away_run(900 + s, 0.3);
    const PullAway without = pull_away_run(900 + s, 0.0);
    for (const PullAway* r : {&with, &without}) {
      EXPECT_GE(r->min_mu, p.d_r + p.band_margin - 1e-9) << "seed " << 900 + s;
      EXPECT_EQ(r->infeasible, 0) << "seed " << 900 + s;
    }
    EXPECT_GE(with.moved, 0.1) << "seed " << 900 + s << ": the reserve lets agent 1 pull away";
    worst_with = std::min(worst_with, with.moved);
    best_without = std::max(best_without, without.moved);
  }
  std::printf("pull-away in 2 s under delay 3: worst %.3f m with a 0.3 m/s reserve, best %.4f m without\n", worst_with,
              best_without);
  EXPECT_LT(best_without, 0.02) << "without the reserve the pressed pair freezes (the trap the reserve removes)";
}

}  // namespace
}  // namespace flockbox
