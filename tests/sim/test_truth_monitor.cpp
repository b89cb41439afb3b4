// TruthMonitor (src/sim/truth_monitor.hpp) and the run's truth block (Simulation::truth(), summary.json
// "truth"): the run judged on the noise-free gradients; with every model off it is the measured one.
#include "sim/truth_monitor.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "sim/summary.hpp"
#include "summary_json.hpp"
#include "test_paths.hpp"

using namespace flockbox;

namespace {

// Three agents on a line of gradients: g0 = 0, g1 = (x1, 0), g2 = (2, 0); r = 1.5, d_r = 0.5.
std::vector<Vec2> grads(double x1) { return {Vec2(0, 0), Vec2(x1, 0), Vec2(2, 0)}; }

nlohmann::json default_summary(long steps, const nlohmann::json& patch = nlohmann::json::object()) {
  auto doc = read_scenario_json((fbtest::source_dir() / "assets/scenarios/default.json").string());
  doc["steps"] = steps;
  doc.merge_patch(patch);
  Simulation sim(load_scenario(doc, "default.json"));
  while (!sim.done()) sim.step();
  return judged_summary(sim, {});
}

}  // namespace

// The counters on a hand-made sequence: an initial edge exits low, another exits high (and breaks), then
// the first exits high and the second comes back low; the graph is disconnected in both later steps.
TEST(TruthMonitor, CountsBandExitsBreaksAndDisconnectedSteps) {
  TruthMonitor m;
  const double r = 1.5, d_r = 0.5;
  const std::vector<Edge> e0{{0, 1}, {1, 2}}, e1{{0, 1}}, e2{{1, 2}};
  auto g = grads(1.0);
  m.update(0, e0, g, true, r, d_r);
  EXPECT_EQ(m.stats().initial_edges, 2);
  EXPECT_DOUBLE_EQ(m.stats().min_mu, 1.0);
  EXPECT_EQ(m.stats().steps_mu_below_d_r, 0);
  EXPECT_TRUE(m.stats().stayed_connected);

  g = grads(0.4);  // μ01 = 0.4 ≤ d_r, μ12 = 1.6 ≥ r: 1-2 leaves the graph
  m.update(1, e1, g, false, r, d_r);
  EXPECT_DOUBLE_EQ(m.stats().min_mu, 0.4);
  EXPECT_EQ(m.stats().steps_mu_below_d_r, 1);
  EXPECT_EQ(m.stats().initial_edges_exited_lower, 1);
  EXPECT_EQ(m.stats().initial_edges_exited_upper, 1);
  EXPECT_EQ(m.stats().initial_edges_broken, 1);
  EXPECT_EQ(m.stats().steps_disconnected, 1);
  EXPECT_FALSE(m.stats().stayed_connected);

  g = grads(1.6);  // μ01 = 1.6 ≥ r: 0-1 leaves; μ12 = 0.4: 1-2 is back, below d_r
  m.update(2, e2, g, false, r, d_r);
  EXPECT_DOUBLE_EQ(m.stats().min_mu, 0.4);
  EXPECT_EQ(m.stats().steps_mu_below_d_r, 2);
  EXPECT_EQ(m.stats().initial_edges_exited_lower, 2);
  EXPECT_EQ(m.stats().initial_edges_exited_upper, 2);
  EXPECT_EQ(m.stats().initial_edges_broken, 2);
  EXPECT_EQ(m.stats().steps_disconnected, 2);
  EXPECT_EQ(m.stats().initial_edges, 2) << "initial edges are those of step 0";
  EXPECT_EQ(m.stats().initial_edge_breaks, 2);

  // Issue 31: 1-2 breaks a second time. initial_edges_broken counts edges (still 2), initial_edge_breaks events.
  g = grads(1.0);
  m.update(3, e0, g, true, r, d_r);
  m.update(4, e1, grads(0.4), false, r, d_r);
  EXPECT_EQ(m.stats().initial_edges_broken, 2) << "distinct initial edges that broke";
  EXPECT_EQ(m.stats().initial_edge_breaks, 3) << "break events";

  m.count_readings(6, 1);
  m.count_readings(6, 0);
  EXPECT_EQ(m.stats().readings, 12);
  EXPECT_EQ(m.stats().readings_outside_bound, 1);
}

// Every model off: the truth block is the measured figures, exactly.
TEST(TruthMonitor, ModelsOffTheTruthBlockEqualsTheMeasuredFigures) {
  const nlohmann::json j = default_summary(300);
  const nlohmann::json &t = j.at("truth"), &g = j.at("graph");
  ASSERT_TRUE(g.at("min_mu").is_number()) << g.dump();
  EXPECT_EQ(t.at("min_mu").get<double>(), g.at("min_mu").get<double>());  // bit for bit
  EXPECT_EQ(t.at("steps_mu_below_d_r"), g.at("steps_mu_below_d_r"));
  EXPECT_EQ(t.at("initial_edges_exited_lower"), g.at("band_exits").at("initial_edges_exited_lower"));
  EXPECT_EQ(t.at("initial_edges_exited_upper"), g.at("band_exits").at("initial_edges_exited_upper"));
  EXPECT_EQ(t.at("initial_edges_broken"), g.at("initial_edges_broken"));
  EXPECT_EQ(t.at("steps_disconnected"), g.at("steps_disconnected"));
  EXPECT_EQ(t.at("initial_edges"), g.at("initial_edges"));
  EXPECT_GT(t.at("initial_edges").get<long>(), 0);
  EXPECT_EQ(t.at("connected").get<bool>(), g.at("band_exits").at("initial_edges_exited_lower") == 0 &&
                                           g.at("initial_edges_broken") == 0 && g.at("stayed_connected").get<bool>());
  EXPECT_EQ(t.at("readings").get<long>(), 300L * 8) << "one reading per agent and step (orientation-based)";
  EXPECT_EQ(t.at("readings_outside_bound"), 0);
  EXPECT_EQ(j.at("comm").at("messages_arrived_or_lost"), 0) << "the ideal radio keeps no links";
}

// Bounded gradient noise: the agents' μ is measured on noisy readings, the truth on ∇J; they differ.
TEST(TruthMonitor, WithNoiseTheTruthBlockDiffersFromTheMeasuredOne) {
  const nlohmann::json j = default_summary(300, {{"sensing", {{"noise_bound", 0.03}}}});
  const nlohmann::json &t = j.at("truth"), &g = j.at("graph");
  ASSERT_TRUE(t.at("min_mu").is_number() && g.at("min_mu").is_number()) << j.dump();
  EXPECT_NE(t.at("min_mu").get<double>(), g.at("min_mu").get<double>());
  // Both are μ of the same pairs up to the noise: ‖(g_j + n_j) − (g_i + n_i)‖ within 2ε of the true μ.
  EXPECT_NEAR(t.at("min_mu").get<double>(), g.at("min_mu").get<double>(), 2 * 0.03 + 1e-12);
  EXPECT_EQ(t.at("readings").get<long>(), 300L * 8);
  EXPECT_EQ(t.at("readings_outside_bound"), 0) << "uniform-in-disk noise never leaves its bound";
}

// A delayed, lossy radio alone (readings exact): the truth block follows the true graph, and the radio's
// counters show the messages.
TEST(TruthMonitor, AnImperfectRadioCountsItsMessages) {
  const nlohmann::json j = default_summary(200, {{"comm", {{"delay_steps", 2}, {"loss", 0.2}}}});
  const long offered = j.at("comm").at("messages_arrived_or_lost").get<long>();
  const long delivered = j.at("comm").at("messages_delivered").get<long>();
  ASSERT_GT(offered, 1000) << j.at("comm").dump();
  EXPECT_NEAR(1.0 - static_cast<double>(delivered) / static_cast<double>(offered), 0.2, 0.05);
  // Exact readings: the truth graph is the measured one. The graph block's μ is the one the agents computed
  // from the messages they held (up to a few steps old under delay and loss), the truth's is from the current
  // state: they agree up to the motion of a few steps (this held exactly only while the minimum fell on a
  // step where every held message was fresh).
  EXPECT_NEAR(j.at("truth").at("min_mu").get<double>(), j.at("graph").at("min_mu").get<double>(), 0.1);
  EXPECT_EQ(j.at("truth").at("initial_edges"), j.at("graph").at("initial_edges"));
}

// Issue 34 item 8: with the orientation-free law every agent reads at its centre and at its offset point;
// both readings are judged against the bound (at gaussian_k = 0 the assumed bound is 0: every noisy reading
// is outside, the offset ones included; they used to be counted but never checked).
TEST(TruthMonitor, OffsetPointReadingsAreJudgedToo) {
  const nlohmann::json patch = {
      {"followers", {{"law", "orientation_free"}, {"K_f", 0.5}, {"d_o", 0.2}, {"k_fv", nullptr}, {"k_fomega", nullptr}}},
      {"sensing", {{"noise_std", 0.01}}},
      {"safety", {{"flockbox", {{"robust", {{"gaussian_k", 0.0}}}}}}}};
  const nlohmann::json j = default_summary(100, patch);
  const nlohmann::json& t = j.at("truth");
  EXPECT_EQ(t.at("readings").get<long>(), 100L * 8 * 2);
  EXPECT_EQ(t.at("readings_outside_bound").get<long>(), t.at("readings").get<long>()) << t.dump();
}
