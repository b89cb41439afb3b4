#include "safety/off_filter.hpp"

#include <algorithm>

namespace flockbox {

OffFilter::OffFilter(const SafetyParams& params)
    : k_a_(params.k_a), zcbf_{params.r, params.d_r, params.epsilon} {}

void OffFilter::filter(const AgentSafetyInput& in, FilterResult& out) {
  const LocalView& view = in.view;
  out.a = k_a_ * (in.v_nom - view.self.v);
  out.omega = in.omega_nom;
  out.neighbors.clear();
  double min_h = view.neighbors.empty() ? 0.0 : 1e300;
  for (const NeighborMessage& msg : view.neighbors) {
    const ZcbfTerms z = inter_agent_zcbf(view.self, msg, zcbf_);
    NeighborSafetyTerms t;
    t.id = msg.id;
    t.h = z.h;
    t.lf = z.Lf;
    t.lg_a = z.Lg_a;
    t.lg_w = z.Lg_omega;
    t.mu = z.mu;
    out.neighbors.push_back(t);
    min_h = std::min(min_h, z.h);
  }
  out.min_h = min_h;
}

std::unique_ptr<SafetyFilter> make_off_safety_filter(const SafetyFilterDef& def) {
  return std::make_unique<OffFilter>(def.params);
}

}  // namespace flockbox
