#pragma once
// The mutable data of a run (MuJoCo's mjData): per-agent and per-edge quantities of the current
// step, written by Simulation::step() and read by the recorder, the summary and the renderer front end.
#include <cstdint>
#include <vector>

#include "core/math_types.hpp"
#include "graph/edge.hpp"

namespace flockbox {

/// One agent at the start of step k, with the commands computed during step k.
struct AgentData {
  Vec2 p = Vec2::Zero();  ///< m
  double theta = 0.0;     ///< rad
  double v = 0.0;         ///< m/s, forward speed (velocity mode: the exact state v; force mode: ⟨body velocity, o(θ)⟩)
  double omega = 0.0;     ///< rad/s, velocity mode: the ω applied during step k (= omega_cmd); force mode: body ω at the start
  Vec2 grad = Vec2::Zero();  ///< measured ∇J at the centre
  double v_nom = 0.0, omega_nom = 0.0, a_nom = 0.0;  ///< nominal law (a_nom = k_a (v_nom − v))
  double v_residual = 0.0;  ///< m/s, filter off: |b_i + Σ c_ik v_k − v_i| of the solved implicit speeds (0 with a filter)
  double a_cmd = 0.0, omega_cmd = 0.0;              ///< applied command (QP solution when filtered)
  double flock_err = 0.0;
  int n_neighbors = 0;
  // Filter diagnostics (zero with the filter off).
  int qp_status = 0, qp_active = 0, qp_iters = 0;
  double min_h = 0.0;
  double qp_slack = 0.0;        ///< FilterResult::slack (not in the trace)
  bool certificate = false;     ///< certificate_holds(FilterResult); false with the filter off (no certificate)
  // Law diagnostics (paper figure panels).
  double e_io = 0.0, mu_io = 0.0, mu_i = 0.0;
  Vec2 mu_tilde = Vec2::Zero(), e_tilde = Vec2::Zero();
  Vec2 grad_diff = Vec2::Zero();  ///< m_i − ∇J_i: neighbours' mean gradient minus own (the paper's red arrow)
  bool no_neighbors = false;
};

/// One directed edge (i's view of neighbour j) at step k.
struct EdgeData {
  int i = 0, j = 0;
  double mu = 0.0;   ///< μ_ij (signal/m)
  double d = 0.0;    ///< centre distance (m)
  double h = 0.0, gamma = 0.0, lf = 0.0, lg_a = 0.0, lg_w = 0.0;
  bool active = false;
};

struct SimData {
  long step = 0;
  double t = 0.0;
  std::vector<AgentData> agents;  ///< (n)
  std::vector<Edge> edges;        ///< undirected, sorted
  std::vector<EdgeData> directed; ///< (2·|edges|) both directions, sorted by (i, j)
  bool connected = true;
  int components = 1;
  int edges_appeared = 0, edges_broken = 0;  ///< this step, versus the previous step
  double fixed_point_residual = 0.0;  ///< m/s, max_i v_residual (filter off)
  int fixed_point_iters = 0;          ///< Jacobi sweeps (solver "jacobi"; 0 for "direct")
};

}  // namespace flockbox
