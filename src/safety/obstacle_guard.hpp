#pragma once
// The obstacle rows of the safety stage (docs/obstacles.md), owned by SafetyStage and lent to the
// filter that handles obstacles (AgentSafetyInput::guard). It never sees Box2D: the sim layer senses
// (World::sense_obstacles, nearest first) and passes SensedObstacle lists in.
//   filter "paper":    one agent–obstacle CBF row per sensed obstacle (nearest max_paper_rows), appended
//                      to the agent's QP (paper_rows);
//   filter "flockbox": the discrete-time obstacle speed cap g(v') ≤ s_o and the sensing cap (cap,
//                      then apply_obstacle_cap; safety/obstacle_rows.hpp).
#include <span>
#include <vector>

#include "safety/cbf_qp_problem.hpp"
#include "safety/filter_types.hpp"
#include "safety/obstacle_rows.hpp"
#include "safety/obstacle_zcbf.hpp"

namespace flockbox {

/// Whole-run counters of the obstacle rows (the simulation copies them into its summary).
struct ObstacleStageStats {
  long calls = 0;              ///< agent-steps processed
  long sensed = 0;             ///< Σ obstacles sensed
  int max_sensed = 0;          ///< most obstacles sensed by one agent in one step
  long paper_rows = 0;         ///< Σ obstacle rows given to the paper filter
  long truncated = 0;          ///< agent-steps with more sensed obstacles than max_paper_rows (farthest dropped)
  long capped = 0;             ///< flockbox: agent-steps where the obstacle interval moved a
  long infeasible = 0;         ///< flockbox: agent-steps with an empty obstacle interval (braked)
  long refiltered = 0;         ///< flockbox: agent-steps re-filtered at ω = 0
  long violated = 0;           ///< agent-steps with some s_o = distance − margin < −slack_tol
  double min_slack = 1e300;    ///< m, min s_o = distance − margin over sensed obstacles (1e300: none sensed)
};

struct ObstacleGuardDef {
  static constexpr int kDefaultMaxPaperRows = 16;
  double margin = 0.05;         ///< m, kept between agent and obstacle surfaces (safety.obstacle_margin)
  double sensing_range = 2.0;   ///< m, R > margin (safety.sensing_range)
  double radius = 0.05;         ///< m, agent radius
  int max_paper_rows = kDefaultMaxPaperRows;  ///< nearest obstacles given a paper row, in [0, kMaxQpRows]
};
inline ObstacleGuardDef DefaultObstacleGuardDef() { return ObstacleGuardDef{}; }

class ObstacleGuard {
 public:
  /// Throws std::invalid_argument (with the numbers) on margin < 0, sensing_range ≤ margin,
  /// max_paper_rows ∉ [0, kMaxQpRows] or cap parameters that validate() rejects.
  ObstacleGuard(const SafetyParams& params, const ObstacleGuardDef& def);

  /// Counts one agent's sensed list in stats() (calls, sensed, violated, min_slack).
  void observe(std::span<const SensedObstacle> sensed);

  /// filter "paper": one CbfRow per sensed obstacle (nearest max_paper_rows). The span points into
  /// this guard and stays valid until the next call; last_terms() holds the rows' ZCBF terms.
  /// `p`, `theta`, `v`: the agent's pose and speed at the start of the step (world frame).
  std::span<const CbfRow> paper_rows(const Vec2& p, double theta, double v, std::span<const SensedObstacle> sensed);

  /// filter "flockbox": the tightest obstacle and sensing cap.
  ObstacleCap cap(std::span<const SensedObstacle> sensed) const { return obstacle_cap(sensed, cap_); }
  /// Projects fr onto the cap (apply_obstacle_cap) and counts capped / infeasible.
  ObstacleClamp apply(double v, const ObstacleCap& cap, FilterResult& fr);
  void count_refiltered() { ++stats_.refiltered; }
  void count_capped() { ++stats_.capped; }  ///< flockbox obstacle half-planes: an obstacle row clipped a_nom

  const ObstacleStageStats& stats() const { return stats_; }
  const std::vector<ObstacleZcbfTerms>& last_terms() const { return terms_; }
  const ObstacleZcbfParams& zcbf_params() const { return zcbf_; }
  const ObstacleCapParams& cap_params() const { return cap_; }
  const SafetyParams& safety_params() const { return params_; }
  double sensing_range() const { return cap_.sensing_range; }
  double agent_radius() const { return radius_; }
  int max_paper_rows() const { return max_paper_rows_; }

 private:
  SafetyParams params_;
  ObstacleZcbfParams zcbf_;
  ObstacleCapParams cap_;
  double radius_ = 0.05;
  int max_paper_rows_ = ObstacleGuardDef::kDefaultMaxPaperRows;
  ObstacleStageStats stats_;
  std::vector<CbfRow> rows_;
  std::vector<ObstacleZcbfTerms> terms_;
};

}  // namespace flockbox
