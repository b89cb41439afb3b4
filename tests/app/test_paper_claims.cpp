// The claims of the paper's Section sec:simulation (Figs. 3–8) as measured by flockbox on the scenario
// files of assets/scenarios/paper/ (docs/paper-reproduction.md). Each test asserts the MEASURED truth:
// where the paper's claim fails (the faithful CBF filter, docs/math.md last section), the test asserts the
// failure and says why. Runs in process (paper::simulate), sampling like the run folder's trace
// (record_every), so the numbers equal those of `flockbox reproduce`'s REPORT.md.
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "app/paper_figures.hpp"

namespace flockbox {
namespace {

struct PaperRun {
  paper::Trace trace;
  paper::Metrics m;
};

const PaperRun& run(const std::string& stem, bool flockbox_filter = false, const std::vector<std::string>& extra = {}) {
  static std::map<std::string, PaperRun> cache;
  std::string key = stem + (flockbox_filter ? "+flockbox" : "");
  for (const auto& e : extra) key += "+" + e;
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const nlohmann::json doc =
      paper::read_paper_scenario(std::filesystem::path("assets/scenarios/paper") / (stem + ".json"));
  std::vector<std::string> ov;
  if (flockbox_filter) ov = {"safety.filter=flockbox"};
  ov.insert(ov.end(), extra.begin(), extra.end());
  PaperRun r;
  r.trace = paper::simulate(doc, ov, static_cast<int>(doc.value("record_every", 1)), stem + ".json");
  r.m = paper::measure(r.trace);
  return cache.emplace(key, std::move(r)).first->second;
}

constexpr double kBoxTol = 1e-9;

// ---------------------------------------------------------------------------------------------
// Fig. 3: orientation-free flocking, complete graph, K_f = 5, d* = 2, d_o = 0.1.
TEST(PaperFig3, FlockingErrorDecaysAtRateKf) {
  const PaperRun& r = run("fig3_orientation_free");
  const double K_f = r.trace.scenario.K_f;
  ASSERT_EQ(r.m.eio_rate.size(), 4u);
  // ė_io = −K_f e_io exactly in continuous time; explicit Euler with dt = 0.01 gives
  // −ln(1 − K_f dt)/dt = 5.13, so the fitted log-slope must be within 10 % of K_f.
  for (double rate : r.m.eio_rate) EXPECT_NEAR(rate, K_f, 0.1 * K_f);
  EXPECT_LT(r.m.final_max_abs_eio, 1e-4);
  EXPECT_EQ(r.m.contacts, 0);  // the initial state was chosen contact-free (docs/paper-reproduction.md)
}

TEST(PaperFig3, OffsetMeasurementErrorPersists) {
  const PaperRun& r = run("fig3_orientation_free");
  // Σ_i |μ_i − μ_io| never vanishes: the law regulates the offset point P_io, not the centre.
  EXPECT_GT(r.m.min_sum_offset_error, 1e-2);
  EXPECT_GT(r.m.max_sum_offset_error, r.m.min_sum_offset_error);
}

// ---------------------------------------------------------------------------------------------
// Fig. 4: orientation-based flocking, complete graph, k_fv = 1, k_fω = 20, d* = 2.
TEST(PaperFig4, ErrorVanishesAndHeadingsAlignWithGradientDifference) {
  const PaperRun& r = run("fig4_orientation_based");
  EXPECT_GT(r.m.initial_max_flock_err, 1.0);
  EXPECT_LT(r.m.final_max_etilde, 1e-3);
  // ẽ_i = μ̃_i − d* o_i = 0 ⇒ o_i ∥ μ̃_i (the green and red arrows of Fig. 4(a)).
  EXPECT_LT(r.m.final_max_heading_misalignment, 1.0 * std::numbers::pi / 180);
  EXPECT_EQ(r.m.contacts, 0);
}

// ---------------------------------------------------------------------------------------------
// Fig. 5: no safety filter, dynamic graph r = 10, d* = 1.
TEST(PaperFig5, AgentsGetTooCloseAndFlockingStillConverges) {
  const PaperRun& r = run("fig5_collision_no_safety");
  const double d_r = r.trace.scenario.safety.d_r;
  EXPECT_TRUE(r.m.initially_complete);
  EXPECT_LT(r.m.min_mu, d_r);
  EXPECT_GT(r.m.contacts, 0);  // the near-collision is a real Box2D contact (μ = 0.4 ⇔ d = 2ρ)
  EXPECT_LT(r.m.final_max_etilde, 0.02 * r.m.initial_max_flock_err);
  EXPECT_GE(r.m.time_to_source, 0.0);
}

// ---------------------------------------------------------------------------------------------
// Fig. 6: as Fig. 5 with the CBF-QPs, d_r = 0.5, r = 10, γ_ref = 1.
TEST(PaperFig6, FaithfulPaperFilterLeavesTheBand) {
  const PaperRun& r = run("fig6_collision_free_cbf");
  const auto& s = r.trace.scenario;
  ASSERT_EQ(s.safety.filter, "paper");
  // The paper claims d_r < μ_ij < r and h_ij > 0 at all times. Measured: it fails. docs/math.md (last
  // section): Lg_i h_ij and α(h_ij) vanish with D_ij at μ → d_r while Lf_i h_ij does not; the free γ_ij
  // (~1/h) absorbs a fixed share of the deficit, so h reaches 0 in finite time.
  EXPECT_LT(r.m.min_mu, s.safety.d_r);
  EXPECT_GT(r.m.steps_mu_le_dr, 0);
  EXPECT_LT(r.m.min_h, 0.0);
  EXPECT_GT(r.m.contacts, 0);  // and the bodies touch (radius rule holds: the band, not the rule, is broken)
  // γ* ≥ 0 holds (a QP constraint) but γ* is unbounded: the comparison-lemma step needs a bound.
  EXPECT_GE(r.m.min_gamma, 0.0);
  EXPECT_GT(r.m.max_gamma, 100.0);
  // Once rows with h ≤ 0 appear the QP becomes infeasible and the agent brakes (docs/safety.md).
  EXPECT_GT(r.trace.summary.value().safety.degenerate.infeasible, 0);
  // a*, ω* inside the box: holds.
  EXPECT_LE(r.m.max_a_violation, kBoxTol);
  EXPECT_LE(r.m.max_omega_violation, kBoxTol);
  // Lemma lemma:equil: followers come to rest with some ‖ẽ_i‖ ≠ 0.
  EXPECT_GT(r.m.final_max_etilde, 0.05);
  EXPECT_LT(r.m.final_max_abs_v, 1e-2);
}

TEST(PaperFig6, FlockboxFilterKeepsTheBandOnTheSameInitialState) {
  const PaperRun& r = run("fig6_collision_free_cbf", true);
  const auto& s = r.trace.scenario;
  ASSERT_EQ(s.safety.filter, "flockbox");
  EXPECT_GT(r.m.min_mu, s.safety.d_r);
  EXPECT_LT(r.m.max_mu, s.r);
  EXPECT_EQ(r.m.steps_mu_le_dr, 0);
  EXPECT_GT(r.m.min_h, 0.0);
  EXPECT_EQ(r.m.initial_edges_broken, 0);
  EXPECT_EQ(r.m.contacts, 0);
  EXPECT_GT(r.m.min_surface_gap, 0.0);
  EXPECT_EQ(r.trace.summary.value().safety.degenerate.infeasible, 0);
  EXPECT_LE(r.m.max_a_violation, kBoxTol);
  EXPECT_LE(r.m.max_omega_violation, kBoxTol);
  EXPECT_GE(r.m.time_to_source, 0.0);
}

// With the paper's follower law kept under the flockbox filter (flock_spacing off), Lemma lemma:equil's
// geometric conflict shows: the followers settle (ω* ≈ 0, v ≈ 0) with ‖ẽ_i‖ ≠ 0, the band still kept.
TEST(PaperFig6, FlockboxFilterWithThePapersLawSettlesAtTheLemmasConflict) {
  const PaperRun& r = run("fig6_collision_free_cbf", true, {"safety.liveness.flock_spacing=false"});
  EXPECT_GT(r.m.min_mu, r.trace.scenario.safety.d_r);
  EXPECT_EQ(r.m.contacts, 0);
  EXPECT_GT(r.m.final_max_etilde, 0.05);
  EXPECT_LT(r.m.final_max_abs_omega_cmd, 1e-2);
  EXPECT_LT(r.m.final_max_abs_v, 1e-2);
}

// ---------------------------------------------------------------------------------------------
// Fig. 7: orientation-free followers, dynamic graph r = 4, no filter.
TEST(PaperFig7, LeaderFollowerEdgeBreaksNearOneSecond) {
  const PaperRun& r = run("fig7_connectivity_break");
  EXPECT_TRUE(r.m.initially_connected);
  EXPECT_FALSE(r.m.initially_complete);
  const paper::EdgeLife* e = paper::find_edge(r.m, r.trace.scenario.leader, 3);
  ASSERT_NE(e, nullptr);
  EXPECT_TRUE(e->initial);
  EXPECT_GE(e->first_break, 0.8);
  EXPECT_LE(e->first_break, 1.1);
  // It is the only leader edge that breaks.
  for (const auto& l : r.m.edges) {
    if ((l.e.i == 0 || l.e.j == 0) && !(l.e.i == 0 && l.e.j == 3)) {
      EXPECT_LT(l.first_break, 0.0) << l.e.i << "," << l.e.j;
    }
  }
  EXPECT_LT(r.m.final_max_abs_eio, 1e-3);
}

// ---------------------------------------------------------------------------------------------
// Fig. 8: as Fig. 7 with the CBF-QPs.
TEST(PaperFig8, FaithfulPaperFilterBreaksInitialEdges) {
  const PaperRun& r = run("fig8_connectivity_preserved");
  const auto& s = r.trace.scenario;
  ASSERT_EQ(s.safety.filter, "paper");
  // The paper claims no edge breaks. Measured: initial edges break and the graph disconnects, at the
  // upper band edge μ → r where Lg_i h_ij and α(h_ij) vanish (docs/math.md, last section). The edge
  // disappears from the graph at μ = r, so h is only recorded while it is still > 0.
  EXPECT_GT(r.m.initial_edges_broken, 0);
  EXPECT_FALSE(r.m.always_connected);
  const paper::EdgeLife* e03 = paper::find_edge(r.m, s.leader, 3);
  ASSERT_NE(e03, nullptr);
  EXPECT_GE(e03->first_break, 0.0);
  EXPECT_GT(r.m.min_mu, s.safety.d_r);  // the lower band edge holds here
  EXPECT_LE(r.m.max_a_violation, kBoxTol);
  EXPECT_LE(r.m.max_omega_violation, kBoxTol);
  EXPECT_GE(r.m.min_gamma, 0.0);
  // The leader still reaches the source (0.1 m) within the horizon.
  EXPECT_GE(r.m.time_to_source, 0.0);
}

TEST(PaperFig8, FlockboxFilterPreservesEdgesAndTheLeaderReachesTheSource) {
  const PaperRun& r = run("fig8_connectivity_preserved", true);
  const auto& s = r.trace.scenario;
  EXPECT_EQ(r.m.initial_edges_broken, 0);
  EXPECT_TRUE(r.m.always_connected);
  EXPECT_GT(r.m.min_mu, s.safety.d_r);
  EXPECT_LT(r.m.max_mu, s.r);
  EXPECT_GT(r.m.min_h, 0.0);
  EXPECT_LE(r.m.max_a_violation, kBoxTol);
  EXPECT_LE(r.m.max_omega_violation, kBoxTol);
  // Issue-10 claim: with the liveness options (band restoring, steering search; docs/safety.md) the
  // leader is no longer pinned by follower 4 at the lower band: measured 10.8 s to the source, two
  // new edges formed, no initial edge broke. (Before them it crept at ~1 mm/s and never arrived.)
  EXPECT_GE(r.m.time_to_source, 0.0);
  EXPECT_LT(r.m.leader_final_distance, s.source_tolerance);
  EXPECT_GT(r.m.new_edges, 0);
}

}  // namespace
}  // namespace flockbox
