#pragma once
// What the flockbox filter's robust certificate assumes of a scenario (docs/safety.md §Robust margins):
// the noise it is built for, its band margin δ, and assumption R5, the room every initial edge needs.
// One home for these, so the loader (random starts, explicit-start check), the filter's parameters
// (sim/safety_params.cpp) and the summary's truth.certificate agree.
#include <string>

#include "field/gradient_sensor.hpp"
#include "scenario/scenario.hpp"

namespace flockbox {

/// The noise the filter assumes: safety.flockbox.robust's bounds where given, else the declared sensing.* model.
GradientNoiseDef assumed_noise(const Scenario& s);

/// δ: safety.flockbox.margin, auto default_band_margin(r, d_r).
double band_margin_of(const Scenario& s);

/// R5 for a measured μ is [d_r + δ + 2E, r − δ − 6E]. A true μ is within 2E of the measured one, so a true
/// start is certain to meet it in [d_r + δ + 4E, r − δ − 8E]: that is the room here.
struct CertificateRoom {
  bool active = false;  ///< some filter on and E > 0: random starts keep this room
  bool certified = false;  ///< the flockbox filter with robust margins on relies on it (explicit starts are checked)
  double E = 0.0;       ///< ε + β + kσ (signal/m)
  double delta = 0.0;   ///< δ (signal/m)
  double lo = 0.0, hi = 0.0;  ///< a true initial μ must lie in [lo, hi]
  bool contains(double mu) const { return mu >= lo && mu <= hi; }
  /// "[lo, hi] (R5 with E = .., δ = ..)", for messages.
  std::string describe() const;
};
CertificateRoom certificate_room(const Scenario& s);

}  // namespace flockbox
