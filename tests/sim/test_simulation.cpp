#include "sim/simulation.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "safety/safety_filter_registry.hpp"
#include "scenario/scenario_loader.hpp"
#include "test_paths.hpp"
#include "world/world.hpp"

using namespace flockbox;
using nlohmann::json;

namespace {
json two_agents(const std::string& filter) {
  json d = json::parse(R"({
    "name": "t", "steps": 200, "dt": 0.01,
    "agents": {"count": 2, "radius": 0.05, "initial": [[3, 0, 3.14159], [4, 0, 3.14159]]},
    "leader": {"k_v": 0.3, "k_omega": 1.0},
    "followers": {"law": "orientation_based", "d_star": 1.0, "k_fv": 1.0, "k_fomega": 1.0},
    "graph": {"type": "dynamic", "r": 10.0},
    "safety": {"filter": "off", "d_r": 0.5}
  })");
  d["safety"]["filter"] = filter;
  return d;
}
}  // namespace

TEST(Simulation, StagesProduceConsistentData) {
  Simulation sim(load_scenario(two_agents("off"), "t"));
  sim.step();
  const SimData& d = sim.data();
  EXPECT_EQ(d.step, 0);
  ASSERT_EQ(d.edges.size(), 1u);
  ASSERT_EQ(d.directed.size(), 2u);
  EXPECT_NEAR(d.directed[0].mu, 2.0, 1e-6);  // |∇J_1 − ∇J_0| = 2·1 m for H = I
  EXPECT_EQ(d.agents[0].n_neighbors, 1);
  // Filter off: the leader's command is eq:SS exactly.
  const AgentData& L = d.agents[0];
  EXPECT_NEAR(L.v_nom, 0.3 * std::cos(L.theta) * (-2 * L.p.x()) + 0.3 * std::sin(L.theta) * (-2 * L.p.y()), 1e-9);
  EXPECT_EQ(L.a_cmd, L.a_nom);
}

// Velocity mode, filter off: the recorded v is exactly the v_nom commanded the step before.
TEST(Simulation, VelocityModeFollowsTheCommandedUnicycle) {
  json d = two_agents("off");
  d["agents"]["initial"] = json::parse("[[3, 0, 1.0], [4, 0, 2.5]]");  // both turn
  Simulation sim(load_scenario(d, "t"));
  sim.step();
  for (int k = 0; k < 100; ++k) {
    const SimData prev = sim.data();
    sim.step();
    for (size_t i = 0; i < 2; ++i) ASSERT_EQ(sim.data().agents[i].v, prev.agents[i].v_nom) << "step " << k << " agent " << i;
  }
}

// Velocity mode with a filter: v is a state, v' = v + a·dt exactly (it used to be read back from the
// body, the chord speed along the new heading, which shrank by sin(ωdt)/(ωdt) per step).
TEST(Simulation, VelocityModeFilteredSpeedIntegratesTheAcceleration) {
  for (const char* f : {"paper", "flockbox"}) {
    SCOPED_TRACE(f);
    json d = two_agents(f);
    d["agents"]["initial"] = json::parse("[[3, 0, 1.0], [4, 0, 2.5]]");
    Simulation sim(load_scenario(d, "t"));
    sim.step();
    double turn = 0.0;
    for (int k = 0; k < 150; ++k) {
      const SimData prev = sim.data();
      sim.step();
      for (size_t i = 0; i < 2; ++i) {
        const AgentData& a = prev.agents[i];
        ASSERT_NEAR(sim.data().agents[i].v, a.v + a.a_cmd * 0.01, 1e-12) << "step " << k << " agent " << i;
        turn = std::max(turn, std::abs(a.omega_cmd));
      }
    }
    EXPECT_GT(turn, 0.1);  // the agents really turn, so the old read-back would have decayed
  }
}

// A row is one instant: the state at the start of the step and the commands applied during it.
// Velocity mode has no ω state, so `omega` is the ω of this step; force mode records the body's ω
// at the start of the step (the torque then acts on it).
TEST(Simulation, RowOmegaIsThisStepsTurnRate) {
  json d = two_agents("flockbox");
  d["agents"]["initial"] = json::parse("[[3, 0, 1.0], [4, 0, 2.5]]");
  Simulation vel(load_scenario(d, "t"));
  for (int k = 0; k < 50; ++k) {
    vel.step();
    for (const AgentData& a : vel.data().agents) ASSERT_EQ(a.omega, a.omega_cmd) << "step " << k;
  }
  d["actuation"] = json::parse(R"({"mode": "force"})");
  Simulation force(load_scenario(d, "t"));
  for (int k = 0; k < 50; ++k) {
    const double w0 = force.world().agent(1).omega;
    force.step();
    ASSERT_EQ(force.data().agents[1].omega, w0) << "step " << k;
  }
}

// Filter off, the paper's Fig. 7 set-up: the implicit speeds are solved to implicit_tol on every
// step. The Jacobi reference hit its 100-sweep cap on most steps there (contraction ~0.9).
TEST(Simulation, ImplicitSpeedsMeetTheStatedResidual) {
  json d = read_scenario_json((fbtest::source_dir() / "assets/scenarios/paper/fig7_connectivity_break.json").string());
  const Scenario direct = load_scenario(d, "fig7");
  ASSERT_EQ(direct.safety.filter, "off");
  ASSERT_EQ(direct.implicit_solver, ImplicitSolverChoice::kDirect);
  Simulation sim(direct);
  while (!sim.done()) {
    sim.step();
    ASSERT_LE(sim.data().fixed_point_residual, direct.implicit_tol) << "step " << sim.data().step;
    for (const AgentData& a : sim.data().agents) ASSERT_LE(a.v_residual, direct.implicit_tol);
  }
  EXPECT_EQ(sim.stats().fixed_point_unconverged, 0);
  EXPECT_LE(sim.stats().max_fixed_point_residual, direct.implicit_tol);

  d["followers"]["implicit_solver"] = "jacobi";
  Simulation jac(load_scenario(d, "fig7"));
  while (!jac.done()) jac.step();
  std::printf("fig7 Jacobi reference: %ld of %ld steps above implicit_tol, max residual %.3g\n",
              jac.stats().fixed_point_unconverged, jac.stats().steps, jac.stats().max_fixed_point_residual);
  EXPECT_GT(jac.stats().fixed_point_unconverged, jac.stats().steps / 2);
}

TEST(Simulation, LeaderApproachesTheSource) {
  json d = two_agents("off");
  d["steps"] = 3000;
  Simulation sim(load_scenario(d, "t"));
  while (!sim.done()) sim.step();
  EXPECT_LT(sim.stats().leader_final_distance, 0.5);
  EXPECT_EQ(sim.stats().steps, 3000);
}

TEST(Simulation, FiltersRunAndStayInTheBox) {
  for (const char* f : {"paper", "flockbox"}) {
    SCOPED_TRACE(f);
    Simulation sim(load_scenario(two_agents(f), "t"));
    while (!sim.done()) sim.step();
    EXPECT_EQ(sim.stats().box_violations, 0);
    EXPECT_FALSE(sim.stats().qp_time_us.empty());
  }
}

TEST(Simulation, HeadOnWithoutFilterCollidesInBox2D) {
  json d = two_agents("off");
  // Two followers... the leader drives toward the source; a follower placed beyond it is driven into it.
  d["agents"]["initial"] = json::parse("[[2, 0, 3.14159], [-2, 0, 0]]");
  d["agents"]["radius"] = 0.2;
  d["steps"] = 1500;
  Simulation sim(load_scenario(d, "t"));
  while (!sim.done()) sim.step();
  EXPECT_GE(sim.world().contacts().agent_agent_begins, 1);
}

// AgentData's filter verdict: dcbf in the Fig. 6 set-up relaxes rows (slack) while every status is
// "optimal", and then its certificate does not hold; the flockbox filter's holds; "off" has none.
TEST(Simulation, CertificateVerdictAndSlackReachAgentData) {
  auto doc = read_scenario_json((fbtest::source_dir() / "assets/scenarios/paper/fig6_collision_free_cbf.json").string());
  doc["steps"] = 300;
  for (const char* f : {"dcbf", "flockbox", "off"}) {
    SCOPED_TRACE(f);
    doc["safety"]["filter"] = f;
    Simulation sim(load_scenario(doc, "fig6"));
    long relaxed = 0, broken = 0, agent_steps = 0;
    while (!sim.done()) {
      sim.step();
      for (const AgentData& a : sim.data().agents) {
        ++agent_steps;
        broken += a.certificate ? 0 : 1;
        if (a.qp_slack > 0.0) {
          ++relaxed;
          EXPECT_FALSE(a.certificate);
          EXPECT_EQ(a.qp_status, 0);  // "optimal" all the same
        }
      }
    }
    const std::string name = f;
    if (name == "dcbf") {
      EXPECT_GT(relaxed, 0);
      EXPECT_GE(broken, relaxed);
    } else {
      EXPECT_EQ(relaxed, 0);
      EXPECT_EQ(broken, name == "off" ? agent_steps : 0);
    }
  }
}

// A whole simulation with CGAL's exact QP solver (`safety.qp: "cgal"`) follows the fast backend's
// trace: same statuses, commands and states to round-off growth over the horizon.
TEST(Simulation, CgalQpBackendRunMatchesFastRun) {
  auto doc = read_scenario_json((fbtest::source_dir() / "assets/scenarios/paper/fig6_collision_free_cbf.json").string());
  doc["steps"] = 250;
  doc["safety"]["qp"] = "fast";
  Simulation fast(load_scenario(doc, "fig6"));
  doc["safety"]["qp"] = "cgal";
  Simulation exact(load_scenario(doc, "fig6"));
  double max_du = 0, max_dp = 0;
  int status_mismatch = 0;
  while (!fast.done()) {
    fast.step();
    exact.step();
    for (size_t i = 0; i < fast.data().agents.size(); ++i) {
      const AgentData& a = fast.data().agents[i];
      const AgentData& b = exact.data().agents[i];
      max_du = std::max({max_du, std::abs(a.a_cmd - b.a_cmd), std::abs(a.omega_cmd - b.omega_cmd)});
      max_dp = std::max(max_dp, (a.p - b.p).norm());
      if (a.qp_status != b.qp_status) ++status_mismatch;
    }
  }
  std::printf("max |u_fast - u_cgal| = %.3g, max |p_fast - p_cgal| = %.3g m over 250 steps\n", max_du, max_dp);
  EXPECT_EQ(status_mismatch, 0);
  EXPECT_LT(max_du, 1e-6);
  EXPECT_LT(max_dp, 1e-6);
}


// Issue: with the filter off, the trace's h_ij, Lf and min_h once mixed the recorded v of agent i
// with the fixed-point speed of neighbour j. Every filter now evaluates one state (both agents'
// recorded v), so both directions of an edge carry the same h.
TEST(Simulation, EdgeBarrierIsSymmetricOnEveryRecordedEdgeInEveryMode) {
  for (const std::string& filter : safety_filter_names()) {
    for (const char* law : {"orientation_based", "orientation_free"}) {
      SCOPED_TRACE(filter + " / " + law);
      json d = json::parse(R"({
        "name": "sym", "seed": 3, "steps": 150, "dt": 0.01,
        "field": {"type": "quadratic", "eigenvalues": [1.0, 0.5], "rotation_deg": 25, "center": [0, 0]},
        "agents": {"count": 6, "radius": 0.05, "random": {"region": [2, 2, 5, 5], "min_gap": 0.2, "max_speed": 0.3}},
        "followers": {"law": "orientation_based", "d_star": 1.0},
        "graph": {"type": "dynamic", "r": 6.0},
        "safety": {"filter": "off", "d_r": 0.3}
      })");
      d["safety"]["filter"] = filter;
      d["followers"]["law"] = law;
      Simulation sim(load_scenario(d, "sym"));
      long checked = 0;
      while (!sim.done()) {
        sim.step();
        const auto& e = sim.data().directed;
        for (const EdgeData& a : e) {
          const auto b = std::find_if(e.begin(), e.end(), [&](const EdgeData& q) { return q.i == a.j && q.j == a.i; });
          ASSERT_NE(b, e.end());
          EXPECT_NEAR(a.h, b->h, 1e-12 * (1.0 + std::abs(a.h))) << "step " << sim.data().step << " edge " << a.i << "-" << a.j;
          ++checked;
        }
      }
      EXPECT_GT(checked, 150);
    }
  }
}
