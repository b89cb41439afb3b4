#pragma once
// A gradient sensor on a SignalField. The paper assumes exact gradients (Assumption ass:sensing);
// additive iid Gaussian noise is a flockbox extension, off when noise_std = 0.
#include <cstdint>

#include "core/math_types.hpp"
#include "core/random.hpp"
#include "field/signal_field.hpp"

namespace flockbox {

class GradientSensor {
 public:
  /// field must outlive the sensor. noise_std: per-component std of the gradient noise (signal/m), ≥ 0.
  /// Throws std::invalid_argument for negative or non-finite noise_std.
  GradientSensor(const SignalField& field, double noise_std, std::uint64_t seed);

  /// ∇J(p) + n, n ~ N(0, σ² I) (x then y drawn from the sensor's own stream); exact if σ = 0.
  Vec2 gradient(const Vec2& p);
  /// ∇²J(p), noiseless.
  Mat2 hessian(const Vec2& p) const { return field_->hessian(p); }

  double noise_std() const { return noise_std_; }
  const SignalField& field() const { return *field_; }

 private:
  const SignalField* field_;
  double noise_std_;
  Rng rng_;
};

}  // namespace flockbox
