#include "field/reading_gate.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flockbox {

double GaussianTail::beyond(double k) { return std::exp(-0.5 * k * k); }

double GaussianTail::k_for_run(double readings, double risk) {
  if (!(readings >= 1.0) || !std::isfinite(readings))
    throw std::invalid_argument("run_risk: the run takes " + std::to_string(readings) + " readings; need >= 1");
  if (!(risk > 0.0 && risk < 1.0)) {
    std::ostringstream os;
    os.precision(17);
    os << "run_risk must be in (0, 1), got " << risk;
    throw std::invalid_argument(os.str());
  }
  return std::sqrt(std::max(0.0, 2.0 * std::log(readings / risk)));
}

double GaussianTail::run_at_most(double readings, double k) { return std::min(1.0, readings * beyond(k)); }

ReadingGate::ReadingGate(const ReadingGateDef& def) : def_(def) {
  std::ostringstream os;
  os.precision(17);
  auto finite_nonneg = [&](const char* name, double x) {
    if (!(x >= 0.0) || !std::isfinite(x)) os << name << " must be finite and >= 0, got " << x << "; ";
  };
  finite_nonneg("bounded", def.bounded);
  finite_nonneg("k", def.k);
  finite_nonneg("rho", def.rho);
  if (!(def.sigma > 0.0) || !std::isfinite(def.sigma)) os << "sigma must be finite and > 0, got " << def.sigma << "; ";
  if (!(def.alpha > 0.0 && def.alpha <= 1.0)) os << "alpha must be in (0, 1], got " << def.alpha << "; ";
  if (!(def.k_ref > 0.0) || !std::isfinite(def.k_ref)) os << "k_ref must be finite and > 0, got " << def.k_ref << "; ";
  if (!os.str().empty()) throw std::invalid_argument("ReadingGate: " + os.str());
}

GateStep ReadingGate::step(const Vec2& reading, const Vec2& p, const Mat2& M) {
  const double E = reading_bound();
  const double ungated_risk = GaussianTail::beyond(def_.k);
  if (t_ == 0) {  // the reference starts as the first reading (weight 1, S = 1)
    t_ = 1;
    ref_ = reading;
    p_ref_ = p;
    model_ = 0.0;
    S_ = 1.0;
    return {reading, GateVerdict::kNotReady, E, ungated_risk};
  }
  const Vec2 dp = p - p_ref_;
  const Vec2 pred = ref_ + M * dp;  // eq. G2
  const double model = model_ + def_.rho * dp.norm();
  // k_t: as high as k_ref, else what leaves a gate of σ; gating pays only while k_t > k (eq. G2, G3).
  const double k_t = std::min(def_.k_ref, (def_.k - 1.0) / std::sqrt(S_));
  const double e_pred = def_.bounded + model + k_t * def_.sigma * std::sqrt(S_);
  const double gate = E - e_pred;  // eq. G3
  GateStep out{reading, GateVerdict::kNotReady, E, ungated_risk};
  if (k_t > def_.k && gate > 0.0) {
    if ((reading - pred).norm() <= gate) out = GateStep{reading, GateVerdict::kAccepted, E, GaussianTail::beyond(k_t)};
    else out = GateStep{pred, GateVerdict::kRejected, e_pred, GaussianTail::beyond(k_t)};
  }
  // eq. G1: every reading enters the reference (accepted or not), so its Gaussian part stays Gaussian.
  const double a = std::max(def_.alpha, 1.0 / static_cast<double>(t_ + 1));
  ref_ = (1.0 - a) * pred + a * reading;
  model_ = (1.0 - a) * model;
  S_ = (1.0 - a) * (1.0 - a) * S_ + a * a;
  p_ref_ = p;
  ++t_;
  return out;
}

}  // namespace flockbox
