#pragma once
// One run of a scenario. step() reads as the paper's loop:
//   sense → graph → nominal law → safety filter → actuate → physics (b2World::Step) → record.
// The scenario (constant model) is separate from SimData (mutable, current step) and RunStats.
#include <functional>
#include <memory>

#include "scenario/scenario.hpp"
#include "sim/run_stats.hpp"
#include "sim/sim_data.hpp"

namespace flockbox {

class SignalField;
class World;
struct ObstacleStageStats;

class Simulation {
 public:
  /// Builds the Box2D world and the field; throws ScenarioError on an invalid model.
  explicit Simulation(const Scenario& scenario);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Advances one step of dt. After it, data() describes step k = (steps done − 1): its state at
  /// the start of the step and the commands applied during it.
  void step();
  bool done() const;

  const Scenario& scenario() const { return scenario_; }
  const SimData& data() const { return data_; }
  const RunStats& stats() const { return stats_; }
  RunStats& mutable_stats() { return stats_; }
  const SignalField& field() const;
  const World& world() const;
  long steps_done() const { return steps_done_; }
  /// Obstacle-safety counters; null unless safety.obstacles is on with a filter.
  const ObstacleStageStats* obstacle_stats() const;

 private:
  struct Impl;
  void sense();
  void build_graph();
  void nominal();
  void filter();
  void actuate();
  void physics();
  void record();

  Scenario scenario_;
  SimData data_;
  RunStats stats_;
  long steps_done_ = 0;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flockbox
