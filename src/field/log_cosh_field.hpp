#pragma once
// A non-quadratic strongly concave field with bounded Hessian:
//   J(p) = −(p−c)ᵀH(p−c) − β Σ_k s_k log cosh(w_kᵀ(p−c)/s_k).
// Each log-cosh term is convex and even in (p−c), so J stays strongly concave with maximum at c.
#include <span>
#include <string>
#include <vector>

#include "core/math_types.hpp"
#include "field/signal_field.hpp"

namespace flockbox {

/// One ridge term: direction w (signal/m), length scale s > 0 (signal). u = wᵀ(p−c)/s is dimensionless.
struct LogCoshTerm {
  Vec2 w;
  double s;
};

/// log cosh(x) without overflow: |x| + log1p(exp(−2|x|)) − log 2.
double log_cosh(double x);

class LogCoshField final : public SignalField {
 public:
  /// H: (2 x 2) SPD (signal/m²), c: source (m), beta ≥ 0 (dimensionless), terms: (K) ridge terms.
  /// Throws std::invalid_argument for non-SPD H, beta < 0, s_k ≤ 0 or non-finite inputs.
  LogCoshField(const Mat2& H, const Vec2& c, double beta, std::span<const LogCoshTerm> terms);

  double value(const Vec2& p) const override;
  Vec2 gradient(const Vec2& p) const override;  ///< −2H(p−c) − β Σ tanh(u_k) w_k
  Mat2 hessian(const Vec2& p) const override;   ///< −2H − β Σ (1/s_k) sech²(u_k) w_k w_kᵀ
  double curvature_upper() const override { return upper_; }  ///< 2 λ_max(H) + β Σ ‖w_k‖²/s_k
  double curvature_lower() const override { return lower_; }  ///< 2 λ_min(H) (approached far from c)
  Vec2 source() const override { return c_; }
  std::string describe() const override;

  const Mat2& H() const { return H_; }
  double beta() const { return beta_; }
  const std::vector<LogCoshTerm>& terms() const { return terms_; }

 private:
  Mat2 H_;
  Vec2 c_;
  double beta_;
  std::vector<LogCoshTerm> terms_;
  double lower_;
  double upper_;
};

}  // namespace flockbox
