#pragma once
// One agent's safety filter behind one interface (docs/safety.md, "The safety stage"). Every filter
// (off, paper, flockbox, si_barrier, dcbf) implements SafetyFilter and is built by name from the
// registry (safety_filter_registry.hpp); SafetyStage (safety_stage.hpp) calls it once per agent and step.
// A filter owns its per-agent memory (sized for SafetyFilterDef::agents at construction).
#include <limits>
#include <memory>
#include <span>

#include "control/local_view.hpp"
#include "safety/cbf_qp_problem.hpp"
#include "safety/filter_types.hpp"
#include "safety/obstacle_rows.hpp"

namespace flockbox {

class ObstacleGuard;

/// What a filter is built from.
struct SafetyFilterDef {
  SafetyParams params = DefaultSafetyParamsDef();
  QpBackend qp = QpBackend::kFast;  ///< backend of the QP-based filters (scenario key safety.qp)
  int agents = 1;                   ///< n: per-agent memory is sized once
};
inline SafetyFilterDef DefaultSafetyFilterDef() { return SafetyFilterDef{}; }

/// What agent `agent` may use this step: its LocalView (own measurement and neighbour messages), its
/// nominal command and, when the stage handles obstacles, what it sensed (nearest first) and the guard
/// that turns them into rows or caps. `guard` is null when obstacles are off.
struct AgentSafetyInput {
  int agent = 0;
  LocalView view;
  double v_nom = 0.0;      ///< m/s
  double omega_nom = 0.0;  ///< rad/s
  Vec2 position = Vec2::Zero();  ///< m, world frame (obstacle rows only)
  std::span<const SensedObstacle> obstacles;
  ObstacleGuard* guard = nullptr;
  /// False: the trace-only terms (the ZCBF's Lf, Lg in FilterResult::neighbors) may be left 0; h, μ and
  /// every decision are unchanged. The simulation clears it on steps no trace row records.
  bool trace_terms = true;
};

/// All of the input finite (own measurement, nominal, position, messages, sensed obstacles).
bool agent_input_finite(const AgentSafetyInput& in);

class SafetyFilter {
 public:
  virtual ~SafetyFilter() = default;

  /// Agent in.agent's command and diagnostics. `out` arrives default-constructed.
  virtual void filter(const AgentSafetyInput& in, FilterResult& out) = 0;

  /// True when the filter passes the nominal speed through (the paper's kinematic setting): the
  /// nominal laws then solve the implicit speeds and velocity actuation sends v' = v_nom. False
  /// (every real filter): v is a state, v' = v + a dt.
  virtual bool kinematic() const { return false; }
  /// True when the commands are promised inside U_adm (box violations are counted against it).
  virtual bool bounded_inputs() const { return true; }
  /// True when the filter uses AgentSafetyInput::obstacles (safety.obstacles is refused otherwise).
  virtual bool handles_obstacles() const { return false; }
  /// True when, without an obstacle guard, filter() for agent i touches only agent i's memory (no shared
  /// scratch, no shared counters): the stage may then run the agents on several threads.
  virtual bool independent_agents() const { return false; }
  /// m/s: the speed every agent may take whatever its neighbours do (flockbox: the formation cap's speed), the
  /// cap of the nominal flow relay; +inf when the filter has none.
  virtual double free_speed() const { return std::numeric_limits<double>::infinity(); }
};

}  // namespace flockbox
