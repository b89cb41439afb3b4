#include <algorithm>
#include <cmath>

#include "control/nominal/behaviour.hpp"

namespace flockbox {

const char* combine_name(Combine c) {
  switch (c) {
    case Combine::kReplace: return "replace";
    case Combine::kAdd: return "add";
    case Combine::kCap: return "cap";
    case Combine::kRotate: return "rotate";
    case Combine::kPerturb: return "perturb";
    case Combine::kMessage: return "message";
  }
  return "?";
}

bool pulls(const LivenessOptions& opt, const LivenessAgentState& state, int id) {
  return !opt.initial_edges_only || std::binary_search(state.initial.begin(), state.initial.end(), id);
}

bool planar_velocity(const OwnMeasurement& s, const Vec2& rate, Vec2& q) {
  const double det = s.hess.determinant();
  if (!(std::abs(det) > 1e-14 * s.hess.squaredNorm())) return false;
  q = s.hess.inverse() * rate;
  return q.allFinite();
}

void set_planar(NominalCommand& c, double theta, const Vec2& q, double lookahead) {
  c.v = heading(theta).dot(q);
  c.omega = -heading_perp_cw(theta).dot(q) / lookahead;
}

void add_planar(NominalCommand& c, double theta, const Vec2& q, double lookahead) {
  c.v += heading(theta).dot(q);
  c.omega += -heading_perp_cw(theta).dot(q) / lookahead;
}

Vec2 planar_of(double theta, double v, double omega, double lookahead) {
  return v * heading(theta) - omega * lookahead * heading_perp_cw(theta);
}

}  // namespace flockbox
