#include "field/gradient_sensor.hpp"

#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace flockbox {

Vec2 uniform_in_disk(Rng& rng, double radius) {
  const double rho = radius * std::sqrt(rng.uniform());
  const double phi = 2.0 * std::numbers::pi * rng.uniform();
  return Vec2(rho * std::cos(phi), rho * std::sin(phi));
}

GradientSensor::GradientSensor(const SignalField& field, const GradientNoiseDef& def, int agents)
    : field_(&field), def_(def) {
  std::ostringstream os;
  os.precision(17);
  auto bound = [&](const char* name, double x) {
    if (!(x >= 0.0) || !std::isfinite(x)) os << name << " must be finite and >= 0, got " << x << "; ";
  };
  bound("noise_std", def.noise_std);
  bound("noise_bound", def.noise_bound);
  bound("bias_bound", def.bias_bound);
  bound("hessian_noise", def.hessian_noise);
  if (def.hessian_noise >= 1.0) os << "hessian_noise must be < 1, got " << def.hessian_noise << "; ";
  if (agents < 0) os << "agents must be >= 0, got " << agents << "; ";
  if (!os.str().empty()) throw std::invalid_argument("GradientSensor: " + os.str());
  exact_ = def.noise_std == 0.0 && def.noise_bound == 0.0 && def.bias_bound == 0.0 && def.hessian_noise == 0.0;
  bias_.assign(static_cast<std::size_t>(agents), Vec2::Zero());
  if (exact_) return;
  rng_.reserve(static_cast<std::size_t>(agents));
  for (int i = 0; i < agents; ++i) {
    rng_.emplace_back(splitmix64(def.seed ^ splitmix64(0x5e5e0000ull + static_cast<std::uint64_t>(i))));
    if (def.bias_bound > 0.0) bias_[static_cast<std::size_t>(i)] = uniform_in_disk(rng_.back(), def.bias_bound);
  }
}

Vec2 GradientSensor::gradient(int agent, const Vec2& p) {
  Vec2 g = field_->gradient(p);
  if (exact_) return g;
  Rng& rng = rng_[static_cast<std::size_t>(agent)];
  g += bias_[static_cast<std::size_t>(agent)];
  if (def_.noise_bound > 0.0) g += uniform_in_disk(rng, def_.noise_bound);
  if (def_.noise_std > 0.0) {
    const double nx = rng.normal();
    const double ny = rng.normal();
    g += def_.noise_std * Vec2(nx, ny);
  }
  return g;
}

Mat2 GradientSensor::hessian(int agent, const Vec2& p) {
  Mat2 H = field_->hessian(p);
  if (!(def_.hessian_noise > 0.0)) return H;
  Rng& rng = rng_[static_cast<std::size_t>(agent)];
  // A symmetric direction S with ‖S‖₂ ≤ 1, scaled by η‖H‖₂.
  Mat2 S;
  const double a = rng.uniform(-1.0, 1.0), b = rng.uniform(-1.0, 1.0), c = rng.uniform(-1.0, 1.0);
  S << a, b, b, c;
  const double s_norm = 0.5 * std::abs(a + c) + std::sqrt(0.25 * (a - c) * (a - c) + b * b);
  if (s_norm > 1.0) S /= s_norm;
  const double h_norm = 0.5 * std::abs(H(0, 0) + H(1, 1)) +
                        std::sqrt(0.25 * (H(0, 0) - H(1, 1)) * (H(0, 0) - H(1, 1)) + 0.25 * (H(0, 1) + H(1, 0)) * (H(0, 1) + H(1, 0)));
  return H + def_.hessian_noise * h_norm * S;
}

}  // namespace flockbox
