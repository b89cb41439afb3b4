#include "field/gradient_sensor.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace flockbox {

GradientSensor::GradientSensor(const SignalField& field, double noise_std, std::uint64_t seed)
    : field_(&field), noise_std_(noise_std), rng_(seed) {
  if (!(noise_std >= 0.0) || !std::isfinite(noise_std)) {
    std::ostringstream os;
    os.precision(17);
    os << "GradientSensor: noise_std must be finite and >= 0, got " << noise_std;
    throw std::invalid_argument(os.str());
  }
}

Vec2 GradientSensor::gradient(const Vec2& p) {
  Vec2 g = field_->gradient(p);
  if (noise_std_ > 0.0) {
    const double nx = rng_.normal();
    const double ny = rng_.normal();
    g += noise_std_ * Vec2(nx, ny);
  }
  return g;
}

}  // namespace flockbox
