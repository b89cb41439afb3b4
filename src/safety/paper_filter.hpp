#pragma once
// filter: "paper" — the distributed CBF-QP of QP_framework:leader / QP_framework:follower, as written:
// one row per current neighbour, c = Lf_i h_ij, g = Lg_i h_ij, α_j = α(h_ij), γ_ref, the box U_adm, γ ≥ 0.
// The solver is injected (QpSolveFn) so the fast dual active-set solver and the CGAL reference
// backend are interchangeable. Options beyond the paper (gamma_max, dt_guard) are off by default;
// docs/safety.md says how each changes the guarantees.
#include <functional>
#include <span>
#include <vector>

#include "control/local_view.hpp"
#include "safety/cbf_qp_problem.hpp"
#include "safety/filter_types.hpp"
#include "safety/zcbf.hpp"

namespace flockbox {

/// Solves one CbfQpProblem (contract in cbf_qp_problem.hpp). Must not keep references to the problem.
using QpSolveFn = std::function<CbfQpSolution(const CbfQpProblem&)>;

/// α(h) (extended class-K∞): linear k h or cubic k h³.
double alpha_of(const SafetyParams& p, double h);

class PaperFilter {
 public:
  /// Throws std::invalid_argument on an empty solver, a_min > a_max, ω_min > ω_max, dt ≤ 0,
  /// r ≤ d_r, negative gains or γ_ref, or a brake b outside (0, min(−a_min, a_max)].
  PaperFilter(const SafetyParams& params, QpSolveFn solve);
  /// Convenience: solve_cbf_qp(problem, backend) (kFast: FastCbfQpSolver; kCgal: exact reference).
  PaperFilter(const SafetyParams& params, QpBackend backend);

  /// Agent i's command [a, ω] for the nominal [v_nom, ω_nom] (a_nom = k_a (v_nom − v_i)).
  /// Defined behaviours: non-finite input, > kMaxQpRows neighbours, or a solver status of
  /// kInfeasible / kInvalidInput → brake (the braking envelope's a_b = −sign(v) min(b, |v|/dt), ω = 0)
  /// with the matching flag.
  FilterResult filter(const LocalView& view, double v_nom, double omega_nom) const;

  /// The same QP with `extra_rows` (e.g. agent–obstacle rows, safety/obstacle_rows.hpp) appended after
  /// the neighbour rows. With no extra rows it is exactly filter(view, v_nom, ω_nom).
  /// FilterResult::neighbors and min_h cover the neighbours only; active_rows counts every row.
  /// `extra_gamma`, if given, receives γ* of each extra row (0 when the filter braked).
  /// Non-finite extra rows → brake with nan_input; > kMaxQpRows rows in total → brake, infeasible.
  /// dt_guard predicts and scales against the neighbour rows only.
  FilterResult filter(const LocalView& view, double v_nom, double omega_nom, std::span<const CbfRow> extra_rows,
                      std::vector<double>* extra_gamma = nullptr) const;

  /// The QP rows the filter builds for `view` (one per neighbour, same order), for tests and traces.
  std::vector<CbfRow> build_rows(const LocalView& view, std::vector<ZcbfTerms>* terms = nullptr) const;

  const SafetyParams& params() const { return p_; }

 private:
  double brake_accel(double v) const;
  SafetyParams p_;
  QpSolveFn solve_;
};

}  // namespace flockbox
