#include "safety/zcbf_trace.hpp"

#include <algorithm>
#include <limits>

namespace flockbox {

void record_zcbf_terms(const LocalView& view, const ZcbfParams& zp, FilterResult& out, bool count, bool derivatives) {
  out.neighbors.resize(view.neighbors.size());
  out.min_h = view.neighbors.empty() ? 0.0 : std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < view.neighbors.size(); ++k) {
    const ZcbfTerms z = derivatives ? inter_agent_zcbf(view.self, view.neighbors[k], zp)
                                    : inter_agent_zcbf_barrier(view.self, view.neighbors[k], zp);
    NeighborSafetyTerms& t = out.neighbors[k];
    t = NeighborSafetyTerms{};
    t.id = view.neighbors[k].id;
    t.h = z.h;
    t.lf = z.Lf;
    t.lg_a = z.Lg_a;
    t.lg_w = z.Lg_omega;
    t.mu = z.mu;
    t.zcbf_flag = z.flag;
    out.min_h = std::min(out.min_h, z.h);
    if (count) {
      if (z.flag & (kZcbfCoincident | kZcbfMuZero)) ++out.coincident;
      if (z.h <= 0.0) ++out.band_edge;
    }
  }
}

}  // namespace flockbox
