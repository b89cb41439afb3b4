// filter: "flockbox" — discrete-time band invariance by randomized simulation (semi-implicit Euler,
// double precision), plus the algebra the proof rests on (docs/safety.md §flockbox).
#include "safety/flockbox_filter.hpp"

#include <gtest/gtest.h>

#include <algorithm>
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

struct Field {
  Mat2 H;
  Vec2 c;
  Vec2 grad(const Vec2& p) const { return -2.0 * H * (p - c); }
  Mat2 hess() const { return -2.0 * H; }
  double lipschitz() const { return 2.0 * H.eigenvalues().real().maxCoeff(); }
};

Field random_field(Rng& rng) {
  const double phi = rng.uniform(0.0, kPi);
  Mat2 R;
  R << std::cos(phi), -std::sin(phi), std::sin(phi), std::cos(phi);
  const Vec2 lam(rng.uniform(0.3, 1.5), rng.uniform(0.3, 1.5));
  return {R * lam.asDiagonal() * R.transpose(), Vec2(rng.uniform(-2, 2), rng.uniform(-2, 2))};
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
    nb.hess = f.hess();
    nb.v = ag[j].v;
    nb.theta = ag[j].theta;
    nb.rel_pos = ag[j].p - ag[i].p;
    buf.push_back(nb);
  }
  LocalView v;
  v.self.id = static_cast<int>(i);
  v.self.grad = f.grad(ag[i].p);
  v.self.hess = f.hess();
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
        ag[k].p = anchor.p + mu / (2.0 * f.H * u).norm() * u;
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
  double min_mu = std::numeric_limits<double>::infinity();
  double max_adopted_mu = 0.0;
};

SimStats simulate(std::uint64_t seed, int n, int steps, bool use_filter, bool isolated = false) {
  Rng rng(seed);
  const Field f = random_field(rng);
  SafetyParams p = test_params();
  p.lipschitz = f.lipschitz();
  const FlockboxFilter filt(p);
  std::vector<Agent> ag = initial(f, n, p, rng, isolated);
  std::vector<std::vector<bool>> initial_edge(n, std::vector<bool>(n, false));
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) initial_edge[i][j] = i != j && mu_of(f, ag[i], ag[j]) < p.r;
  SimStats st;
  std::vector<NeighborMessage> buf;
  std::vector<double> a_cmd(n), w_cmd(n);
  const double tol = 1e-12;
  for (int s = 0; s < steps; ++s) {
    for (int i = 0; i < n; ++i) {
      double v_nom = 0, w_nom = 0;
      nominal(ag, i, rng, v_nom, w_nom);
      if (use_filter) {
        const LocalView view = view_of(f, ag, i, p.r, buf);
        const FilterResult res = filt.filter(view, v_nom, w_nom, ag[i].mem);
        a_cmd[i] = res.a;
        w_cmd[i] = res.omega;
        st.infeasible += res.infeasible ? 1 : 0;
        st.band_conflicts += res.band_conflict ? 1 : 0;
        st.tentative += res.tentative;
        st.nan += res.nan_input ? 1 : 0;
      } else {
        a_cmd[i] = std::clamp(p.k_a * (v_nom - ag[i].v), p.a_min, p.a_max);
        w_cmd[i] = std::clamp(w_nom, p.omega_min, p.omega_max);
      }
      if (!(a_cmd[i] >= p.a_min && a_cmd[i] <= p.a_max && w_cmd[i] >= p.omega_min && w_cmd[i] <= p.omega_max)) {
        ++st.box_violations;
      }
    }
    // Semi-implicit Euler (Box2D order): velocity, heading, then position with the new velocity.
    for (int i = 0; i < n; ++i) {
      ag[i].v += a_cmd[i] * p.dt;
      ag[i].theta = wrap_angle(ag[i].theta + w_cmd[i] * p.dt);
      ag[i].p += ag[i].v * p.dt * heading(ag[i].theta);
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
  const FlockboxFilter f(test_params());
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

}  // namespace
}  // namespace flockbox
