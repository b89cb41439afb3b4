#pragma once
// Gradient sensors on a SignalField, one per agent. The paper assumes exact gradients (Assumption
// ass:sensing); the noise models are flockbox extensions, all off by default (then readings are exact).
//   Gaussian   n ~ N(0, σ² I) per reading (unbounded; certified only at a confidence, ε = kσ)
//   bounded    n uniform in the disk of radius ε per reading
//   bias       one constant b per agent, uniform in the disk of radius β (a calibration error)
//   Hessian    ∇²J + ΔH per reading, ΔH symmetric with ‖ΔH‖₂ ≤ η‖∇²J‖₂
// Every reading of agent i is ∇J(p) + b_i + n, ‖b_i + n‖ ≤ ε + β for the bounded models.
#include <cstdint>
#include <optional>
#include <vector>

#include "core/math_types.hpp"
#include "core/random.hpp"
#include "field/signal_field.hpp"

namespace flockbox {

struct GradientNoiseDef {
  double noise_std = 0.0;      ///< σ (signal/m), per component, iid per reading
  double noise_bound = 0.0;    ///< ε (signal/m), uniform in the disk, iid per reading
  double bias_bound = 0.0;     ///< β (signal/m), one bias per agent, uniform in the disk
  double hessian_noise = 0.0;  ///< η (dimensionless, < 1): relative Hessian error bound
  std::uint64_t seed = 7;      ///< the agents' streams derive from it (splitmix64 per agent)
  bool gate = false;           ///< readings gated against the agent's own prediction (field/reading_gate.hpp)
  std::optional<double> run_risk;  ///< per-run risk: sets gaussian_k by the union bound (eq. T2); unset: k as given

  /// E = ε + β + kσ: the bound every reading obeys (Gaussian noise at confidence kσ); the robust margins'
  /// one formula (docs/safety.md §Robust margins, R2).
  double certified_error(double gaussian_k) const { return noise_bound + bias_bound + gaussian_k * noise_std; }
};

/// All models off (exact readings), seed 7.
inline GradientNoiseDef DefaultGradientNoiseDef() { return GradientNoiseDef{}; }

class GradientSensor {
 public:
  /// field must outlive the sensor; `agents` streams (one per agent: readings of different agents may be
  /// taken on different threads). Throws std::invalid_argument for a negative or non-finite bound, η ≥ 1
  /// or agents < 0, naming the value.
  GradientSensor(const SignalField& field, const GradientNoiseDef& def, int agents);

  /// Agent `agent`'s reading of ∇J(p): exact when every model is off (no draw is made then).
  Vec2 gradient(int agent, const Vec2& p);
  /// Agent `agent`'s reading of ∇²J(p): exact unless hessian_noise > 0.
  Mat2 hessian(int agent, const Vec2& p);

  /// True if every reading is exact (all models off).
  bool exact() const { return exact_; }
  /// The certified bound ‖reading − ∇J‖ ≤ ε + β of the bounded models (σ not included).
  double bounded_error() const { return def_.noise_bound + def_.bias_bound; }
  const GradientNoiseDef& def() const { return def_; }
  const SignalField& field() const { return *field_; }
  const Vec2& bias(int agent) const { return bias_[static_cast<std::size_t>(agent)]; }

 private:
  const SignalField* field_;
  GradientNoiseDef def_;
  bool exact_ = true;
  std::vector<Rng> rng_;   // (agents)
  std::vector<Vec2> bias_; // (agents)
};

/// A point uniform in the disk of radius `radius` (two draws, rejection-free: radius·√u, angle 2πu').
Vec2 uniform_in_disk(Rng& rng, double radius);

}  // namespace flockbox
