#pragma once
// Obstacle stage of the step (docs/obstacles.md), called from Simulation::filter() for each agent:
// per-agent sensing through World::sense_obstacles (Box2D AABB query + b2Distance, range
// safety.sensing_range): no global obstacle list reaches a filter. Then
//   filter "paper":    one agent–obstacle CBF row per sensed obstacle (nearest max_paper_rows), appended
//                      to the agent's QP (PaperFilter::filter overload with extra rows);
//   filter "flockbox": the discrete-time obstacle speed cap g(v') ≤ s_o and the sensing cap,
//                      applied to the flockbox filter's result by projection (safety/obstacle_rows.hpp).
// Active when safety.obstacles is true and a filter is on (ObstacleStage::wanted).
#include <span>
#include <vector>

#include "control/local_view.hpp"
#include "safety/cbf_qp_problem.hpp"
#include "safety/flockbox_filter.hpp"
#include "safety/filter_types.hpp"
#include "safety/obstacle_rows.hpp"
#include "safety/obstacle_zcbf.hpp"
#include "scenario/scenario.hpp"
#include "sim/sim_data.hpp"
#include "world/world.hpp"

namespace flockbox {

/// Whole-run counters of the stage (the simulation may copy them into its summary).
struct ObstacleStageStats {
  long calls = 0;              ///< agent-steps processed
  long sensed = 0;             ///< Σ obstacles sensed
  int max_sensed = 0;          ///< most obstacles sensed by one agent in one step
  long paper_rows = 0;         ///< Σ obstacle rows given to the paper filter
  long truncated = 0;          ///< agent-steps with more sensed obstacles than max_paper_rows (farthest dropped)
  long capped = 0;             ///< flockbox: agent-steps where the obstacle interval moved a
  long infeasible = 0;         ///< flockbox: agent-steps with an empty obstacle interval (braked)
  long refiltered = 0;         ///< flockbox: agent-steps re-filtered at ω = 0 (filter_flockbox)
  long violated = 0;           ///< agent-steps with some s_o = distance − margin < −slack_tol
  double min_slack = 1e300;    ///< m, min s_o = distance − margin over sensed obstacles (1e300: none sensed)
};

class ObstacleStage {
 public:
  static constexpr int kDefaultMaxPaperRows = 16;

  /// safety.obstacles and safety.filter != off.
  static bool wanted(const Scenario& s);

  /// Reads safety.{obstacle_margin, sensing_range, epsilon, alpha, alpha_gain, gamma_ref, gamma_max,
  /// braking, a_min, a_max, omega_min, omega_max}, dt and agents.radius, deriving b exactly as the
  /// simulation does for the flockbox filter (braking > 0 ? braking : min(−a_min, a_max)).
  /// Throws ScenarioError (one line, key and value) on sensing_range ≤ obstacle_margin or
  /// obstacle_margin < 0, or when max_paper_rows ∉ [0, kMaxQpRows].
  explicit ObstacleStage(const Scenario& s, int max_paper_rows = kDefaultMaxPaperRows);

  /// Obstacles (and arena walls) with surface distance ≤ sensing_range from `agent`, nearest first
  /// (ties by obstacle index). `out` is cleared first. Counted in stats().
  void sense(const World& world, int agent, std::vector<SensedObstacle>& out);

  /// filter "paper": senses and builds one CbfRow per sensed obstacle (nearest max_paper_rows), for
  /// PaperFilter::filter(view, v_nom, ω_nom, rows). `a` gives p, θ, v (the sense stage's read-back).
  /// The span points into this stage and stays valid until the next call.
  std::span<const CbfRow> paper_rows(const World& world, int agent, const AgentData& a);

  /// filter "flockbox": senses, computes the cap and projects fr.a onto the obstacle interval
  /// (apply_obstacle_cap: a clip adds 1 to fr.active_rows; an empty interval brakes, ω = 0,
  /// fr.infeasible). `a.v` is the speed the flockbox filter saw.
  ObstacleCap apply_flockbox_cap(const World& world, int agent, const AgentData& a, FilterResult& fr);

  /// filter "flockbox", the whole step for agent i: FlockboxFilter::filter, then apply_flockbox_cap.
  /// The projection argument needs braking inside the filter's admissible interval at the ω it chose,
  /// which the flockbox filter guarantees for ω = 0 only (its backup: brake, ω = 0). So when the obstacle
  /// interval moves a while ω ≠ 0, the filter is run again from the saved state with ω_nom = 0 and the
  /// cap applied to that result (counted `refiltered`): the command then satisfies both filters' rows.
  FilterResult filter_flockbox(const FlockboxFilter& filter, const LocalView& view, double v_nom, double omega_nom,
                               FlockboxFilterState& state, const World& world, int agent, const AgentData& a);

  const ObstacleStageStats& stats() const { return stats_; }
  /// What the last paper_rows / apply_flockbox_cap call sensed (nearest first) and, for paper_rows,
  /// the ZCBF terms of each row (same order; rows cover the first terms().size() obstacles).
  const std::vector<SensedObstacle>& last_sensed() const { return sensed_; }
  const std::vector<ObstacleZcbfTerms>& last_terms() const { return terms_; }

  const SafetyParams& safety_params() const { return params_; }
  const ObstacleZcbfParams& zcbf_params() const { return zcbf_; }
  const ObstacleCapParams& cap_params() const { return cap_; }
  double sensing_range() const { return cap_.sensing_range; }
  int max_paper_rows() const { return max_paper_rows_; }

 private:
  SafetyParams params_;
  ObstacleZcbfParams zcbf_;
  ObstacleCapParams cap_;
  double radius_ = 0.05;
  int max_paper_rows_ = kDefaultMaxPaperRows;
  double omega_min_ = -3.0, omega_max_ = 3.0;
  ObstacleStageStats stats_;
  std::vector<ObstacleProximity> raw_;
  std::vector<SensedObstacle> sensed_;
  std::vector<CbfRow> rows_;
  std::vector<ObstacleZcbfTerms> terms_;
  FlockboxFilterState saved_;
};

}  // namespace flockbox
