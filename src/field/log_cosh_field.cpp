#include "field/log_cosh_field.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "field/quadratic_field.hpp"

namespace flockbox {

double log_cosh(double x) {
  const double a = std::abs(x);
  return a + std::log1p(std::exp(-2.0 * a)) - std::numbers::ln2;
}

LogCoshField::LogCoshField(const Mat2& H, const Vec2& c, double beta, std::span<const LogCoshTerm> terms)
    : c_(c), beta_(beta), terms_(terms.begin(), terms.end()) {
  double lmin = 0.0, lmax = 0.0;
  H_ = detail::validated_spd(H, "LogCoshField", lmin, lmax);
  if (!c.allFinite()) throw std::invalid_argument("LogCoshField: c must be finite, got " + detail::format_vec(c));
  if (!(beta >= 0.0) || !std::isfinite(beta)) {
    std::ostringstream os;
    os.precision(17);
    os << "LogCoshField: beta must be finite and >= 0, got " << beta;
    throw std::invalid_argument(os.str());
  }
  double extra = 0.0;
  for (std::size_t k = 0; k < terms_.size(); ++k) {
    const LogCoshTerm& t = terms_[k];
    if (!t.w.allFinite() || !(t.s > 0.0) || !std::isfinite(t.s)) {
      std::ostringstream os;
      os.precision(17);
      os << "LogCoshField: term " << k << " needs finite w and s > 0, got w = " << detail::format_vec(t.w)
         << ", s = " << t.s;
      throw std::invalid_argument(os.str());
    }
    extra += t.w.squaredNorm() / t.s;
  }
  lower_ = 2.0 * lmin;
  upper_ = 2.0 * lmax + beta_ * extra;  // sech² ≤ 1
}

double LogCoshField::value(const Vec2& p) const {
  const Vec2 d = p - c_;
  double j = -d.dot(H_ * d);
  for (const LogCoshTerm& t : terms_) j -= beta_ * t.s * log_cosh(t.w.dot(d) / t.s);
  return j;
}

Vec2 LogCoshField::gradient(const Vec2& p) const {
  const Vec2 d = p - c_;
  Vec2 g = -2.0 * (H_ * d);
  for (const LogCoshTerm& t : terms_) g -= beta_ * std::tanh(t.w.dot(d) / t.s) * t.w;
  return g;
}

Mat2 LogCoshField::hessian(const Vec2& p) const {
  const Vec2 d = p - c_;
  Mat2 h = -2.0 * H_;
  for (const LogCoshTerm& t : terms_) {
    const double sech = 1.0 / std::cosh(t.w.dot(d) / t.s);  // cosh overflow → sech = 0, correct limit
    h -= (beta_ * sech * sech / t.s) * (t.w * t.w.transpose());
  }
  return h;
}

std::string LogCoshField::describe() const {
  std::ostringstream os;
  os.precision(17);
  os << "LogCoshField(H = " << detail::format_mat(H_) << ", c = " << detail::format_vec(c_) << ", beta = " << beta_
     << ", terms = [";
  for (std::size_t k = 0; k < terms_.size(); ++k)
    os << (k ? ", " : "") << "(w = " << detail::format_vec(terms_[k].w) << ", s = " << terms_[k].s << ")";
  os << "])";
  return os.str();
}

}  // namespace flockbox
