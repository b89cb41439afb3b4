#pragma once
// The followers' implicit speeds (Remark remark:contraction_mapping). Both follower laws give
// v_i = b_i + Σ_k M_ik v_k (affine in the neighbours' v_k), i.e. v = M(v, ρ). The paper solves it
// by the distributed Jacobi update v(η) = M(v(η−1), ρ): each agent uses its neighbours' previous
// iterate. It contracts e.g. when ∇²J_k ≈ ∇²J_io and at least one neighbour's speed is fixed
// (the leader's, eq:SS). A follower group cut off from the leader can make I − M singular: in a
// quadratic field with aligned headings, M restricted to the group is row-stochastic, so a common
// translation of the group leaves every error unchanged and the speeds are not unique.
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Dense>

#include "control/local_view.hpp"

namespace flockbox {

/// sweep(v_prev (n), v_next (n)): one Jacobi update of all agents.
using SpeedSweep = std::function<void(std::span<const double> v_prev, std::span<double> v_next)>;

struct FixedPointResult {
  int iterations = 0;      ///< sweeps performed
  double residual = 0.0;   ///< max_i |v_next − v_prev| of the last finite sweep
  bool converged = false;  ///< residual ≤ tol
  bool diverged = false;   ///< residual grew > 1e6 × the first residual, or went non-finite
  double rate = 0.0;       ///< last residual ratio r_k / r_{k−1}; ≥ 1 means not contracting
};

/// Jacobi fixed-point iteration. v (n): in warm start, out the last finite iterate (the solution
/// when converged). Stops at convergence, divergence or max_iters sweeps.
FixedPointResult iterate_fixed_point(std::span<double> v, int max_iters, double tol,
                                     const SpeedSweep& sweep);

/// The affine map v_next = b + M v_prev recovered by probing the sweep n + 1 times (exact for the
/// paper's laws, which are affine in the neighbours' speeds). A centralised diagnostic.
struct AffineSpeedSystem {
  Eigen::MatrixXd M;               ///< (n x n)
  Eigen::VectorXd b;               ///< (n)
  double spectral_radius = 0.0;    ///< ρ(M): Jacobi contracts iff < 1
  double sigma_min = 0.0;          ///< smallest singular value of I − M
  bool singular = false;           ///< sigma_min ≤ singular_tol · max(1, ‖I − M‖₂): no unique speeds
  bool jacobi_contracts = false;   ///< spectral_radius < 1
  bool finite = true;              ///< the probes returned finite values
};

AffineSpeedSystem probe_affine_sweep(int n, const SpeedSweep& sweep, double singular_tol = 1e-9);

/// Direct solve (I − M) v = b. Returns false (v untouched) when the system is singular or not finite.
bool solve_affine_direct(const AffineSpeedSystem& sys, std::span<double> v);

/// The affine speed map in sparse rows, as each agent extracts it from its own law (local data):
/// v_i = b_i + Σ_{k ∈ [offsets_i, offsets_{i+1})} coef_k · v_{cols_k}.
struct AffineSpeedRows {
  std::vector<int> offsets;   ///< (n + 1), offsets[0] = 0
  std::vector<int> cols;      ///< (nnz) neighbour ids in [0, n)
  std::vector<double> coef;   ///< (nnz)
  std::vector<double> b;      ///< (n)
  int size() const { return static_cast<int>(b.size()); }
};

/// One Jacobi sweep of the rows: next = b + C prev.
void sweep_affine_rows(const AffineSpeedRows& rows, std::span<const double> prev, std::span<double> next);
/// Per-agent residual out_i = |b_i + Σ c_ik v_k − v_i| (m/s); returns the max over i (0 for n = 0).
double affine_rows_residuals(const AffineSpeedRows& rows, std::span<const double> v, std::span<double> out);

struct DirectSolveOptions {
  double tol = 1e-12;           ///< m/s, required max_i residual; one refinement step is taken above it
  double singular_tol = 1e-10;  ///< a component is singular if LU fails or ‖v‖∞ > ‖b‖∞ / singular_tol
  int fallback_max_iters = 100; ///< Jacobi sweeps (warm start) on a singular component
};

struct DirectSolveResult {
  double residual = 0.0;          ///< max_i |b_i + Σ c v − v_i| of the returned v (m/s)
  bool converged = false;         ///< residual ≤ tol
  int components = 0;             ///< connected components of the rows
  int leaderless_components = 0;  ///< components without an anchor: no speed fixed by the leader
  int singular_components = 0;    ///< I − C singular (or numerically so) there: Jacobi fallback, speeds not unique
};

/// Solves v = b + C v component by component with Eigen's SparseLU. `anchors` are the agents whose
/// rows do not depend on others (the leader, eq:SS); a component with none is counted as leaderless
/// (it is solved if I − C is regular there, e.g. headings not aligned, and flagged either way). A
/// singular component keeps the warm start `v` advanced by Jacobi sweeps. v (n): in warm start, out
/// the solution.
DirectSolveResult solve_affine_rows_direct(const AffineSpeedRows& rows, std::span<const int> anchors,
                                           const DirectSolveOptions& options, std::span<double> v);

/// A Jacobi sweep over agent views. Agent i sees (selves[i], neighbors[i]) with every neighbour's
/// v replaced by v_prev[nb.id] (ids index 0..n−1); v_next[i] = law(i, view).v. The spans must
/// outlive the returned sweep. Use law(i, view) = leader_law(view.self, …) for the leader.
SpeedSweep make_speed_sweep(std::span<const OwnMeasurement> selves,
                            std::span<const std::vector<NeighborMessage>> neighbors,
                            std::function<NominalCommand(int, const LocalView&)> law);

/// Commands of all agents at the speeds v (n), with the neighbours' v taken from v.
std::vector<NominalCommand> evaluate_commands(
    std::span<const OwnMeasurement> selves, std::span<const std::vector<NeighborMessage>> neighbors,
    const std::function<NominalCommand(int, const LocalView&)>& law, std::span<const double> v);

}  // namespace flockbox
