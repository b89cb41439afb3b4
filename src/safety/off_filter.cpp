#include "safety/off_filter.hpp"

#include "safety/zcbf_trace.hpp"

namespace flockbox {

OffFilter::OffFilter(const SafetyParams& params)
    : k_a_(params.k_a), zcbf_{params.r, params.d_r, params.epsilon} {}

void OffFilter::filter(const AgentSafetyInput& in, FilterResult& out) {
  const LocalView& view = in.view;
  out.a = k_a_ * (in.v_nom - view.self.v);
  out.omega = in.omega_nom;
  record_zcbf_terms(view, zcbf_, out, false, in.trace_terms);
}

std::unique_ptr<SafetyFilter> make_off_safety_filter(const SafetyFilterDef& def) {
  return std::make_unique<OffFilter>(def.params);
}

}  // namespace flockbox
