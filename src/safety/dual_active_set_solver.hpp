#pragma once
// Goldfarb–Idnani dual active-set method for dense strictly convex QPs:
//
//   minimise ½ zᵀ G z + aᵀ z   s.t.   CEᵀ z = be,   CIᵀ z ≥ bi
//
// G (n x n) symmetric positive definite; CE (n x me), CI (n x mi): one constraint normal per column.
// Starts from the unconstrained minimiser and adds the most violated constraint (scaled by its
// normal's norm) until all hold; J = L⁻ᵀQ and R are kept by Givens updates. All workspace is
// allocated in the constructor: solve() and solve_cbf() never touch the heap.
#include <Eigen/Dense>

#include "safety/cbf_qp_problem.hpp"

namespace flockbox {

class DualActiveSetSolver {
 public:
  /// Capacity: variables, equalities, inequalities. The default fits any CbfQpProblem.
  explicit DualActiveSetSolver(int max_vars = 2 + kMaxQpRows, int max_eq = 0,
                               int max_ineq = 4 + 3 * kMaxQpRows);

  /// General QP. Returns kOptimal, kInfeasible (z then holds the last dual iterate), kMaxIterations,
  /// or kInvalidInput (sizes above capacity or inconsistent, G not positive definite, NaN/Inf).
  /// z must have n entries.
  QpStatus solve(const Eigen::Ref<const Eigen::MatrixXd>& G, const Eigen::Ref<const Eigen::VectorXd>& a,
                 const Eigen::Ref<const Eigen::MatrixXd>& CE, const Eigen::Ref<const Eigen::VectorXd>& be,
                 const Eigen::Ref<const Eigen::MatrixXd>& CI, const Eigen::Ref<const Eigen::VectorXd>& bi,
                 Eigen::Ref<Eigen::VectorXd> z);

  /// The CBF-QP as a (2+N)-variable QP: G = I; rows, box, γ ≥ 0 and γ ≤ γ_max (when > 0) are
  /// inequalities. Any α (also α ≤ 0) and γ_ref are allowed.
  /// kInfeasible: the returned point is the minimiser of the box/γ-bound constraints alone
  /// (u = clamp(u_nom), γ = clamp(γ_ref, 0, γ_max)); the caller decides what to do with it.
  /// kInvalidInput: see cbf_qp_input_valid / cbf_qp_invalid_solution.
  QpStatus solve_cbf(const CbfQpProblem& p, CbfQpSolution& out);
  CbfQpSolution solve_cbf(const CbfQpProblem& p) {
    CbfQpSolution s;
    solve_cbf(p, s);
    return s;
  }

  int iterations() const { return iterations_; }
  double objective() const { return objective_; }  ///< ½ zᵀGz + aᵀz at the last solution
  int num_active() const { return q_; }
  /// Active constraint k (0 ≤ k < num_active): index into [equalities, inequalities] and multiplier.
  int active_index(int k) const { return active_[k]; }
  double active_multiplier(int k) const { return mult_(k); }

  int max_iterations = 1000;  ///< cap on add/drop steps

 private:
  QpStatus run(const Eigen::Ref<const Eigen::MatrixXd>& G, bool identity, const Eigen::Ref<const Eigen::VectorXd>& a,
               const Eigen::Ref<const Eigen::MatrixXd>& CE, const Eigen::Ref<const Eigen::VectorXd>& be,
               const Eigen::Ref<const Eigen::MatrixXd>& CI, const Eigen::Ref<const Eigen::VectorXd>& bi,
               Eigen::Ref<Eigen::VectorXd> z);
  // The steps of run() (Goldfarb–Idnani): the unconstrained minimiser, the equalities, then for each most
  // violated inequality the partial/full steps that add it (dropping blocking constraints).
  using Mat = Eigen::Ref<const Eigen::MatrixXd>;
  using Vec = Eigen::Ref<const Eigen::VectorXd>;
  bool start_unconstrained(const Mat& G, bool identity, const Vec& a, Eigen::Ref<Eigen::VectorXd> z, int n);
  void invert_factor(int n);  // J = L⁻ᵀ from the Cholesky factor L in R_
  double objective_at(const Mat& G, bool identity, const Vec& a, const Eigen::Ref<Eigen::VectorXd>& z, int n) const;
  bool add_equalities(const Mat& CE, const Vec& be, Eigen::Ref<Eigen::VectorXd> z, int n);
  /// The inequality most violated at z (scaled by ‖n_i‖), -1 when none, -2 when a zero row is violated.
  int most_violated(const Mat& CI, const Vec& bi, const Eigen::Ref<Eigen::VectorXd>& z, int n) const;
  /// Adds inequality p; kOptimal when added (go on), else the status to stop with.
  QpStatus add_inequality(int p, const Mat& CI, const Vec& bi, Eigen::Ref<Eigen::VectorXd> z, int n, int me);
  void compute_direction(int n, const double* np);  // d = Jᵀn, zstep = J₂d₂, r = R⁻¹d₁
  void add_active(int n, int index);
  void drop_active(int n, int pos);

  int nmax_, memax_, mimax_;
  Eigen::MatrixXd J_, R_;
  Eigen::VectorXd d_, zstep_, r_, mult_, nrm_, col_;
  Eigen::VectorXi active_;
  Eigen::Matrix<bool, Eigen::Dynamic, 1> is_active_;
  int q_ = 0, iterations_ = 0;
  double objective_ = 0.0;
  // CBF adapter workspace
  Eigen::MatrixXd cbf_C_;
  Eigen::VectorXd cbf_a_, cbf_b_, cbf_z_;
};

}  // namespace flockbox
