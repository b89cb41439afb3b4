#include "safety/braking_envelope.hpp"

#include <sstream>
#include <stdexcept>

namespace flockbox {

BrakingEnvelope::BrakingEnvelope(double brake, double dt) : b_(brake), dt_(dt) {
  if (!(b_ > 0.0) || !std::isfinite(b_) || !(dt_ > 0.0) || !std::isfinite(dt_)) {
    std::ostringstream os;
    os << "BrakingEnvelope: need finite brake > 0 and dt > 0, got brake=" << b_ << " dt=" << dt_;
    throw std::invalid_argument(os.str());
  }
}

}  // namespace flockbox
