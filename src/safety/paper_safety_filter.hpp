#pragma once
// The "paper" filter behind the SafetyFilter interface: PaperFilter (paper_filter.hpp) with the
// obstacle rows of the guard, if any, appended to the agent's QP.
#include "safety/paper_filter.hpp"
#include "safety/safety_filter.hpp"

namespace flockbox {

class PaperSafetyFilter final : public SafetyFilter {
 public:
  PaperSafetyFilter(const SafetyParams& params, QpBackend backend) : filter_(params, backend) {}
  void filter(const AgentSafetyInput& in, FilterResult& out) override;
  bool handles_obstacles() const override { return true; }
  bool independent_agents() const override { return true; }  ///< const filter, thread_local QP solver

 private:
  PaperFilter filter_;
};

}  // namespace flockbox
