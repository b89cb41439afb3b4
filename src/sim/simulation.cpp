#include "sim/simulation.hpp"

#include "scenario/certificate_room.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <stdexcept>
#include <string>

#include "control/implicit_speed.hpp"
#include "control/leader_law.hpp"
#include "control/liveness_nominal.hpp"
#include "control/orientation_based_law.hpp"
#include "control/orientation_free_law.hpp"
#include "core/parallel_for.hpp"
#include "field/gradient_sensor.hpp"
#include "field/reading_gate.hpp"
#include "graph/graph_analysis.hpp"
#include "graph/proximity_graph.hpp"
#include "safety/safety_stage.hpp"
#include "safety/zcbf.hpp"
#include "scenario/field_factory.hpp"
#include "scenario/scenario_error.hpp"
#include "sim/band_exits.hpp"
#include "sim/obstacle_sensing.hpp"
#include "sim/comm_channel.hpp"
#include "sim/safety_params.hpp"
#include "sim/truth_monitor.hpp"
#include "sim/world_line_of_sight.hpp"
#include "world/world.hpp"

namespace flockbox {
namespace {
// flockbox mode's nominal additions, or null when all are off.
std::unique_ptr<LivenessExtension> make_liveness_extension(const Scenario& s, const SafetyParams& p, double flow_speed) {
  LivenessOptions o = s.safety.liveness;
  if (!o.band_restoring && !o.leader_pacing && !o.deadlock_escape && !o.flock_spacing && !o.obstacle_detour &&
      !o.leader_newton && !o.boundary_following && !o.right_of_way && !o.trail_following)
    return nullptr;
  o.initial_edges_only = s.safety.flockbox.protect_initial_only;  // the filter's choice, followed by the nominal
  return std::make_unique<LivenessExtension>(o, LivenessBand{p.r, p.d_r, p.band_margin, p.dt, s.d_star, flow_speed}, s.n);
}

// parallel_for grains (agents per thread below which a stage stays on one thread), from bench_step's
// per-agent stage costs: sensing ≈ 0.07 µs, messages ≈ 0.4 µs, the laws 0.2–3 µs per agent.
constexpr int kSenseGrain = 1024;
constexpr int kMessageGrain = 512;
constexpr int kLawGrain = 128;

void copy_liveness_counters(const LivenessCounters& c, RunStats& st) {
  st.deadlocks_detected = c.deadlocks_detected;
  st.deadlocks_resolved = c.deadlocks_resolved;
  st.escape_steps = c.escape_steps;
  st.restore_steps = c.restore_steps;
  st.paced_steps = c.paced_steps;
  st.spacing_steps = c.spacing_steps;
  st.detour_steps = c.detour_steps;
  st.follow_steps = c.follow_steps;
  st.boundary_hits = c.boundary_hits;
  st.yield_steps = c.yield_steps;
  st.trail_steps = c.trail_steps;
  st.routed_pulls = c.routed_pulls;
  st.backtracks = c.backtracks;
  st.backtrack_steps = c.backtrack_steps;
}
}  // namespace

struct Simulation::Impl {
  std::unique_ptr<SignalField> field;
  std::unique_ptr<GradientSensor> sensor;
  std::unique_ptr<CommChannel> radio;              // messages: delay, jitter, loss (ideal: this step's)
  std::vector<Broadcast> sent;                     // (n) this step's broadcasts (non-ideal radio)
  std::vector<std::vector<double>> rx_v;           // (n x N_i) the received speeds (non-ideal radio)
  std::vector<Vec2> true_grad;                     // (n) noise-free ∇J at the true centres
  std::vector<Edge> true_edges;                    // the graph of true_grad
  std::vector<long> outside_bound;                 // (n) readings this step beyond the certified bound
  double certified_error = 0.0;                    // E the readings are judged against (ε + β + kσ)
  std::vector<ReadingGate> gates;                  // sensing.gate: (n) centres, then (n) offset points
  std::vector<signed char> verdicts;               // (2n) this step's GateVerdict, −1 for none
  std::vector<signed char> gated_out;              // (2n) a gated estimate outside E this step
  std::vector<double> gate_risk;                   // (2n) this step's GateStep::risk
  bool gate_exact_model = false;                   // prediction by the measured Hessian (quadratic field)
  Mat2 gate_model = Mat2::Zero();                  // else the curvature model −(A+B)/2 I
  TruthMonitor truth;
  std::unique_ptr<World> world;
  ProximityGraphBuilder graph_builder;
  Adjacency adj;
  std::vector<Edge> prev_edges;
  std::vector<Edge> initial_edges;
  std::vector<char> initial_broke;                 // (initial_edges) broke at least once
  EdgeDiff diff;
  BandExitCounter band_exits;                      // lower/upper exits, every filter mode
  double exit_min_h = 1e300;                       // min h over this step's upper exits (no trace row)
  std::vector<Vec2> grad_points;                   // (n) measured ∇J at centres
  std::vector<OwnMeasurement> selves;              // (n)
  std::vector<std::vector<NeighborMessage>> msgs;  // (n x N_i)
  std::vector<NominalCommand> nominal;             // (n)
  std::vector<double> v_iter;                      // (n) fixed-point speeds
  AffineSpeedRows rows;                            // the affine speed map v = b + C v, one row per agent
  std::vector<double> row_residual;                // (n) |b_i + Σ c_ik v_k − v_i|
  std::unique_ptr<SafetyStage> safety;             // the filter, its per-agent memory, the obstacle rows
  SafetyOutput safety_out;
  std::vector<SafetyNominal> safety_nominal;       // (n)
  std::vector<Vec2> positions;                     // (n)
  std::vector<std::vector<SensedObstacle>> sensed; // (n) when the stage senses obstacles
  ObstacleSensing sensing;
  std::unique_ptr<LivenessExtension> liveness;      // flockbox mode: the nominal's liveness additions
  std::unique_ptr<WorldLineOfSight> sight;         // trail_following's line of sight (null: off)
  ZcbfParams zcbf;                                 // band-exit h of dropped edges (build_graph)
  long qp_sample_stride = 1;
  long qp_sample_counter = 0;
};

Simulation::Simulation(const Scenario& scenario) : scenario_(scenario), impl_(std::make_unique<Impl>()) {
  const Scenario& s = scenario_;
  auto& m = *impl_;
  m.field = make_field(s.field);
  try {
    m.sensor = std::make_unique<GradientSensor>(*m.field, s.sensing, s.n);
    m.radio = std::make_unique<CommChannel>(s.radio, s.n);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.source_file + ": sensing/comm: " + e.what());
  }
  // Readings are judged against the bound the filter assumed (safety.flockbox.robust.*, else the model's).
  m.certified_error = assumed_noise(s).certified_error(s.safety.flockbox.robust.gaussian_k);
  if (s.sensing.gate) {
    // The prediction model and its error per metre ρ (docs/math.md, eq. G2): on a quadratic field the
    // measured Hessian, off by at most ηA; otherwise the curvature model, off by at most (A − B)/2.
    const GradientNoiseDef a = assumed_noise(s);
    const double A = m.field->curvature_upper(), B = m.field->curvature_lower();
    ReadingGateDef g;
    g.bounded = a.noise_bound + a.bias_bound;
    g.sigma = a.noise_std;
    g.k = s.safety.flockbox.robust.gaussian_k;
    m.gate_exact_model = s.field.type == "quadratic";
    g.rho = m.gate_exact_model ? s.sensing.hessian_noise * A : 0.5 * (A - B);
    m.gate_model = -0.5 * (A + B) * Mat2::Identity();
    try {
      m.gates.assign(2 * static_cast<std::size_t>(s.n), ReadingGate(g));
    } catch (const std::invalid_argument& e) {
      throw ScenarioError(s.source_file + ": sensing.gate: " + e.what());
    }
    m.verdicts.assign(2 * static_cast<std::size_t>(s.n), -1);
    m.gated_out.assign(2 * static_cast<std::size_t>(s.n), 0);
    m.gate_risk.assign(2 * static_cast<std::size_t>(s.n), 0.0);
  }

  WorldDef wd = s.world;
  wd.max_force_accel = std::max({10.0, -s.safety.a_min * 1.01, s.safety.a_max * 1.01});
  wd.exact_turn_rate = exact_turn_rate_of(s);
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

  m.zcbf = ZcbfParams{s.r, s.safety.d_r, s.safety.epsilon};
  try {
    m.safety = std::make_unique<SafetyStage>(safety_stage_def_of(s, m.field->curvature_upper(), m.field->curvature_lower()));
    // The liveness additions belong to the flockbox filter's nominal (docs/safety.md).
    if (s.safety.traits().liveness_nominal)
      // The flow's speed cap: what the filter lets any agent do whatever its neighbours do.
      m.liveness = make_liveness_extension(s, safety_params_of(s, m.field->curvature_upper(), m.field->curvature_lower()),
                                           m.safety->filter().free_speed());
    if (m.liveness && (s.safety.liveness.trail_following || s.safety.liveness.routed_pulls))
      m.sight = std::make_unique<WorldLineOfSight>(*m.world, s.radius + std::max(0.0, s.safety.obstacle_margin));
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.source_file + ": safety: " + e.what());
  }

  const int n = s.n;
  data_.agents.resize(n);
  m.grad_points.resize(n);
  m.true_grad.resize(n);
  m.outside_bound.assign(n, 0);
  m.sent.resize(n);
  m.rx_v.resize(n);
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

void Simulation::set_threads(int threads) {
  threads_ = std::max(1, threads);
  impl_->safety->set_threads(threads_);
}

const SignalField& Simulation::field() const { return *impl_->field; }
const World& Simulation::world() const { return *impl_->world; }
const ObstacleStageStats* Simulation::obstacle_stats() const { return impl_->safety->obstacle_stats(); }
bool Simulation::done() const { return steps_done_ >= scenario_.steps; }
const TruthStats& Simulation::truth() const { return impl_->truth.stats(); }
long Simulation::messages_offered() const { return impl_->radio->sent(); }
long Simulation::messages_delivered() const { return impl_->radio->delivered(); }
const std::vector<OwnMeasurement>& Simulation::measurements() const { return impl_->selves; }
const std::vector<std::vector<NeighborMessage>>& Simulation::messages() const { return impl_->msgs; }

// Stage 3b (optional): a user's controller replaces the laws' commands; a_nom follows from v_nom as in nominal().
void Simulation::override_nominal() {
  if (!nominal_override_) return;
  const int n = scenario_.n;
  override_buf_.resize(2 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    override_buf_[2 * i] = data_.agents[i].v_nom;
    override_buf_[2 * i + 1] = data_.agents[i].omega_nom;
  }
  nominal_override_(data_, override_buf_);
  for (int i = 0; i < n; ++i) {
    AgentData& a = data_.agents[i];
    a.v_nom = override_buf_[2 * i];
    a.omega_nom = override_buf_[2 * i + 1];
    a.a_nom = scenario_.k_a * (a.v_nom - a.v);
  }
}

namespace {
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}
}  // namespace

void Simulation::step() {
  // The one step; stage timing only observes it (a no-op lap unless set_stage_timing(true)).
  StageTimes* T = stage_timing_ ? &stage_times_ : nullptr;
  double t = T ? thread_cpu_seconds() : 0.0;
  auto lap = [&](double StageTimes::*acc) {
    if (!T) return;
    const double now = thread_cpu_seconds();
    T->*acc += now - t;
    t = now;
  };
  sense();
  lap(&StageTimes::sense);
  build_graph();
  lap(&StageTimes::graph);
  nominal();
  override_nominal();
  lap(&StageTimes::nominal);
  filter();
  lap(&StageTimes::filter);
  actuate();
  lap(&StageTimes::actuate);
  physics();
  lap(&StageTimes::physics);
  record();
  lap(&StageTimes::record);
  if (T) ++T->steps;
}

// Stage 1: read the bodies back and measure ∇J (and ∇²J) at the centre and the offset point.
void Simulation::sense() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  data_.step = steps_done_;
  data_.t = static_cast<double>(steps_done_) * s.dt;
  const bool senses = m.safety->senses_obstacles();
  // The sensing scratch is shared: those runs sense on one thread (the noise streams are per agent).
  const int threads = senses ? 1 : threads_;
  const bool exact = m.sensor->exact();
  parallel_for(s.n, threads, kSenseGrain, [&](int i) {
    const AgentKinematics k = m.world->agent(i);
    AgentData& a = data_.agents[i];
    a.p = k.position;
    a.theta = k.theta;
    a.v = k.v;
    a.omega = k.omega;
    a.grad = m.sensor->gradient(i, a.p);
    OwnMeasurement& o = m.selves[i];
    o.hess = m.sensor->hessian(i, a.p);
    const bool gated = !m.gates.empty();
    // sensing.gate: the reading against the agent's own prediction; an outlier is replaced by it (eq. G3).
    auto gate = [&](std::size_t slot, Vec2& g, const Vec2& at, const Mat2& hess) {
      const GateStep r = m.gates[slot].step(g, at, m.gate_exact_model ? hess : m.gate_model);
      g = r.estimate;
      m.verdicts[slot] = static_cast<signed char>(r.verdict);
      m.gate_risk[slot] = r.risk;
      m.gated_out[slot] = r.verdict != GateVerdict::kNotReady && (g - m.field->gradient(at)).norm() > m.certified_error;
    };
    if (gated) gate(static_cast<std::size_t>(i), a.grad, a.p, o.hess);
    m.grad_points[i] = a.grad;
    m.true_grad[i] = exact ? a.grad : m.field->gradient(a.p);
    m.outside_bound[i] = (a.grad - m.true_grad[i]).norm() > m.certified_error ? 1 : 0;
    o.id = i;
    o.grad = a.grad;
    o.theta = a.theta;
    o.v = a.v;
    o.is_leader = (i == s.leader);
    if (s.law == FlockingLaw::kOrientationFree) {
      const Vec2 off = a.p + s.d_o * heading(a.theta);
      o.grad_offset = m.sensor->gradient(i, off);
      o.hess_offset = m.sensor->hessian(i, off);
      if (gated) gate(static_cast<std::size_t>(s.n + i), o.grad_offset, off, o.hess_offset);
      // The offset reading is one of the readings the truth block counts: judged like the centre's.
      if (!exact && (o.grad_offset - m.field->gradient(off)).norm() > m.certified_error) ++m.outside_bound[i];
    } else {
      o.grad_offset = o.grad;
      o.hess_offset = o.hess;
    }
    // Obstacles within the sensing range, nearest first (Box2D queries; beyond the paper).
    if (senses) m.sensing.sense(*m.world, i, m.safety->sensing_range(), m.sensed[i]);
  });
}

// Stage 2: neighbours in gradient space (μ_ij < r), or the static complete graph.
void Simulation::build_graph() {
  auto& m = *impl_;
  const Scenario& s = scenario_;
  // Who is in range: the same rule on the measured gradients (the agents' graph) and on the true ones.
  auto graph_of = [&](std::span<const Vec2> grads, std::vector<Edge>& out) {
    if (s.graph == GraphMode::kComplete) {
      complete_graph_edges(s.n, out);
      return;
    }
    m.graph_builder.build(grads, s.r, out);
    if (s.comm == CommModel::kLineOfSight) {
      std::erase_if(out, [&](const Edge& e) { return !m.world->line_of_sight(data_.agents[e.i].p, data_.agents[e.j].p); });
    }
  };
  graph_of(m.grad_points, data_.edges);
  build_adjacency(s.n, data_.edges, m.adj);
  const Connectivity c = analyze_connectivity(s.n, data_.edges);
  data_.connected = c.connected;
  data_.components = c.components;
  // The truth: with exact readings the true graph is the measured one.
  if (m.sensor->exact()) {
    m.truth.update(steps_done_, data_.edges, m.true_grad, c.connected, s.r, s.safety.d_r);
  } else {
    graph_of(m.true_grad, m.true_edges);
    m.truth.update(steps_done_, m.true_edges, m.true_grad, analyze_connectivity(s.n, m.true_edges).connected, s.r,
                   s.safety.d_r);
  }
  long outside = 0;
  for (long k : m.outside_bound) outside += k;
  m.truth.count_readings(s.law == FlockingLaw::kOrientationFree ? 2L * s.n : s.n, outside);
  if (!m.verdicts.empty()) {
    long acc = 0, rej = 0, nr = 0, out = 0;
    double risk = 0.0;
    for (std::size_t k = 0; k < m.verdicts.size(); ++k) {
      signed char& v = m.verdicts[k];
      acc += v == static_cast<signed char>(GateVerdict::kAccepted);
      rej += v == static_cast<signed char>(GateVerdict::kRejected);
      nr += v == static_cast<signed char>(GateVerdict::kNotReady);
      if (v >= 0) out += m.gated_out[k], risk += m.gate_risk[k];
      v = -1;
    }
    m.truth.count_gate(acc, rej, nr, out, risk);
  }
  // This step's broadcast (measured state), and each neighbour's message as i holds it plus the relative
  // position i measures.
  auto message = [&](int i, int j) {
    NeighborMessage msg;
    msg.id = j;
    msg.grad = m.selves[j].grad;
    msg.hess = m.selves[j].hess;
    msg.v = m.selves[j].v;
    msg.theta = m.selves[j].theta;
    msg.rel_pos = data_.agents[j].p - data_.agents[i].p;
    msg.is_leader = (j == s.leader);
    if (m.liveness) {
      msg.flow = m.liveness->flow_broadcast(j);
      msg.hops = m.liveness->hops_broadcast(j);
    }
    return msg;
  };
  const bool ideal = m.radio->ideal();
  if (!ideal) {
    for (int j = 0; j < s.n; ++j) {
      m.sent[j] = Broadcast{m.selves[j].grad, m.selves[j].hess, m.selves[j].v, m.selves[j].theta};
      if (m.liveness) m.sent[j].flow = m.liveness->flow_broadcast(j), m.sent[j].hops = m.liveness->hops_broadcast(j);
    }
    m.radio->broadcast(steps_done_, m.sent);
  }
  auto received = [&](int i, int j) {
    NeighborMessage msg = message(i, j);
    if (ideal) return msg;
    int age = 0;
    if (const Broadcast* b = m.radio->receive(steps_done_, i, j, age)) {
      msg.grad = b->grad;
      msg.hess = b->hess;
      msg.v = b->v;
      msg.theta = b->theta;
      msg.flow = b->flow;
      msg.hops = b->hops;
      msg.age = age;
    } else {  // in range, nothing heard yet: i's own estimate (its filter gives the edge no budget)
      msg.grad = m.selves[i].grad + m.selves[i].hess * msg.rel_pos;
      msg.hess = m.selves[i].hess;
      msg.v = 0.0;
      msg.theta = 0.0;
      msg.flow = Vec2::Zero();
      msg.hops = NeighborMessage::kNoHops;
      msg.age = NeighborMessage::kNever;
    }
    return msg;
  };
  m.exit_min_h = 1e300;
  if (steps_done_ == 0) {
    m.initial_edges = data_.edges;
    m.initial_broke.assign(m.initial_edges.size(), 0);
    data_.edges_appeared = data_.edges_broken = 0;
    m.band_exits.start(data_.edges, m.grad_points, s.safety.d_r, stats_);
  } else {
    diff_edges(m.prev_edges, data_.edges, m.diff);
    data_.edges_appeared = static_cast<int>(m.diff.appeared.size());
    data_.edges_broken = static_cast<int>(m.diff.broken.size());
    for (const Edge& e : m.diff.broken)
      if (const auto it = std::lower_bound(m.initial_edges.begin(), m.initial_edges.end(), e);
          it != m.initial_edges.end() && *it == e) {
        ++stats_.initial_edge_breaks;
        char& once = m.initial_broke[static_cast<std::size_t>(it - m.initial_edges.begin())];
        if (!once) once = 1, ++stats_.initial_edges_broken;
      }
    // An upper exit leaves the graph before any filter or trace row sees it: its h (≤ 0) is taken here.
    const BandExitStep& bx = m.band_exits.update(data_.edges, m.diff.broken, m.grad_points, s.r, s.safety.d_r, stats_);
    for (const Edge& e : bx.upper_edges)
      for (const auto& [a, b] : {std::pair{e.i, e.j}, std::pair{e.j, e.i}})
        m.exit_min_h = std::min(m.exit_min_h, inter_agent_zcbf(m.selves[a], message(a, b), m.zcbf).h);
  }
  m.prev_edges = data_.edges;

  parallel_for(s.n, threads_, kMessageGrain, [&](int i) {
    auto& box = m.msgs[i];
    box.clear();
    for (int j : m.adj.of(i)) box.push_back(received(i, j));
    if (!ideal) {
      m.rx_v[i].clear();
      for (const NeighborMessage& msg : box) m.rx_v[i].push_back(msg.v);
    }
    data_.agents[i].n_neighbors = static_cast<int>(box.size());
  });
}

// Stage 3: the paper's nominal laws. Filter off: the kinematic setting, so the followers' speeds
// solve the implicit system by the distributed fixed point (Remark remark:contraction_mapping).
// Filter on: v is a state and neighbours' current v_k are used (docs/math.md).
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
    // extracts its own row from its law's terms (local data only; same values as probing the law).
    AffineSpeedRows& rows = m.rows;
    rows.offsets.assign(static_cast<size_t>(s.n) + 1, 0);
    for (int i = 0; i < s.n; ++i) rows.offsets[i + 1] = rows.offsets[i] + static_cast<int>(m.msgs[i].size());
    rows.cols.assign(static_cast<size_t>(rows.offsets[s.n]), 0);
    rows.coef.assign(static_cast<size_t>(rows.offsets[s.n]), 0.0);
    rows.b.assign(static_cast<size_t>(s.n), 0.0);
    parallel_for(s.n, threads_, kLawGrain, [&](int i) {
      const auto& box = m.msgs[i];
      const size_t at = static_cast<size_t>(rows.offsets[i]);
      for (size_t k = 0; k < box.size(); ++k) rows.cols[at + k] = box[k].id;
      const std::span<double> coef(rows.coef.data() + at, box.size());
      const LocalView view{m.selves[i], box};
      if (i == s.leader)  // eq:SS does not use the neighbours' speeds
        rows.b[i] = leader_law(view.self, lg).v;
      else
        rows.b[i] = s.law == FlockingLaw::kOrientationFree ? orientation_free_speed_row(view, ofg, coef)
                                                            : orientation_based_speed_row(view, obg, coef);
    });
    // Solved to implicit_tol by sparse LU per component, or by the Remark's distributed Jacobi
    // iteration on the rows (the reference; it stalls at its sweep cap when the contraction is weak).
    if (s.implicit_solver == ImplicitSolverChoice::kDirect) {
      const int anchor[] = {s.leader};
      const DirectSolveResult r = solve_affine_rows_direct(
          rows, anchor, DirectSolveOptions{s.implicit_tol, 1e-10, s.implicit_max_iters}, m.v_iter);
      data_.fixed_point_iters = 0;
      if (r.leaderless_components > 0) ++stats_.implicit_leaderless_steps;
      if (r.singular_components > 0) ++stats_.implicit_singular_steps;
    } else {
      const SpeedSweep sweep = [&](std::span<const double> prev, std::span<double> next) {
        sweep_affine_rows(rows, prev, next);
      };
      data_.fixed_point_iters = iterate_fixed_point(m.v_iter, s.implicit_max_iters, s.implicit_tol, sweep).iterations;
    }
    m.row_residual.resize(static_cast<size_t>(s.n));
    data_.fixed_point_residual = affine_rows_residuals(rows, m.v_iter, m.row_residual);
    for (int i = 0; i < s.n; ++i) data_.agents[i].v_residual = m.row_residual[i];
    stats_.max_fixed_point_residual = std::max(stats_.max_fixed_point_residual, data_.fixed_point_residual);
    if (!(data_.fixed_point_residual <= s.implicit_tol)) ++stats_.fixed_point_unconverged;
    // Final commands (and the laws' diagnostics) with the neighbours' solved speeds.
    parallel_for(s.n, threads_, kLawGrain, [&](int i) {
      for (auto& msg : m.msgs[i]) msg.v = m.v_iter[msg.id];
      m.nominal[i] = law(i, LocalView{m.selves[i], m.msgs[i]});
    });
  } else {
    LivenessExtension* live = m.liveness.get();
    parallel_for(s.n, threads_, kLawGrain, [&](int i) {
      m.nominal[i] = law(i, LocalView{m.selves[i], m.msgs[i]});
      if (live) {
        const std::span<const SensedObstacle> seen = m.sensed.empty() ? std::span<const SensedObstacle>{} : m.sensed[i];
        m.nominal[i] = live->apply(i, LocalView{m.selves[i], m.msgs[i]}, m.nominal[i], seen, data_.agents[i].p, m.sight.get());
      }
    });
    if (live) {
      live->end_step();
      copy_liveness_counters(m.liveness->counters(), stats_);
    }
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
  parallel_for(s.n, threads_, kSenseGrain, [&](int i) {
    // One state for every filter: each neighbour's message carries its recorded v (in the kinematic
    // setting nominal() leaves the fixed-point speeds there), so h_ij and h_ji agree.
    if (m.radio->ideal()) {
      for (NeighborMessage& msg : m.msgs[i]) msg.v = m.selves[msg.id].v;
    } else {
      for (std::size_t k = 0; k < m.msgs[i].size(); ++k) m.msgs[i][k].v = m.rx_v[i][k];
    }
    const AgentData& a = data_.agents[i];
    m.safety_nominal[i] = SafetyNominal{a.v_nom, a.omega_nom};
    m.positions[i] = a.p;
  });
  SafetyInput in{m.selves, m.msgs, m.safety_nominal, m.positions, m.sensed};
  in.trace_terms = trace_terms_every_ > 0 && (steps_done_ % trace_terms_every_ == 0 || steps_done_ + 1 >= s.steps);
  const double t0 = stage_timing_ ? thread_cpu_seconds() : 0.0;
  if (m.safety->update(in, m.safety_out) == SafetyStatus::kInvalidInput)
    throw std::logic_error("Simulation::filter: safety input sizes do not match n = " + std::to_string(s.n));
  if (stage_timing_) stage_times_.safety_update += thread_cpu_seconds() - t0;
  stats_.box_violations += m.safety_out.box_violations;
  const bool filtered = s.safety.traits().filters;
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
    a.qp_slack = fr.slack;
    a.certificate = filtered && certificate_holds(fr);
    stats_.degenerate_speed += fr.degenerate_speed;
    stats_.band_edge += fr.band_edge;
    stats_.coincident += fr.coincident;
    stats_.nan_input += fr.nan_input ? 1 : 0;
    stats_.dt_guard_scaled += fr.dt_guard_scaled ? 1 : 0;
    stats_.infeasible += fr.infeasible ? 1 : 0;
    stats_.band_conflict += fr.band_conflict ? 1 : 0;
    stats_.tentative_edge_steps += fr.tentative;
    stats_.steer_changed += fr.omega_changed ? 1 : 0;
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
    AgentData& a = data_.agents[i];
    if (s.world.mode == ActuationMode::kVelocity) {
      m.world->command_velocity(i, m.safety_out.v_next[i], a.omega_cmd, s.dt);
      // The kinematic unicycle has no ω state: the row's ω is the one applied in this step (the
      // command, or Box2D's cap when the world held it: summary step_cap).
      a.omega = m.world->agent(i).omega;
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
    st.min_h = std::min(st.min_h, e.h);  // every mode: with the filter off h is evaluated for the trace
    if (e.h <= 0) hneg = true;
  }
  if (m.exit_min_h < 1e300) {  // upper exits of this step (dropped from the graph, so not in directed)
    st.min_h = std::min(st.min_h, m.exit_min_h);
    hneg = true;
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
  // Mission stall rule: the leader's distance deadlock_time before the end (docs/mission.md).
  const long window = std::max(0L, s.steps - std::lround(s.deadlock_time / s.dt));
  if (data_.step == window) st.leader_distance_window_start = st.leader_final_distance;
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
