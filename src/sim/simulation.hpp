#pragma once
// One run of a scenario. step() reads as the paper's loop:
//   sense → graph → nominal law → safety filter → actuate → physics (b2World::Step) → record.
// The scenario (constant model) is separate from SimData (mutable, current step) and RunStats.
#include <functional>
#include <memory>
#include <span>

#include "control/local_view.hpp"
#include "scenario/scenario.hpp"
#include "sim/run_stats.hpp"
#include "sim/truth_monitor.hpp"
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
  /// The run judged on the true state (noise-free ∇J at the true positions; sim/truth_monitor.hpp).
  const TruthStats& truth() const;
  /// Radio counters: messages that reached their arrival step, and of them delivered (0, 0 when ideal).
  long messages_offered() const;
  long messages_delivered() const;
  /// The last step's own measurements (n; measured ∇J, ∇²J, θ, v as sensed at its start) and each agent's
  /// neighbour messages as its filter received them (n x N_i). Read-only views for the Python API.
  const std::vector<OwnMeasurement>& measurements() const;
  const std::vector<std::vector<NeighborMessage>>& messages() const;

  /// A user's controller in place of the paper's nominal laws (the Python API): called in every step
  /// after the laws, with the step's data and v_omega (n x 2, row-major) pre-filled with the laws'
  /// (v_nom m/s, ω_nom rad/s); what it writes there is the nominal command the safety filter (if any)
  /// then filters. An empty function restores the paper's laws.
  using NominalOverride = std::function<void(const SimData& data, std::span<double> v_omega)>;
  void set_nominal_override(NominalOverride f) { nominal_override_ = std::move(f); }

  /// CPU time of each stage (s, the calling thread's CLOCK_THREAD_CPUTIME_ID), summed over the steps
  /// taken while timing is on (bench/bench_step.cpp). `safety_update` is the part of `filter` spent in
  /// the safety filters themselves (SafetyStage::update); the rest of `filter` is bookkeeping.
  struct StageTimes {
    double sense = 0, graph = 0, nominal = 0, filter = 0, safety_update = 0, actuate = 0, physics = 0, record = 0;
    long steps = 0;
  };
  void set_stage_timing(bool on) { stage_timing_ = on; }

  /// Threads for the per-agent stages (sense, messages, nominal, filter; ≥ 1, default 1). The trace is
  /// bit-identical for any count: each agent's work runs on one thread and reductions run in agent order.
  /// Sensing stays on one thread with obstacle sensing (shared scratch); noise streams are per agent.
  void set_threads(int threads);
  int threads() const { return threads_; }

  /// Which steps fill the trace-only terms of data().directed (lf, lg_a, lg_w: the ZCBF's Lie derivatives
  /// the filters report): every `every`-th step and the last one (the trace rows' rule, record_every);
  /// 0: none (no trace). Default 1: every step. h, μ, the summary and every decision are unchanged.
  void set_trace_terms_every(int every) { trace_terms_every_ = every; }
  const StageTimes& stage_times() const { return stage_times_; }
  void reset_stage_times() { stage_times_ = StageTimes{}; }

 private:
  struct Impl;
  void sense();
  void build_graph();
  void nominal();
  void override_nominal();
  void filter();
  void actuate();
  void physics();
  void record();

  Scenario scenario_;
  SimData data_;
  RunStats stats_;
  long steps_done_ = 0;
  NominalOverride nominal_override_;
  std::vector<double> override_buf_;  // (n x 2)
  bool stage_timing_ = false;
  int threads_ = 1;
  int trace_terms_every_ = 1;
  StageTimes stage_times_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace flockbox
