// Theorem thm:connectivity (P1 forward invariance of d_r < μ_ij < r, P2 connectivity preservation,
// P3 admissible inputs) as properties over seeded random scenarios (property_scenarios.hpp), plus the
// paper's own measured failures and a determinism pin. Every test is named SafetyProperties.*:
// run them with `ctest -R SafetyProperties` (ctest labels come from tests/sim/CMakeLists.txt: "sim").
//
// Every case is built with load_scenario(json, name) and stepped directly; after each step, data()
// describes step k (its state at the start of the step), so every step's graph and μ are checked.
//
//  filter "flockbox": goals, asserted (zero violations):
//   - no protected edge ever breaks. Protected = ADOPTED (docs/safety.md §flockbox): every initial
//     edge, and a later edge from the first step its upper invariant σ_up ≥ 0 holds. The test
//     re-derives adoption from the shared data (μ, v_i, v_j) exactly as the filter does and checks
//     that every edge adopted at step k is still in the graph at step k + 1; also
//     stats().initial_edges_broken == 0. Tentative (never adopted) edges may break by design:
//     those breaks are counted and printed, not asserted. The re-derived rule (initial, or σ_up ≥ 0 of
//     the direction-agnostic rows, then kept while present) is a SUBSET of what the directional filter
//     adopts (it also adopts on a fresh virtual-point anchoring), so a flagged break is always real;
//     some "tentative" breaks printed may be edges the directional filter had adopted.
//   - μ_ij > d_r on every edge every step (the lower band holds for every current neighbour);
//   - zero Box2D agent–agent contacts (the radius rule d_r ≥ 2·radius·A holds by construction);
//   - a*, ω* inside the box (stats().box_violations == 0).
//  filter "paper": the same seeds; counts are MEASUREMENTS of the faithful filter (docs/math.md, last
//   section: its guarantee does not hold as written), pinned so that any change is noticed.
//  filter "off": the same initial states (listed), pinned measurements; and the paper's Fig. 5 and
//   Fig. 7-like setups, where collisions / broken edges must show up.
#include "flockbox_source_dir.hpp"
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include "field/signal_field.hpp"
#include "property_scenarios.hpp"
#include "scenario/bench_scenes.hpp"
#include "scenario/scenario_loader.hpp"
#include "sim/run.hpp"
#include "sim/simulation.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {

using test::PropertyLaw;

constexpr int kSeedsPerLaw = 50;
// 8 s of simulated time per case at dt = 0.01 s. Measured: the whole executable (9 tests, 500 runs of
// 800 steps + 20 runs of 2000 + 2 default runs) takes 28 s wall / 27 s user (51 s wall under heavier load)
// on the shared 2-core machine.
constexpr long kSteps = 800;

struct Outcome {
  long steps = 0;
  long edges_broken = 0;          // any edge (stats)
  long initial_edges_broken = 0;  // stats
  long adopted_broken = 0;        // edges adopted at step k missing at k + 1 (flockbox oracle)
  long tentative_broken = 0;      // never-adopted edges that broke
  long steps_mu_below = 0;        // steps with some edge μ ≤ d_r (own count)
  long stats_mu_below = 0;        // stats().steps_mu_below_dr
  double min_mu_margin = 1e300;   // min over steps/edges of μ − d_r
  long contacts = 0;              // Box2D agent–agent begins
  long box_violations = 0;
  long infeasible = 0, band_edge = 0, adopted_lost = 0;
  double max_gamma = 0.0;
  bool disconnected = false;
  std::string first_violation;    // first step with μ ≤ d_r: step, pair, μ now and one step before, speeds
  long held = 0;                  // agent-steps whose command the world held at Box2D's cap (|v| dt > 2 m or |ω| dt > π/2)
  std::string held_first;         // the first of them
};

// c(v) = v²/(2b) + |v| dt, the flockbox filter's commitment (same expression and order).
double commitment(double v, double b, double dt) {
  const double s = std::abs(v);
  return s * s / (2.0 * b) + s * dt;
}

Outcome simulate(const Scenario& s) {
  Simulation sim(s);
  Outcome o;
  const double L = sim.field().curvature_upper();
  const double b = std::min(-s.safety.a_min, s.safety.a_max);
  const double delta = 1e-3 * (s.r - s.safety.d_r);  // the default band margin δ
  std::set<Edge> adopted, tentative;
  std::vector<EdgeData> prev_directed;
  std::vector<AgentData> prev_agents;
  while (!sim.done()) {
    // Only the unfiltered laws reach Box2D's per-step caps: their ω is unbounded (e.g. the
    // orientation-free law's ω = −o⊥ṗ/d_o). The world holds such a command at the cap and the run
    // goes on (before, World::step threw and the run ended there); counted below, never hidden.
    sim.step();
    const SimData& d = sim.data();
    const std::set<Edge> now(d.edges.begin(), d.edges.end());
    for (const Edge& e : adopted)
      if (!now.count(e)) ++o.adopted_broken;
    for (const Edge& e : tentative)
      if (!now.count(e)) ++o.tentative_broken;
    bool below = false;
    for (const EdgeData& e : d.directed) {
      o.min_mu_margin = std::min(o.min_mu_margin, e.mu - s.safety.d_r);
      if (e.mu <= s.safety.d_r && !below && o.first_violation.empty()) {
        char buf[400];
        double mu_prev = -1;
        for (const EdgeData& q : prev_directed)
          if (q.i == e.i && q.j == e.j) mu_prev = q.mu;
        const AgentData* pi = prev_agents.empty() ? nullptr : &prev_agents[e.i];
        const AgentData* pj = prev_agents.empty() ? nullptr : &prev_agents[e.j];
        std::snprintf(buf, sizeof buf,
                      "step %ld pair (%d,%d): mu %.6g (d_r %.6g); previous step mu %.6g (-1: not an edge), v_i %.4g -> "
                      "%.4g, v_j %.4g -> %.4g, a_cmd_i %.4g, a_cmd_j %.4g, |dp_i| %.4g, |dp_j| %.4g",
                      d.step, e.i, e.j, e.mu, s.safety.d_r, mu_prev, pi ? pi->v : 0.0, d.agents[e.i].v, pj ? pj->v : 0.0,
                      d.agents[e.j].v, pi ? pi->a_cmd : 0.0, pj ? pj->a_cmd : 0.0,
                      pi ? (d.agents[e.i].p - pi->p).norm() : 0.0, pj ? (d.agents[e.j].p - pj->p).norm() : 0.0);
        o.first_violation = buf;
      }
      if (e.mu <= s.safety.d_r) below = true;
    }
    prev_directed = d.directed;
    prev_agents = d.agents;
    if (below) ++o.steps_mu_below;
    if (!d.connected) o.disconnected = true;
    // Adoption at step k, re-derived from the shared data exactly as FlockboxFilter does.
    std::set<Edge> next_adopted, next_tentative;
    for (const EdgeData& e : d.directed) {
      if (e.i > e.j) continue;
      const Edge ed{e.i, e.j};
      const double csum = commitment(d.agents[e.i].v, b, s.dt) + commitment(d.agents[e.j].v, b, s.dt);
      const double sigma_up = (s.r - delta - e.mu) - L * csum;
      // protect_initial_only (the default): the filter keeps the step-0 edges only, new edges stay tentative.
      if (d.step == 0 || adopted.count(ed) || (!s.safety.flockbox.protect_initial_only && sigma_up >= 0.0))
        next_adopted.insert(ed);
      else
        next_tentative.insert(ed);
    }
    adopted = std::move(next_adopted);
    tentative = std::move(next_tentative);
  }
  const RunStats& st = sim.stats();
  o.steps = st.steps;
  o.edges_broken = st.edges_broken;
  o.initial_edges_broken = st.initial_edges_broken;
  o.stats_mu_below = st.steps_mu_below_dr;
  o.contacts = sim.world().contacts().agent_agent_begins;
  o.box_violations = st.box_violations;
  o.infeasible = st.infeasible;
  o.band_edge = st.band_edge;
  o.max_gamma = st.max_gamma;
  const StepCapStats cap = sim.world().step_cap();
  o.held = cap.held_commands;
  if (o.held > 0)
    o.held_first = "agent " + std::to_string(cap.first_agent) + " at t = " + std::to_string(cap.first_time) +
                   " s asked for " + std::to_string(cap.first_move) + " m, " + std::to_string(cap.first_turn) + " rad";
  return o;
}

Scenario load_case(PropertyLaw law, std::uint64_t seed, const std::string& filter) {
  const test::PropertyCase c = test::property_case(law, seed, filter, kSteps);
  return load_scenario(c.doc, c.doc["name"].get<std::string>());
}

// Filter off on the SAME initial states as the filtered runs: the generator's acceptance rule
// depends on whether a filter is on, so the states are taken from the "paper" load and listed.
Scenario load_case_off(PropertyLaw law, std::uint64_t seed) {
  const Scenario filtered = load_case(law, seed, "paper");
  test::PropertyCase c = test::property_case(law, seed, "off", kSteps);
  nlohmann::json init = nlohmann::json::array();
  for (const auto& a : filtered.initial) init.push_back({a.p.x(), a.p.y(), a.theta, a.v});
  c.doc["agents"].erase("random");
  c.doc["agents"]["initial"] = init;
  return load_scenario(c.doc, c.doc["name"].get<std::string>());
}

struct Tally {
  int runs = 0, broken = 0, initial_broken = 0, below = 0, contacts = 0, disconnected = 0;
  int tentative_runs = 0, held = 0;
  long tentative_breaks = 0;
  double max_gamma = 0.0;
  void add(const Outcome& o) {
    ++runs;
    broken += o.edges_broken > 0;
    initial_broken += o.initial_edges_broken > 0;
    below += o.steps_mu_below > 0;
    contacts += o.contacts > 0;
    disconnected += o.disconnected;
    tentative_runs += o.tentative_broken > 0;
    held += o.held > 0;
    tentative_breaks += o.tentative_broken;
    max_gamma = std::max(max_gamma, o.max_gamma);
  }
  void print(const char* filter, const char* law) const {
    std::printf("| %s | %s | %d | %d/%d (%.0f%%) | %d/%d (%.0f%%) | %d/%d (%.0f%%) | %d/%d (%.0f%%) | %.4g | %d |\n",
                filter, law, runs, broken, runs, 100.0 * broken / runs, initial_broken, runs,
                100.0 * initial_broken / runs, below, runs, 100.0 * below / runs, contacts, runs,
                100.0 * contacts / runs, max_gamma, held);
  }
};

void print_header() {
  std::printf("| filter | law | runs | runs with a broken edge | runs with a broken initial edge | runs with mu <= d_r | "
              "runs with contacts | max gamma* | runs held at Box2D's cap |\n|---|---|---|---|---|---|---|---|---|\n");
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// ---------------------------------------------------------------- filter "flockbox": zero violations

void check_flockbox(PropertyLaw law) {
  const auto t0 = std::chrono::steady_clock::now();
  Tally t;
  long infeasible = 0, band_edge = 0;
  long by_mode_band_edge[2] = {0, 0}, by_mode_infeasible[2] = {0, 0}, by_mode_runs_with_band_edge[2] = {0, 0};
  double min_margin = 1e300;
  for (int seed = 1; seed <= kSeedsPerLaw; ++seed) {
    const Scenario s = load_case(law, seed, "flockbox");
    ASSERT_TRUE(scenario_warnings(s).empty()) << "seed " << seed << ": radius rule must hold by construction";
    const Outcome o = simulate(s);
    const std::string who = std::string(test::law_name(law)) + " seed " + std::to_string(seed) + " (n = " +
                            std::to_string(s.n) + (s.world.mode == ActuationMode::kForce ? ", force" : ", velocity") + ")";
    EXPECT_EQ(o.held, 0) << who << ": " << o.held_first;
    EXPECT_EQ(o.steps, kSteps) << who;
    EXPECT_EQ(o.initial_edges_broken, 0) << who << ": an initial edge broke (P2)";
    EXPECT_EQ(o.adopted_broken, 0) << who << ": an adopted (protected) edge broke (P2)";
    EXPECT_EQ(o.steps_mu_below, 0) << who << ": mu_ij <= d_r on some edge (P1); min mu - d_r = " << o.min_mu_margin << "; first: " << o.first_violation;
    EXPECT_EQ(o.stats_mu_below, 0) << who;
    EXPECT_EQ(o.contacts, 0) << who << ": Box2D agent-agent contact with the radius rule holding";
    EXPECT_EQ(o.box_violations, 0) << who << ": command outside U_adm (P3)";
    if (o.tentative_broken > 0)
      std::printf("  [flockbox %s] seed %d: %ld tentative (never adopted) edge breaks\n", test::law_name(law), seed,
                  o.tentative_broken);
    infeasible += o.infeasible;
    band_edge += o.band_edge;
    const int k = s.world.mode == ActuationMode::kForce ? 1 : 0;
    by_mode_band_edge[k] += o.band_edge;
    by_mode_infeasible[k] += o.infeasible;
    by_mode_runs_with_band_edge[k] += o.band_edge > 0;
    min_margin = std::min(min_margin, o.min_mu_margin);
    t.add(o);
  }
  std::printf("flockbox %s: %d runs x %ld steps in %.1f s; tentative-edge breaks: %ld in %d runs; infeasible calls %ld, "
              "band_edge rows %ld; min(mu - d_r) = %.4g\n",
              test::law_name(law), t.runs, kSteps, seconds_since(t0), t.tentative_breaks, t.tentative_runs, infeasible,
              band_edge, min_margin);
  // Diagnostics of the filter's own accounting (not asserted): band_edge counts rows whose
  // certificate the filter found already broken (sigma < -1e-12), infeasible counts brake fallbacks.
  std::printf("  by actuation: velocity band_edge %ld (in %ld runs), infeasible %ld; force band_edge %ld (in %ld runs), "
              "infeasible %ld\n",
              by_mode_band_edge[0], by_mode_runs_with_band_edge[0], by_mode_infeasible[0], by_mode_band_edge[1],
              by_mode_runs_with_band_edge[1], by_mode_infeasible[1]);
  print_header();
  t.print("flockbox", test::law_name(law));
}

TEST(SafetyProperties, FlockboxFilterKeepsTheBandOrientationFree) { check_flockbox(PropertyLaw::kOrientationFree); }
TEST(SafetyProperties, FlockboxFilterKeepsTheBandOrientationBased) { check_flockbox(PropertyLaw::kOrientationBased); }

// ---------------------------------------------------------------- filter "paper": pinned measurements

struct Pinned {
  int broken, initial_broken, below, contacts;
  double max_gamma;
  int held = 0;  ///< runs with a command held at Box2D's per-step cap
};

// A filter whose guarantee is not asserted here: its counts on the same seeds are measured and pinned.
void check_measured(const char* filter, PropertyLaw law, const Pinned& expect) {
  const auto t0 = std::chrono::steady_clock::now();
  Tally t;
  for (int seed = 1; seed <= kSeedsPerLaw; ++seed) {
    const Outcome o = simulate(load_case(law, seed, filter));
    EXPECT_EQ(o.box_violations, 0) << filter << " seed " << seed << ": the QP keeps the box (P3)";
    EXPECT_EQ(o.held, 0) << filter << " seed " << seed << ": " << o.held_first;
    t.add(o);
  }
  std::printf("%s %s: %d runs in %.1f s: broken %d, initial broken %d, mu <= d_r %d, contacts %d, max gamma* %.17g\n",
              filter, test::law_name(law), t.runs, seconds_since(t0), t.broken, t.initial_broken, t.below, t.contacts,
              t.max_gamma);
  print_header();
  t.print(filter, test::law_name(law));
  // MEASUREMENTS, not goals: these filters do not keep the band as the paper claims (docs/math.md, last
  // section; docs/safety.md for the baselines). Re-measure and explain if these move.
  EXPECT_EQ(t.broken, expect.broken);
  EXPECT_EQ(t.initial_broken, expect.initial_broken);
  EXPECT_EQ(t.below, expect.below);
  EXPECT_EQ(t.contacts, expect.contacts);
  EXPECT_NEAR(t.max_gamma, expect.max_gamma, 1e-6 * std::max(1.0, expect.max_gamma));
}

void check_paper(PropertyLaw law, const Pinned& expect) { check_measured("paper", law, expect); }

TEST(SafetyProperties, PaperFilterMeasuredOrientationFree) {
  // Measured 2026-12-13 (Release, gcc, x86-64): 48/50 runs broke an edge (all of them an initial
  // edge), 50/50 reached mu <= d_r; re-measured 2026-12-15 with v an exact state in velocity mode
  // (no read-back decay): 36/50 had Box2D contacts (was 34), max gamma* = 4.10e6 (gamma* ~ 1/h).
  check_paper(PropertyLaw::kOrientationFree, Pinned{48, 48, 50, 36, 4098128.5723440694});
}
TEST(SafetyProperties, PaperFilterMeasuredOrientationBased) {
  // Measured: 50/50 broke an (initial) edge, 49/50 reached mu <= d_r, 45/50 had contacts; max gamma*
  // 6.51e5 since v is an exact state (was 1.38e6).
  check_paper(PropertyLaw::kOrientationBased, Pinned{50, 50, 49, 45, 650990.44708333339});
}

// ---------------------------------------------------------------- baselines: pinned measurements

// filter "si_barrier" (docs/safety.md §si_barrier): continuous-time barrier certificates at the
// look-ahead points; its guarantee is for the continuous-time single integrator, not for the sampled
// unicycle with a bounded box. Max gamma* is 0 (hard rows).
TEST(SafetyProperties, SiBarrierMeasuredOrientationFree) {
  // Measured 2026-12-15 (Release, gcc, x86-64): never mu <= d_r and no contacts, but 8/50 runs broke an
  // edge at the upper band (2/50 an initial edge).
  check_measured("si_barrier", PropertyLaw::kOrientationFree, Pinned{8, 2, 0, 0, 0.0});
}
TEST(SafetyProperties, SiBarrierMeasuredOrientationBased) {
  // Measured: 3/50 broke an edge (1/50 an initial edge), never mu <= d_r, no contacts.
  check_measured("si_barrier", PropertyLaw::kOrientationBased, Pinned{3, 1, 0, 0, 0.0});
}
// filter "dcbf" (docs/safety.md §dcbf): discrete-time rows with slack over the k = 8 nearest; gamma*
// is the largest slack used (row units).
TEST(SafetyProperties, DcbfMeasuredOrientationFree) {
  // Measured: 48/50 broke an initial edge, 46/50 reached mu <= d_r, 30/50 had contacts: the one-step
  // condition cannot stop a relative-degree-2 approach within the box, so the slack absorbs it.
  check_measured("dcbf", PropertyLaw::kOrientationFree, Pinned{48, 48, 46, 30, 0.45876847362489864});
}
TEST(SafetyProperties, DcbfMeasuredOrientationBased) {
  // Measured: 50/50 broke an initial edge and reached mu <= d_r, 45/50 had contacts.
  check_measured("dcbf", PropertyLaw::kOrientationBased, Pinned{50, 50, 50, 45, 0.54745832358915469});
}

// ---------------------------------------------------------------- filter "off": same initial states

void check_off(PropertyLaw law, const Pinned& expect) {
  const auto t0 = std::chrono::steady_clock::now();
  Tally t;
  for (int seed = 1; seed <= kSeedsPerLaw; ++seed) {
    const Outcome o = simulate(load_case_off(law, seed));
    if (o.held) std::printf("  seed %d: %ld commands held at Box2D's cap, the first: %s\n", seed, o.held, o.held_first.c_str());
    t.add(o);
  }
  std::printf("off %s: %d runs in %.1f s\n", test::law_name(law), t.runs, seconds_since(t0));
  print_header();
  t.print("off", test::law_name(law));
  // Measurements of the unfiltered paper laws on the same states (max gamma* is 0: no QP).
  EXPECT_EQ(t.broken, expect.broken);
  EXPECT_EQ(t.initial_broken, expect.initial_broken);
  EXPECT_EQ(t.below, expect.below);
  EXPECT_EQ(t.contacts, expect.contacts);
  EXPECT_EQ(t.held, expect.held);
}

TEST(SafetyProperties, NoFilterMeasuredOrientationFree) {
  // Measured: 49/50 broke an edge, 48/50 mu <= d_r, 43/50 contacts; 15 runs had commands held at Box2D's
  // per-step cap (the unbounded orientation-free v and omega exceed 2 m and pi/2 per step; with the
  // implicit speeds solved exactly instead of by 100 capped Jacobi sweeps, 13 more runs get there: the law
  // is that violent). Those 15 runs ended at the first such step before the world held the command
  // (then 47/50 mu <= d_r and 40/50 contacts); now they run their 20 s.
  check_off(PropertyLaw::kOrientationFree, Pinned{49, 49, 48, 43, 0, 15});
}
TEST(SafetyProperties, NoFilterMeasuredOrientationBased) {
  // Measured: every run broke an edge, reached mu <= d_r and collided; 1 run had commands held at the cap.
  check_off(PropertyLaw::kOrientationBased, Pinned{50, 50, 50, 50, 0, 1});
}

// ---------------------------------------------------------------- the paper's Fig. 5 / Fig. 7 setups, filter off

// J = −‖p‖² (H = I), 5 agents, random connected starts, no filter.
nlohmann::json fig_setup(bool fig7, std::uint64_t seed) {
  nlohmann::json d;
  d["name"] = std::string(fig7 ? "fig7_like_" : "fig5_like_") + std::to_string(seed);
  d["seed"] = seed;
  d["dt"] = 0.01;
  d["steps"] = 2000;
  d["field"] = {{"type", "quadratic"}, {"eigenvalues", {1.0, 1.0}}, {"center", {0, 0}}};
  d["agents"] = {{"count", 5}, {"leader", 0}, {"radius", 0.1},
                 {"random", {{"region", fig7 ? nlohmann::json{3, 3, 6, 6} : nlohmann::json{2, 2, 8, 8}}, {"min_gap", 0.1}}}};
  d["leader"] = {{"k_v", 0.3}, {"k_omega", 1.0}};
  if (fig7) {
    d["followers"] = {{"law", "orientation_free"}, {"d_star", 2.0}, {"K_f", 5.0}, {"d_o", 0.1}};
    d["graph"] = {{"type", "dynamic"}, {"r", 4.0}};
  } else {
    d["followers"] = {{"law", "orientation_based"}, {"d_star", 1.0}, {"k_fv", 0.1}, {"k_fomega", 0.2}};
    d["graph"] = {{"type", "dynamic"}, {"r", 10.0}};
  }
  d["safety"] = {{"filter", "off"}, {"d_r", 0.5}};
  d["actuation"] = {{"mode", "velocity"}};
  return d;
}

void check_fig(bool fig7, int expect_contact_runs, int expect_broken_runs, int expect_held_runs) {
  constexpr int kSeeds = 10;
  int contact_runs = 0, broken_runs = 0, below_runs = 0, held_runs = 0;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    const nlohmann::json doc = fig_setup(fig7, seed);
    const Outcome o = simulate(load_scenario(doc, doc["name"].get<std::string>()));
    contact_runs += o.contacts > 0;
    broken_runs += o.edges_broken > 0;
    below_runs += o.steps_mu_below > 0;
    held_runs += o.held > 0;
    if (o.held) std::printf("  seed %d: %ld commands held at Box2D's cap, the first: %s\n", seed, o.held, o.held_first.c_str());
  }
  std::printf("%s, filter off, %d seeds x 20 s: runs with contacts %d, with broken edges %d, with mu <= d_r %d, held at Box2D's cap %d\n",
              fig7 ? "Fig. 7-like (orientation-free, r = 4, d* = 2)" : "Fig. 5-like (orientation-based, r = 10, d* = 1)",
              kSeeds, contact_runs, broken_runs, below_runs, held_runs);
  // The property: without a filter, the paper's own setups do collide / break edges.
  EXPECT_GE(contact_runs + broken_runs, 1);
  // Measurements, pinned.
  EXPECT_EQ(contact_runs, expect_contact_runs);
  EXPECT_EQ(broken_runs, expect_broken_runs);
  EXPECT_EQ(held_runs, expect_held_runs);
}

// Measured: Fig. 5-like 10/10 seeds collide, 1/10 breaks an edge, none reaches Box2D's cap; Fig. 7-like
// 3/10 collide, 5/10 break edges, 2/10 have commands held at the cap (seeds 3 and 10: they ended at that
// step before, when 2/10 collided).
TEST(SafetyProperties, NoFilterFig5SetupCollides) { check_fig(false, 10, 1, 0); }
TEST(SafetyProperties, NoFilterFig7SetupCollidesOrBreaksEdges) { check_fig(true, 3, 5, 2); }

// ---------------------------------------------------------------- determinism

std::filesystem::path source_dir() {
  if (const char* env = std::getenv("FLOCKBOX_SOURCE_DIR"); env && *env) return env;
  return FLOCKBOX_SOURCE_DIR;
}

TEST(SafetyProperties, DeterminismDefaultScenarioTraceHashIsPinned) {
  const nlohmann::json doc = read_scenario_json((source_dir() / "assets/scenarios/default.json").string());
  const auto base = std::filesystem::temp_directory_path() /
                    ("flockbox_determinism_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::filesystem::create_directories(base);
  RunOptions a, b;
  a.out_dir = base / "a";
  b.out_dir = base / "b";
  a.source_label = b.source_label = "default.json";
  const nlohmann::json sa = to_json(run_scenario(doc, a));
  const nlohmann::json sb = to_json(run_scenario(doc, b));
  const std::string ha = sa.at("trace_hash").get<std::string>(), hb = sb.at("trace_hash").get<std::string>();
  std::printf("default.json trace_hash: run 1 %s, run 2 %s\n", ha.c_str(), hb.c_str());
  std::filesystem::remove_all(base);
  EXPECT_FALSE(ha.empty());
  EXPECT_EQ(ha, hb);
  // Pinned on this machine's Release build (Box2D determinism style): a change in the physics, the
  // laws, the filter or the trace format moves it; re-pin deliberately, with the reason.
  // The default scenario runs the flockbox filter, which is under revision: expect to re-pin then.
  // Re-pinned for the flockbox liveness additions (safety.liveness, docs/safety.md), all on by default;
  // with every one of them off the main branch's pin a9acda57f72f723c is reproduced.
  EXPECT_EQ(ha, "cea615cc456412d2");  // flockbox liveness additions on (flock_spacing, leader_newton, protect_initial_only, ...)
}

// The per-agent stages on threads (Simulation::set_threads) give the same trace bit for bit: every
// filter mode on the default scenario (flockbox with liveness, paper, off; 8 agents: one thread) and a
// 2100-agent bench scene, enough agents for every stage to split over the threads (parallel_for grains:
// sensing 1024 agents), 1 thread against 2 and 3.
TEST(SafetyProperties, DeterminismTraceHashDoesNotDependOnThreads) {
  const nlohmann::json def = read_scenario_json((source_dir() / "assets/scenarios/default.json").string());
  nlohmann::json bench = bench_scene(2100, "flockbox", 40);
  const auto base = std::filesystem::temp_directory_path() /
                    ("flockbox_threads_" + std::to_string(std::chrono::steady_clock::now().time_since_epoch().count()));
  auto hash = [&](const nlohmann::json& doc, const std::string& filter, int threads, long steps) {
    RunOptions o;
    o.out_dir = base / (filter + std::to_string(threads));
    o.source_label = "threads.json";
    o.threads = threads;
    o.steps = steps;
    o.overrides = {"safety.filter=" + filter};
    return run_scenario(doc, o).trace_hash.value_or("");
  };
  for (const char* filter : {"flockbox", "paper", "off"}) {
    const std::string one = hash(def, filter, 1, 600), two = hash(def, filter, 2, 600);
    EXPECT_FALSE(one.empty());
    EXPECT_EQ(one, two) << filter;
  }
  for (const char* filter : {"flockbox", "paper", "off"}) {
    const std::string one = hash(bench, filter, 1, 40);
    EXPECT_EQ(one, hash(bench, filter, 2, 40)) << filter;
    EXPECT_EQ(one, hash(bench, filter, 3, 40)) << filter;
  }
  std::filesystem::remove_all(base);
}

}  // namespace
}  // namespace flockbox
