#include "sim/qp_backend.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "scenario/scenario_loader.hpp"
#include "sim/simulation.hpp"
#include "test_paths.hpp"

using namespace flockbox;

// A whole simulation with CGAL's exact QP solver (`safety.qp: "cgal"`) follows the fast backend's
// trace: same statuses, commands and states to round-off growth over the horizon.
TEST(QpBackend, CgalRunMatchesFastRun) {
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

TEST(QpBackend, BothBackendsSolveTheSameProblem) {
  CbfRow rows[2];
  rows[0] = CbfRow{-1.0, Vec2(1.0, 0.5), 0.5, 1.0, 0.0};
  rows[1] = CbfRow{0.3, Vec2(-0.2, 1.0), 2.0, 1.0, 0.0};
  CbfQpProblem p;
  p.u_nom = Vec2(1.5, -2.0);
  p.lo = Vec2(-2, -3);
  p.hi = Vec2(2, 3);
  p.rows = rows;
  const CbfQpSolution a = make_qp_solve_fn(QpBackendChoice::kFast)(p);
  const CbfQpSolution b = make_qp_solve_fn(QpBackendChoice::kCgal)(p);
  EXPECT_EQ(a.status, b.status);
  EXPECT_NEAR((a.u - b.u).norm(), 0.0, 1e-9);
}
