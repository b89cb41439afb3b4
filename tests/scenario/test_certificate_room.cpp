#include "scenario/certificate_room.hpp"

#include <gtest/gtest.h>

#include "scenario/scenario_loader.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {

// Three agents on a line in J = -|p|^2 (gradient -2p): mu_ij = 2 |p_i - p_j|; r = 4, d_r = 0.5.
json start_with_gap(double gap, double noise_bound) {
  json d = json::parse(R"({
    "agents": {"count": 3, "initial": [[1, 0, 0], [2, 0, 0], [3, 0, 0]]},
    "followers": {"d_star": 1.5}, "graph": {"r": 4.0}, "safety": {"filter": "flockbox", "d_r": 0.5}
  })");
  d["agents"]["initial"] = {{1.0, 0.0, 0.0}, {1.0 + gap, 0.0, 0.0}, {1.0 + 2 * gap, 0.0, 0.0}};
  if (noise_bound > 0) d["sensing"] = {{"noise_bound", noise_bound}};
  return d;
}

std::string error_of(const json& d) {
  try {
    (void)load_scenario(d, "room.json");
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CertificateRoom, IsR5WidenedByTheMeasurementError) {
  const Scenario s = load_scenario(start_with_gap(0.9, 0.01), "room.json");
  const CertificateRoom room = certificate_room(s);
  EXPECT_TRUE(room.active);
  EXPECT_TRUE(room.certified);
  EXPECT_DOUBLE_EQ(room.E, 0.01);
  EXPECT_DOUBLE_EQ(room.delta, 1e-3 * (4.0 - 0.5));
  EXPECT_DOUBLE_EQ(room.lo, 0.5 + room.delta + 4 * 0.01);
  EXPECT_DOUBLE_EQ(room.hi, 4.0 - room.delta - 8 * 0.01);
  // Exact readings: no room needed; another filter: not relied on; the margins off: not relied on.
  EXPECT_FALSE(certificate_room(load_scenario(start_with_gap(0.9, 0.0), "room.json")).active);
  json paper = start_with_gap(0.9, 0.01);
  paper["safety"]["filter"] = "paper";
  EXPECT_FALSE(certificate_room(load_scenario(paper, "room.json")).certified);
  json exact = start_with_gap(0.9, 0.01);
  exact["safety"]["flockbox"] = {{"robust", {{"enabled", false}}}};
  EXPECT_FALSE(certificate_room(load_scenario(exact, "room.json")).certified);
}

TEST(CertificateRoom, TheAssumedNoiseIsTheRobustBoundsElseTheDeclaredModel) {
  json d = start_with_gap(0.9, 0.01);
  d["sensing"]["noise_std"] = 0.002;
  EXPECT_DOUBLE_EQ(certificate_room(load_scenario(d, "room.json")).E, 0.01 + 4 * 0.002);
  d["safety"]["flockbox"] = {{"robust", {{"noise_bound", 0.03}, {"gaussian_k", 3}}}};
  EXPECT_DOUBLE_EQ(certificate_room(load_scenario(d, "room.json")).E, 0.03 + 3 * 0.002);
}

// Defect 1 of the radio issue: a start just below r under noise voided the certificate without a word.
TEST(CertificateRoom, AnExplicitStartOutsideTheRoomIsRefusedNamingThePair) {
  // gap 1.99 m: mu = 3.98 < r = 4 but above r - delta - 8E = 3.9165.
  const std::string e = error_of(start_with_gap(1.99, 0.01));
  EXPECT_NE(e.find("key 'agents.initial' = agents 0 and 1: initial mu_ij = 3.98 is outside the room"), std::string::npos) << e;
  EXPECT_NE(e.find("R5"), std::string::npos) << e;
  EXPECT_NE(e.find("outside_room"), std::string::npos) << "names the way out: " << e;
  // The same start without noise, or with the room respected, loads.
  EXPECT_EQ(error_of(start_with_gap(1.99, 0.0)), "");
  EXPECT_EQ(error_of(start_with_gap(1.9, 0.01)), "");
  // Below the room: mu = 0.6 > d_r but under d_r + delta + 4E.
  EXPECT_NE(error_of(start_with_gap(0.3, 0.05)).find("is outside the room"), std::string::npos);
}

TEST(CertificateRoom, WarnModeRunsUncertifiedAndSaysSo) {
  json d = start_with_gap(1.99, 0.01);
  d["safety"]["flockbox"] = {{"robust", {{"outside_room", "warn"}}}};
  const Scenario s = load_scenario(d, "room.json");
  EXPECT_NE(s.certificate_start.find("agents 0 and 1"), std::string::npos) << s.certificate_start;
  const auto w = scenario_warnings(s);
  bool said = false;
  for (const auto& line : w) said = said || line.find("not certified") != std::string::npos;
  EXPECT_TRUE(said);
}

// Random starts keep the room by default under a noise model, whatever agents.random.upper_clearance says.
TEST(CertificateRoom, RandomStartsKeepTheRoomOnManySeeds) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    json d = json::parse(R"({
      "agents": {"count": 12, "random": {"region": [-3, -3, 3, 3], "min_gap": 0.05}},
      "followers": {"d_star": 1.5}, "graph": {"r": 3.0}, "safety": {"filter": "flockbox", "d_r": 0.4},
      "sensing": {"noise_bound": 0.02, "noise_std": 0.005}
    })");
    d["seed"] = seed;
    const Scenario s = load_scenario(d, "room.json");  // the explicit check runs on the drawn start too
    const CertificateRoom room = certificate_room(s);
    ASSERT_TRUE(room.certified);
    for (int i = 0; i < s.n; ++i)
      for (int j = i + 1; j < s.n; ++j) {
        const double mu = 2.0 * (s.initial[i].p - s.initial[j].p).norm();
        if (mu < s.r) {
          EXPECT_TRUE(room.contains(mu)) << "seed " << seed << " pair " << i << "," << j << " mu " << mu;
        }
      }
    EXPECT_TRUE(s.certificate_start.empty());
  }
}
