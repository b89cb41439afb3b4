#pragma once
// The safety stage of a step (docs/safety.md, "The safety stage"): built once from the safety
// parameters, it owns the filter (chosen by name from the registry), each agent's filter memory and
// the obstacle rows, and runs every agent's filter on local data only. The simulation calls
// update() once per step and never asks which filter it is.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "control/local_view.hpp"
#include "safety/filter_types.hpp"
#include "safety/obstacle_guard.hpp"
#include "safety/safety_filter.hpp"

namespace flockbox {

struct SafetyStageDef {
  std::string filter = "off";       ///< a registered name (safety_filter_names())
  SafetyFilterDef filter_def = DefaultSafetyFilterDef();
  bool obstacles = false;           ///< obstacle rows on (safety.obstacles); ignored by the "off" filter
  ObstacleGuardDef obstacle = DefaultObstacleGuardDef();
};
inline SafetyStageDef DefaultSafetyStageDef() { return SafetyStageDef{}; }

/// Agent i's nominal command [v_nom, ω_nom].
struct SafetyNominal {
  double v = 0.0;      ///< m/s
  double omega = 0.0;  ///< rad/s
};

/// One step's input, one entry per agent (n = SafetyFilterDef::agents).
struct SafetyInput {
  std::span<const OwnMeasurement> selves;                  ///< (n) own measurements (θ, v, ∇J, ∇²J)
  std::span<const std::vector<NeighborMessage>> messages;  ///< (n) current neighbours' messages
  std::span<const SafetyNominal> nominal;                  ///< (n)
  std::span<const Vec2> positions;                         ///< (n) m, world frame (obstacle rows)
  /// (n) sensed obstacles, nearest first, within sensing_range(); required iff senses_obstacles().
  std::span<const std::vector<SensedObstacle>> obstacles;
  bool trace_terms = true;  ///< AgentSafetyInput::trace_terms for every agent
};

struct SafetyOutput {
  std::vector<FilterResult> agents;  ///< (n) command and diagnostics per agent
  std::vector<double> v_next;        ///< (n) m/s, the speed velocity actuation sends (v_nom or v + a dt)
  std::vector<float> agent_us;       ///< (n) µs, wall time of each agent's filter call
  int box_violations = 0;            ///< agents whose command left U_adm (counted for bounded filters only)
  double seconds = 0.0;              ///< wall time of the whole update
};

enum class SafetyStatus : std::uint8_t {
  kOk = 0,            ///< every agent's filter returned from its regular path
  kFallback = 1,      ///< some agent's filter fell back to its defined brake (nan_input or infeasible set)
  kInvalidInput = 2,  ///< an input span does not have n entries: `out` is left unchanged
};
std::string_view to_string(SafetyStatus s);

class SafetyStage {
 public:
  /// Throws std::invalid_argument: unknown filter name (the message lists the registered names),
  /// bad filter or obstacle parameters, or obstacles on for a filter that does not handle them.
  explicit SafetyStage(const SafetyStageDef& def);
  ~SafetyStage();
  SafetyStage(const SafetyStage&) = delete;
  SafetyStage& operator=(const SafetyStage&) = delete;

  /// Runs every agent's filter. See SafetyStatus for the outcomes.
  SafetyStatus update(const SafetyInput& in, SafetyOutput& out);

  /// The nominal laws run in the kinematic setting (implicit speeds; v' = v_nom): the "off" filter.
  bool kinematic() const { return filter_->kinematic(); }
  /// update() needs SafetyInput::obstacles (sensed within sensing_range()).
  bool senses_obstacles() const { return guard_ != nullptr; }
  double sensing_range() const;
  /// Obstacle counters; null unless senses_obstacles().
  const ObstacleStageStats* obstacle_stats() const { return guard_ ? &guard_->stats() : nullptr; }
  const std::string& filter_name() const { return name_; }
  int agents() const { return n_; }
  const SafetyFilter& filter() const { return *filter_; }
  /// Threads for update() (≥ 1; default 1). Used only when the filter has independent agents and no
  /// obstacle guard (decided at construction); the results are bit-identical for any count.
  void set_threads(int threads) { threads_ = threads < 1 ? 1 : threads; }
  bool parallel() const { return parallel_; }

 private:
  std::string name_;
  int n_ = 0;
  double dt_ = 0.0;
  SafetyParams params_;
  std::unique_ptr<SafetyFilter> filter_;
  std::unique_ptr<ObstacleGuard> guard_;
  bool parallel_ = false;          // independent agents and no guard
  int threads_ = 1;
  std::vector<std::uint8_t> flags_;  // (n) per-agent outcome bits, reduced in agent order after the loop
};

}  // namespace flockbox
