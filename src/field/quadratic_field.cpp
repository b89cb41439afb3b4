#include "field/quadratic_field.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flockbox {

namespace detail {

std::string format_mat(const Mat2& M) {
  std::ostringstream os;
  os.precision(17);
  os << "[[" << M(0, 0) << ", " << M(0, 1) << "], [" << M(1, 0) << ", " << M(1, 1) << "]]";
  return os.str();
}

std::string format_vec(const Vec2& v) {
  std::ostringstream os;
  os.precision(17);
  os << "[" << v.x() << ", " << v.y() << "]";
  return os.str();
}

Mat2 validated_spd(const Mat2& H, const char* who, double& lambda_min, double& lambda_max) {
  if (!H.allFinite()) throw std::invalid_argument(std::string(who) + ": H must be finite, got " + format_mat(H));
  const double scale = std::max(1.0, H.cwiseAbs().maxCoeff());
  const double asym = std::abs(H(0, 1) - H(1, 0));
  if (asym > 1e-9 * scale) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": H must be symmetric, got " << format_mat(H) << " (|H01 - H10| = " << asym << ")";
    throw std::invalid_argument(os.str());
  }
  Mat2 S = 0.5 * (H + H.transpose());
  // Closed-form eigenvalues of a symmetric 2x2: mean ± radius.
  const double mean = 0.5 * (S(0, 0) + S(1, 1));
  const double radius = std::hypot(0.5 * (S(0, 0) - S(1, 1)), S(0, 1));
  lambda_min = mean - radius;
  lambda_max = mean + radius;
  if (!(lambda_min > 0.0)) {
    std::ostringstream os;
    os.precision(17);
    os << who << ": H must be positive definite, got " << format_mat(H) << " with eigenvalues " << lambda_min
       << " and " << lambda_max;
    throw std::invalid_argument(os.str());
  }
  return S;
}

}  // namespace detail

QuadraticField::QuadraticField(const Mat2& H, const Vec2& c) : c_(c) {
  H_ = detail::validated_spd(H, "QuadraticField", lambda_min_, lambda_max_);
  if (!c.allFinite()) throw std::invalid_argument("QuadraticField: c must be finite, got " + detail::format_vec(c));
}

QuadraticField QuadraticField::from_axes(double lambda1, double lambda2, double rotation_rad, const Vec2& c) {
  if (!(lambda1 > 0.0) || !(lambda2 > 0.0) || !std::isfinite(lambda1) || !std::isfinite(lambda2) ||
      !std::isfinite(rotation_rad)) {
    std::ostringstream os;
    os.precision(17);
    os << "QuadraticField::from_axes: need finite lambda1, lambda2 > 0 and finite rotation, got lambda1 = "
       << lambda1 << ", lambda2 = " << lambda2 << ", rotation = " << rotation_rad;
    throw std::invalid_argument(os.str());
  }
  const double co = std::cos(rotation_rad), si = std::sin(rotation_rad);
  Mat2 R;
  R << co, -si, si, co;
  Mat2 H = R * Eigen::Vector2d(lambda1, lambda2).asDiagonal() * R.transpose();
  H(1, 0) = H(0, 1);  // exact symmetry despite rounding
  return QuadraticField(H, c);
}

double QuadraticField::value(const Vec2& p) const {
  const Vec2 d = p - c_;
  return -d.dot(H_ * d);
}

Vec2 QuadraticField::gradient(const Vec2& p) const { return -2.0 * (H_ * (p - c_)); }

Mat2 QuadraticField::hessian(const Vec2& /*p*/) const { return -2.0 * H_; }

std::string QuadraticField::describe() const {
  return "QuadraticField(H = " + detail::format_mat(H_) + ", c = " + detail::format_vec(c_) + ")";
}

}  // namespace flockbox
