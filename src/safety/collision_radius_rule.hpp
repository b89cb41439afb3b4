#pragma once
// When does μ_ij > d_r keep disks of radius ρ apart? For a field with −A·I ≤ ∇²J (A = Lipschitz
// constant of ∇J, SignalField::curvature_upper), μ_ij ≤ A d_ij (docs/math.md). Touching means d_ij ≤ 2ρ,
// hence μ_ij ≤ 2ρA. So μ_ij > d_r excludes contact whenever d_r ≥ 2ρA (quadratic field: A = 2λ_max(H),
// i.e. d_r ≥ 4ρλ_max(H)). The rule is sufficient, not necessary (it is tight only along the
// eigenvector of λ_max).
#include <string>

namespace flockbox {

struct RadiusRuleCheck {
  bool holds = false;
  double required_d_r = 0.0;  ///< 2 ρ A
  std::string message;        ///< human-readable numbers, for the scenario loader's report
};

/// d_r (gradient units), radius ρ (m), curvature_upper A (gradient units per m). Throws
/// std::invalid_argument on negative or non-finite input.
RadiusRuleCheck check_radius_rule(double d_r, double radius, double curvature_upper);

}  // namespace flockbox
