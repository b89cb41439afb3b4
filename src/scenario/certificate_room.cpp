#include "scenario/certificate_room.hpp"

#include "safety/filter_types.hpp"
#include "scenario/key_table.hpp"

namespace flockbox {

GradientNoiseDef assumed_noise(const Scenario& s) {
  const SafetySpec::Flockbox::Robust& b = s.safety.flockbox.robust;
  GradientNoiseDef n = s.sensing;
  n.noise_bound = b.noise_bound.value_or(n.noise_bound);
  n.bias_bound = b.bias_bound.value_or(n.bias_bound);
  n.noise_std = b.noise_std.value_or(n.noise_std);
  return n;
}

double band_margin_of(const Scenario& s) {
  return s.safety.flockbox.margin.value_or(default_band_margin(s.r, s.safety.d_r));
}

std::string CertificateRoom::describe() const {
  return "[" + format_number(lo) + ", " + format_number(hi) + "] (assumption R5 of the robust margins, E = " +
         format_number(E) + ", delta = " + format_number(delta) + ")";
}

CertificateRoom certificate_room(const Scenario& s) {
  CertificateRoom room;
  const SafetySpec& q = s.safety;
  room.E = assumed_noise(s).certified_error(q.flockbox.robust.gaussian_k);
  room.delta = band_margin_of(s);
  room.active = q.traits().filters && room.E > 0.0;
  room.certified = room.active && q.traits().certified && q.flockbox.robust.enabled;
  room.lo = q.d_r + room.delta + 4.0 * room.E;
  room.hi = s.r - room.delta - 8.0 * room.E;
  return room;
}

}  // namespace flockbox
