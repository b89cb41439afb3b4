#pragma once
// The per-edge terms every filter reports for the trace (edges.csv h_ij, lf_ij, lg_a_ij, lg_w_ij) and
// min_h: the paper's ZCBF h_ij (eq:hij) and agent i's share of its Lie derivatives, whatever the filter
// enforces, so that h ≤ 0 means "μ_ij outside (d_r, r)" in every mode.
#include "control/local_view.hpp"
#include "safety/filter_types.hpp"
#include "safety/zcbf.hpp"

namespace flockbox {

/// Fills out.neighbors (one entry per neighbour, view order: id, h, lf, lg_a, lg_w, mu, zcbf_flag) and
/// out.min_h (0 with no neighbours). With `count`, also out.band_edge (h ≤ 0) and out.coincident.
/// derivatives = false: lf, lg_a, lg_w stay 0 (inter_agent_zcbf_barrier; the step is not recorded).
void record_zcbf_terms(const LocalView& view, const ZcbfParams& zp, FilterResult& out, bool count,
                       bool derivatives = true);

}  // namespace flockbox
