#pragma once
// filter: "off" — the paper's kinematic laws without a filter: the nominal command passes through
// (a = k_a (v_nom − v), ω = ω_nom; velocity actuation sends v' = v_nom) and the ZCBF terms of every
// current neighbour (h_ij, Lf, Lg, μ) are still evaluated, for the trace and the summary.
#include "safety/safety_filter.hpp"
#include "safety/zcbf.hpp"

namespace flockbox {

class OffFilter final : public SafetyFilter {
 public:
  explicit OffFilter(const SafetyParams& params);
  void filter(const AgentSafetyInput& in, FilterResult& out) override;
  bool kinematic() const override { return true; }
  bool independent_agents() const override { return true; }
  bool bounded_inputs() const override { return false; }  ///< the nominal is not clipped to U_adm

 private:
  double k_a_;
  ZcbfParams zcbf_;
};

}  // namespace flockbox
