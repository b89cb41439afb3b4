#include "sim/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>

#include "control/implicit_speed.hpp"
#include "control/leader_law.hpp"
#include "control/orientation_based_law.hpp"
#include "control/orientation_free_law.hpp"
#include "field/gradient_sensor.hpp"
#include "graph/graph_analysis.hpp"
#include "graph/proximity_graph.hpp"
#include "safety/safety_stage.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/scenario_error.hpp"
#include "sim/obstacle_sensing.hpp"
#include "sim/safety_params.hpp"
#include "world/world.hpp"

namespace flockbox {

struct Simulation::Impl {
  std::unique_ptr<SignalField> field;
  std::unique_ptr<GradientSensor> sensor;
  std::unique_ptr<World> world;
  ProximityGraphBuilder graph_builder;
  Adjacency adj;
  std::vector<Edge> prev_edges;
  std::vector<Edge> initial_edges;
  EdgeDiff diff;
  std::vector<Vec2> grad_points;                   // (n) measured ∇J at centres
  std::vector<OwnMeasurement> selves;              // (n)
  std::vector<std::vector<NeighborMessage>> msgs;  // (n x N_i)
  std::vector<NominalCommand> nominal;             // (n)
  std::vector<double> v_iter;                      // (n) fixed-point speeds
  std::vector<int> coef_offsets;                   // (n+1) rows of the affine speed map
  std::vector<double> coef, coef_b;                // (Σ N_i), (n)
  std::unique_ptr<SafetyStage> safety;             // the filter, its per-agent memory, the obstacle rows
  SafetyOutput safety_out;
  std::vector<SafetyNominal> safety_nominal;       // (n)
  std::vector<Vec2> positions;                     // (n)
  std::vector<std::vector<SensedObstacle>> sensed; // (n) when the stage senses obstacles
  ObstacleSensing sensing;
  long qp_sample_stride = 1;
  long qp_sample_counter = 0;
};

Simulation::Simulation(const Scenario& scenario) : scenario_(scenario), impl_(std::make_unique<Impl>()) {
  const Scenario& s = scenario_;
  auto& m = *impl_;
  m.field = make_field(s.field);
  m.sensor = std::make_unique<GradientSensor>(*m.field, s.noise_std, s.noise_seed);

  WorldDef wd = DefaultWorldDef();
  wd.mode = s.actuation;
  wd.friction = s.friction;
  wd.restitution = s.restitution;
  wd.torque_gain = s.torque_gain;
  wd.max_force_accel = std::max({10.0, -s.safety.a_min * 1.01, s.safety.a_max * 1.01});
  std::vector<AgentBodyDef> bodies;
  for (const auto& st : s.initial) {
    AgentBodyDef b = DefaultAgentBodyDef();
    b.position = st.p;
    b.theta = st.theta;
    b.radius = s.radius;
    b.density = s.density;
    b.v0 = st.v;
    bodies.push_back(b);
  }
  try {
    m.world = std::make_unique<World>(wd, bodies, s.obstacles, s.arena);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.source_file + ": world: " + e.what());
  }

  try {
    m.safety = std::make_unique<SafetyStage>(safety_stage_def_of(s, m.field->curvature_upper(), m.field->curvature_lower()));
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.source_file + ": safety: " + e.what());
  }

  const int n = s.n;
  data_.agents.resize(n);
  m.grad_points.resize(n);
  m.selves.resize(n);
  m.msgs.resize(n);
  m.nominal.resize(n);
  m.v_iter.assign(n, 0.0);
  m.safety_nominal.resize(n);
  m.positions.resize(n);
  if (m.safety->senses_obstacles()) m.sensed.resize(n);
  // Keep about 200k QP timing samples whatever the run length.
  m.qp_sample_stride = std::max<long>(1, static_cast<long>(n) * s.steps / 200000);
}

Simulation::~Simulation() = default;

const SignalField& Simulation::field() const { return *impl_->field; }
const World& Simulation::world() const { return *impl_->world; }
const ObstacleStageStats* Simulation::obstacle_stats() const { return impl_->safety->obstacle_stats(); }
bool Simulation::done() const { return steps_done_ >= scenario_.steps; }

void Simulation::step() {
  sense();
  build_graph();
  nominal();
  filter();
  actuate();
  physics();
  record();
}

// Stage 1: read the bodies back and measure ∇J (and ∇²J) at the centre and the offset point.
void Simulation::sense() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  data_.step = steps_done_;
  data_.t = static_cast<double>(steps_done_) * s.dt;
  for (int i = 0; i < s.n; ++i) {
    const AgentKinematics k = m.world->agent(i);
    AgentData& a = data_.agents[i];
    a.p = k.position;
    a.theta = k.theta;
    a.v = k.v;
    a.omega = k.omega;
    a.grad = m.sensor->gradient(a.p);
    m.grad_points[i] = a.grad;
    OwnMeasurement& o = m.selves[i];
    o.id = i;
    o.grad = a.grad;
    o.hess = m.sensor->hessian(a.p);
    o.theta = a.theta;
    o.v = a.v;
    o.is_leader = (i == s.leader);
    if (s.law == FlockingLaw::kOrientationFree) {
      const Vec2 off = a.p + s.d_o * heading(a.theta);
      o.grad_offset = m.sensor->gradient(off);
      o.hess_offset = m.sensor->hessian(off);
    } else {
      o.grad_offset = o.grad;
      o.hess_offset = o.hess;
    }
  }
}

// Stage 2: neighbours in gradient space (μ_ij < r), or the static complete graph.
void Simulation::build_graph() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  if (s.graph == GraphMode::kComplete) {
    complete_graph_edges(s.n, data_.edges);
  } else {
    m.graph_builder.build(m.grad_points, s.r, data_.edges);
    if (s.comm == CommModel::kLineOfSight) {
      std::erase_if(data_.edges, [&](const Edge& e) {
        return !m.world->line_of_sight(data_.agents[e.i].p, data_.agents[e.j].p);
      });
    }
  }
  build_adjacency(s.n, data_.edges, m.adj);
  const Connectivity c = analyze_connectivity(s.n, data_.edges);
  data_.connected = c.connected;
  data_.components = c.components;
  if (steps_done_ == 0) {
    m.initial_edges = data_.edges;
    data_.edges_appeared = data_.edges_broken = 0;
  } else {
    diff_edges(m.prev_edges, data_.edges, m.diff);
    data_.edges_appeared = static_cast<int>(m.diff.appeared.size());
    data_.edges_broken = static_cast<int>(m.diff.broken.size());
    for (const Edge& e : m.diff.broken)
      if (std::binary_search(m.initial_edges.begin(), m.initial_edges.end(), e)) ++stats_.initial_edges_broken;
  }
  m.prev_edges = data_.edges;

  // Messages: each neighbour's broadcast plus the relative position i measures.
  for (int i = 0; i < s.n; ++i) {
    auto& box = m.msgs[i];
    box.clear();
    for (int j : m.adj.of(i)) {
      NeighborMessage msg;
      msg.id = j;
      msg.grad = m.selves[j].grad;
      msg.hess = m.selves[j].hess;
      msg.v = m.selves[j].v;
      msg.theta = m.selves[j].theta;
      msg.rel_pos = data_.agents[j].p - data_.agents[i].p;
      msg.is_leader = (j == s.leader);
      box.push_back(msg);
    }
    data_.agents[i].n_neighbors = static_cast<int>(box.size());
  }
}

// Stage 3: the paper's nominal laws. Filter off: the kinematic setting, so the followers' speeds
// solve the implicit system by the distributed fixed point (Remark remark:contraction_mapping).
// Filter on: v is a state and neighbours' current v_k are used (math.md).
void Simulation::nominal() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  const LeaderGains lg{s.k_v, s.k_omega};
  const OrientationFreeGains ofg{s.K_f, s.d_star, s.d_o};
  const OrientationBasedGains obg{s.k_fv, s.k_fomega, s.d_star};
  auto law = [&](int i, const LocalView& view) -> NominalCommand {
    if (i == s.leader) return leader_law(view.self, lg);
    return s.law == FlockingLaw::kOrientationFree ? orientation_free_law(view, ofg) : orientation_based_law(view, obg);
  };
  if (m.safety->kinematic()) {
    for (int i = 0; i < s.n; ++i) m.v_iter[i] = steps_done_ == 0 ? m.selves[i].v : data_.agents[i].v_nom;
    // Both follower laws are affine in the neighbours' speeds, v_i = b_i + Σ_k c_ik v_k. Each agent
    // extracts its own row from N_i + 1 evaluations of its law (local data only), then the
    // distributed Jacobi iteration of the Remark runs on these rows: the same iterates as
    // re-evaluating the law every sweep, without its trigonometry.
    m.coef_offsets.assign(static_cast<size_t>(s.n) + 1, 0);
    for (int i = 0; i < s.n; ++i) m.coef_offsets[i + 1] = m.coef_offsets[i] + static_cast<int>(m.msgs[i].size());
    m.coef.assign(static_cast<size_t>(m.coef_offsets[s.n]), 0.0);
    m.coef_b.assign(static_cast<size_t>(s.n), 0.0);
    for (int i = 0; i < s.n; ++i) {
      auto& box = m.msgs[i];
      for (auto& msg : box) msg.v = 0.0;
      const double b = law(i, LocalView{m.selves[i], box}).v;
      m.coef_b[i] = b;
      if (i == s.leader) continue;  // eq:SS does not use the neighbours' speeds
      for (size_t k = 0; k < box.size(); ++k) {
        box[k].v = 1.0;
        m.coef[static_cast<size_t>(m.coef_offsets[i]) + k] = law(i, LocalView{m.selves[i], box}).v - b;
        box[k].v = 0.0;
      }
    }
    const SpeedSweep sweep = [&](std::span<const double> prev, std::span<double> next) {
      for (int i = 0; i < s.n; ++i) {
        double v = m.coef_b[i];
        const auto& box = m.msgs[i];
        for (size_t k = 0; k < box.size(); ++k) v += m.coef[static_cast<size_t>(m.coef_offsets[i]) + k] * prev[box[k].id];
        next[i] = v;
      }
    };
    const FixedPointResult fp = iterate_fixed_point(m.v_iter, s.implicit_max_iters, s.implicit_tol, sweep);
    data_.fixed_point_iters = fp.iterations;
    data_.fixed_point_residual = fp.residual;
    if (!fp.converged) ++stats_.fixed_point_unconverged;
    // Final commands (and the laws' diagnostics) with the neighbours' solved speeds.
    for (int i = 0; i < s.n; ++i) {
      for (auto& msg : m.msgs[i]) msg.v = m.v_iter[msg.id];
      m.nominal[i] = law(i, LocalView{m.selves[i], m.msgs[i]});
    }
  } else {
    for (int i = 0; i < s.n; ++i) m.nominal[i] = law(i, LocalView{m.selves[i], m.msgs[i]});
    data_.fixed_point_iters = 0;
    data_.fixed_point_residual = 0.0;
  }
  for (int i = 0; i < s.n; ++i) {
    const NominalCommand& c = m.nominal[i];
    AgentData& a = data_.agents[i];
    a.v_nom = c.v;
    a.omega_nom = c.omega;
    a.a_nom = s.k_a * (c.v - a.v);
    a.flock_err = c.flock_err;
    a.e_io = c.e_io;
    a.mu_io = c.mu_io;
    a.mu_i = c.mu_i;
    a.mu_tilde = c.mu_tilde;
    a.e_tilde = c.e_tilde;
    a.no_neighbors = c.no_neighbors;
    Vec2 mean = Vec2::Zero();
    for (const auto& msg : m.msgs[i]) mean += msg.grad;
    a.grad_diff = m.msgs[i].empty() ? Vec2::Zero() : Vec2(mean / static_cast<double>(m.msgs[i].size()) - a.grad);
    if (c.no_neighbors && i != s.leader) ++stats_.no_neighbor_followers;
  }
}

// Stage 4: each agent's own safety filter (QP_framework:leader / follower), local data only; which
// filter it is was decided once, when the SafetyStage was built.
void Simulation::filter() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  data_.directed.clear();
  for (int i = 0; i < s.n; ++i) {
    // One state for every filter: each neighbour's message carries its recorded v (in the kinematic
    // setting nominal() leaves the fixed-point speeds there), so h_ij and h_ji agree.
    for (NeighborMessage& msg : m.msgs[i]) msg.v = m.selves[msg.id].v;
    const AgentData& a = data_.agents[i];
    m.safety_nominal[i] = SafetyNominal{a.v_nom, a.omega_nom};
    m.positions[i] = a.p;
    if (m.safety->senses_obstacles()) m.sensing.sense(*m.world, i, m.safety->sensing_range(), m.sensed[i]);
  }
  const SafetyInput in{m.selves, m.msgs, m.safety_nominal, m.positions, m.sensed};
  if (m.safety->update(in, m.safety_out) == SafetyStatus::kInvalidInput)
    throw std::logic_error("Simulation::filter: safety input sizes do not match n = " + std::to_string(s.n));
  stats_.box_violations += m.safety_out.box_violations;
  for (int i = 0; i < s.n; ++i) {
    AgentData& a = data_.agents[i];
    const FilterResult& fr = m.safety_out.agents[i];
    if (++m.qp_sample_counter % m.qp_sample_stride == 0) stats_.qp_time_us.push_back(m.safety_out.agent_us[i]);
    a.a_cmd = fr.a;
    a.omega_cmd = fr.omega;
    a.qp_status = static_cast<int>(fr.status);
    a.qp_active = fr.active_rows;
    a.qp_iters = fr.iterations;
    a.min_h = fr.min_h;
    stats_.degenerate_speed += fr.degenerate_speed;
    stats_.band_edge += fr.band_edge;
    stats_.coincident += fr.coincident;
    stats_.nan_input += fr.nan_input ? 1 : 0;
    stats_.dt_guard_scaled += fr.dt_guard_scaled ? 1 : 0;
    stats_.infeasible += fr.infeasible ? 1 : 0;
    stats_.band_conflict += fr.band_conflict ? 1 : 0;
    stats_.tentative_edge_steps += fr.tentative;
    for (size_t k = 0; k < m.msgs[i].size(); ++k) {
      const NeighborMessage& msg = m.msgs[i][k];
      EdgeData e;
      e.i = i;
      e.j = msg.id;
      e.mu = (msg.grad - m.selves[i].grad).norm();
      e.d = msg.rel_pos.norm();
      if (k < fr.neighbors.size()) {
        const NeighborSafetyTerms& t = fr.neighbors[k];
        e.h = t.h;
        e.gamma = t.gamma;
        e.lf = t.lf;
        e.lg_a = t.lg_a;
        e.lg_w = t.lg_w;
        e.active = t.active;
      }
      data_.directed.push_back(e);
      stats_.max_gamma = std::max(stats_.max_gamma, e.gamma);
    }
  }
}

// Stage 5: commands to the bodies. Velocity mode: the speed the safety stage chose (v' = v_nom for
// the kinematic "off" filter, v' = v + a dt otherwise). Force mode: force m·a along the heading.
void Simulation::actuate() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  for (int i = 0; i < s.n; ++i) {
    const AgentData& a = data_.agents[i];
    if (s.actuation == ActuationMode::kVelocity) {
      m.world->command_velocity(i, m.safety_out.v_next[i], a.omega_cmd, s.dt);
    } else {
      m.world->command_force(i, a.a_cmd, a.omega_cmd, s.dt);
    }
  }
}

// Stage 6: Box2D resolves contacts and integrates.
void Simulation::physics() { impl_->world->step(scenario_.dt); }

// Stage 7: whole-run metrics (the trace itself is written by the Recorder from data()).
void Simulation::record() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  RunStats& st = stats_;
  ++steps_done_;
  st.steps = steps_done_;
  const AgentData& L = data_.agents[s.leader];
  st.leader_final_distance = (L.p - m.field->source()).norm();
  if (st.time_to_source < 0 && st.leader_final_distance <= s.source_tolerance) st.time_to_source = data_.t;
  double fe = 0.0;
  for (int i = 0; i < s.n; ++i)
    if (i != s.leader) fe = std::max(fe, data_.agents[i].flock_err);
  st.final_flock_error = fe;
  st.max_flock_error = std::max(st.max_flock_error, fe);
  st.edges_broken += data_.edges_broken;
  st.edges_appeared += data_.edges_appeared;
  if (!data_.connected) {
    st.stayed_connected = false;
    ++st.steps_disconnected;
  }
  bool below = false, hneg = false;
  for (const EdgeData& e : data_.directed) {
    st.min_mu = std::min(st.min_mu, e.mu);
    if (e.mu <= s.safety.d_r) below = true;
    if (s.safety.filter != FilterKind::kOff) {
      st.min_h = std::min(st.min_h, e.h);
      if (e.h <= 0) hneg = true;
    }
  }
  if (below) ++st.steps_mu_below_dr;
  if (hneg) ++st.steps_h_nonpositive;
  // Surface gaps: all pairs for small flocks; for large ones, pairs in the graph (a non-neighbour
  // pair has μ ≥ r, so its distance is at least r / A).
  if (s.n <= 300) {
    st.min_gap = std::min(st.min_gap, m.world->min_agent_surface_gap());
  } else {
    for (const Edge& e : data_.edges)
      st.min_gap = std::min(st.min_gap, (data_.agents[e.i].p - data_.agents[e.j].p).norm() - 2 * s.radius);
  }
  if (!s.obstacles.empty() || s.arena.enabled)
    for (int i = 0; i < s.n; ++i) st.min_obstacle_clearance = std::min(st.min_obstacle_clearance, m.world->min_obstacle_clearance(i));
  // Deadlock: everyone nearly still, the leader away from the source, for deadlock_time.
  double vmax = 0;
  for (const auto& a : data_.agents) vmax = std::max(vmax, std::abs(a.v));
  if (vmax < s.deadlock_speed && st.leader_final_distance > s.source_tolerance) {
    if (st.slow_since < 0) st.slow_since = data_.t;
    if (!st.deadlock && data_.t - st.slow_since >= s.deadlock_time) {
      st.deadlock = true;
      st.deadlock_time = data_.t;
    }
  } else {
    st.slow_since = -1;
  }
}

}  // namespace flockbox
