#pragma once
// The paper's simulation field: J(p) = −(p−c)ᵀ H (p−c) with H symmetric positive definite.
#include <string>

#include "core/math_types.hpp"
#include "field/signal_field.hpp"

namespace flockbox {

class QuadraticField final : public SignalField {
 public:
  /// H: (2 x 2) symmetric positive definite (signal/m²); c: source (m).
  /// Throws std::invalid_argument if H is not symmetric (relative tolerance 1e-9), not SPD
  /// (message lists the eigenvalues), or H / c are not finite.
  QuadraticField(const Mat2& H, const Vec2& c);

  /// H = R(rotation) diag(λ1, λ2) R(rotation)ᵀ, λ1, λ2 > 0 (signal/m²), rotation in rad.
  static QuadraticField from_axes(double lambda1, double lambda2, double rotation_rad, const Vec2& c);

  double value(const Vec2& p) const override;   ///< −(p−c)ᵀH(p−c)
  Vec2 gradient(const Vec2& p) const override;  ///< −2H(p−c)
  Mat2 hessian(const Vec2& p) const override;   ///< −2H
  double curvature_upper() const override { return 2.0 * lambda_max_; }  ///< A = 2 λ_max(H)
  double curvature_lower() const override { return 2.0 * lambda_min_; }  ///< B = 2 λ_min(H)
  Vec2 source() const override { return c_; }
  std::string describe() const override;

  const Mat2& H() const { return H_; }

 private:
  Mat2 H_;  // symmetrised copy of the input
  Vec2 c_;
  double lambda_min_;
  double lambda_max_;
};

namespace detail {
/// Validates a (2 x 2) symmetric positive definite matrix and returns its symmetrised copy and
/// eigenvalues (ascending). `who` prefixes the exception message.
Mat2 validated_spd(const Mat2& H, const char* who, double& lambda_min, double& lambda_max);
/// "[[a, b], [c, d]]" with full precision, for messages.
std::string format_mat(const Mat2& M);
std::string format_vec(const Vec2& v);
}  // namespace detail

}  // namespace flockbox
