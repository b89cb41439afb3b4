#pragma once
// Run-level risk of Gaussian readings (docs/math.md §Gaussian readings over a run): the tail of one reading,
// k from a declared per-run risk, and the innovation gate that checks each reading against the agent's own
// prediction. Every formula the robust margins rely on for Gaussian noise is here.
#include "core/math_types.hpp"

namespace flockbox {

/// The norm of a 2-D Gaussian N(0, s² I) (any s) is Rayleigh: P(‖n‖ > k s) = exp(−k²/2) (eq. T1).
struct GaussianTail {
  static double beyond(double k);
  /// The smallest k with N·exp(−k²/2) ≤ risk (union bound over N readings, eq. T2): √(2 ln(N/risk)),
  /// never below 0. Throws std::invalid_argument unless N ≥ 1 and 0 < risk < 1, naming the value.
  static double k_for_run(double readings, double risk);
  /// The union bound on P(some reading of N beyond k s): min(1, N exp(−k²/2)) (eq. T2).
  static double run_at_most(double readings, double k);
};

struct ReadingGateDef {
  double bounded = 0.0;  ///< ε + β: the bounded models' share of every reading's error (signal/m)
  double sigma = 0.0;    ///< σ, > 0
  double k = 4.0;        ///< a reading's bound E = bounded + kσ (safety.flockbox.robust.gaussian_k)
  double rho = 0.0;      ///< ρ: the prediction model's error per metre moved, ‖Δ∇J − M Δp‖ ≤ ρ‖Δp‖ (signal/m²)
  double alpha = 0.02;   ///< least weight of a new reading in the reference, max(α, 1/(t+1)) (eq. G1)
  double k_ref = 10.0;   ///< at most: the reference's Gaussian part certified at k_t σ √S (eq. G2)
};

enum class GateVerdict { kNotReady, kAccepted, kRejected };

struct GateStep {
  Vec2 estimate;        ///< what the agent uses: the reading, or the prediction if rejected
  GateVerdict verdict;
  double bound;         ///< the estimate's error bound: E, or the prediction's e⁻ ≤ E when rejected
  double risk;          ///< P(the estimate is outside `bound`): exp(−k²/2) ungated, exp(−k_t²/2) gated (T1)
};

/// One stream of readings (an agent's centre, or its offset point). The reference is an exponential average
/// of *every* reading carried along by the prediction model, so its Gaussian part is exactly N(0, σ² S I).
class ReadingGate {
 public:
  /// Throws std::invalid_argument for a negative or non-finite bound, σ ≤ 0, α ∉ (0, 1] or k_ref ≤ 0.
  explicit ReadingGate(const ReadingGateDef& def);

  /// The reading `reading` taken at `p`; `M` the prediction model (Hessian) for the move since the last call.
  GateStep step(const Vec2& reading, const Vec2& p, const Mat2& M);

  /// E = ε + β + kσ, the bound of an accepted reading (eq. G3).
  double reading_bound() const { return def_.bounded + def_.k * def_.sigma; }
  const ReadingGateDef& def() const { return def_; }

 private:
  ReadingGateDef def_;
  Vec2 ref_ = Vec2::Zero(), p_ref_ = Vec2::Zero();
  long t_ = 0;          // readings in the reference
  double model_ = 0.0;  // D: the model-error share of the reference's bound
  double S_ = 1.0;      // Σ w_k², the reference's Gaussian variance over σ²
};

}  // namespace flockbox
