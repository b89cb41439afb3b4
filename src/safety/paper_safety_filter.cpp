#include "safety/paper_safety_filter.hpp"

#include "safety/obstacle_guard.hpp"

namespace flockbox {

void PaperSafetyFilter::filter(const AgentSafetyInput& in, FilterResult& out) {
  const std::span<const CbfRow> rows =
      in.guard ? in.guard->paper_rows(in.position, in.view.self.theta, in.view.self.v, in.obstacles)
               : std::span<const CbfRow>{};
  out = filter_.filter(in.view, in.v_nom, in.omega_nom, rows);
}

std::unique_ptr<SafetyFilter> make_paper_safety_filter(const SafetyFilterDef& def) {
  return std::make_unique<PaperSafetyFilter>(def.params, def.qp);
}

}  // namespace flockbox
