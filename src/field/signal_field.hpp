#pragma once
// A strongly concave signal field J (Assumption ass:J): value, gradient and Hessian at a point.
#include <memory>
#include <string>

#include "core/math_types.hpp"

namespace flockbox {

class SignalField {
 public:
  virtual ~SignalField() = default;
  virtual double value(const Vec2& p) const = 0;      ///< J(p)
  virtual Vec2 gradient(const Vec2& p) const = 0;     ///< ∇J(p) (transposed row)
  virtual Mat2 hessian(const Vec2& p) const = 0;      ///< ∇²J(p), symmetric negative definite
  /// Global bounds −A·I ≤ ∇²J ≤ −B·I (docs/math.md: then B·d ≤ μ ≤ A·d). A is the Lipschitz constant of ∇J.
  virtual double curvature_upper() const = 0;         ///< A  (1/m²·signal)
  virtual double curvature_lower() const = 0;         ///< B > 0
  virtual Vec2 source() const = 0;                    ///< argmax J
  virtual std::string describe() const = 0;
};

}  // namespace flockbox
