// flockbox.SafetyFilter and flockbox.filter: a scenario's safety filter (the simulation's SafetyStage,
// the same code) applied to agent states and nominal commands given as arrays, without a Simulation.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "field/signal_field.hpp"
#include "graph/graph_analysis.hpp"
#include "graph/proximity_graph.hpp"
#include "python/args.hpp"
#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "safety/safety_stage.hpp"
#include "world/world.hpp"
#include "scenario/field_factory.hpp"
#include "python/py_json.hpp"
#include "sim/comm_channel.hpp"
#include "sim/obstacle_sensing.hpp"
#include "sim/safety_params.hpp"

namespace py = pybind11;

namespace flockbox::python {
namespace {

std::string shape_text(const py::array& a) {
  std::string r = "(";
  for (py::ssize_t k = 0; k < a.ndim(); ++k) r += std::to_string(a.shape(k)) + (k + 1 < a.ndim() ? ", " : "");
  return r + (a.ndim() == 1 ? ",)" : ")");
}

// The state dict's keys, as a scenario's: anything else (a typo such as 'gradient') is an error, not ignored.
constexpr const char* kStateKeys[] = {"positions", "headings", "speeds", "gradients", "hessians", "edges", "leader",
                                      "messages"};
constexpr const char* kMessageKeys[] = {"pairs", "gradients", "hessians", "speeds", "headings", "ages"};

void check_state_keys(const py::dict& state) {
  std::string allowed;
  for (const char* k : kStateKeys) allowed += std::string(allowed.empty() ? "" : ", ") + k;
  for (auto kv : state) {
    const std::string key = py::str(kv.first);
    if (std::none_of(std::begin(kStateKeys), std::end(kStateKeys), [&](const char* k) { return key == k; }))
      throw py::key_error("filter: state: unknown key '" + key + "' (allowed: " + allowed + ")");
  }
}

// `value` as a NumPy array whose dtype kind is one of `kinds` ('i' int, 'u' unsigned, 'f' float); bool,
// complex, object and str arrays are refused rather than cast. `what` names it: "filter: state['edges']".
py::array typed_value(py::handle value, const std::string& what, const std::string& kinds, const char* need) {
  const py::array raw = py::module_::import("numpy").attr("asarray")(value);
  const char kind = raw.dtype().kind();
  if (raw.size() > 0 && kinds.find(kind) == std::string::npos)
    throw py::type_error(what + " has dtype " + std::string(py::str(raw.dtype())) + ", need " + need);
  return raw;
}

py::array typed_state_value(const py::dict& state, const char* key, const std::string& kinds, const char* need) {
  return typed_value(state[key], std::string("filter: state['") + key + "']", kinds, need);
}

// A ValueError naming `what` unless `a` has exactly `shape`; `hint` says what the sizes are.
void check_shape(const py::array& a, const std::string& what, const std::vector<py::ssize_t>& shape, const char* hint) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(static_cast<py::ssize_t>(k)) == shape[k];
  if (ok) return;
  std::string need = "(";
  for (size_t k = 0; k < shape.size(); ++k) need += std::to_string(shape[k]) + (k + 1 < shape.size() ? ", " : "");
  need += shape.size() == 1 ? ",)" : ")";
  throw py::value_error(what + " has shape " + shape_text(a) + ", need " + need + " (" + hint + ")");
}

// state[key] as a finite float64 array of exactly `shape`, or nothing when absent and optional.
std::optional<DoubleArray> state_array(const py::dict& state, const char* key, std::vector<py::ssize_t> shape,
                                       bool required) {
  if (!state.contains(key)) {
    if (required) throw py::key_error(std::string("filter: state has no '") + key + "' (required)");
    return std::nullopt;
  }
  DoubleArray a = DoubleArray::ensure(typed_state_value(state, key, "iuf", "real numbers (int or float)"));
  if (!a) throw py::type_error(std::string("filter: state['") + key + "'] is not convertible to a float64 array");
  check_shape(a, std::string("filter: state['") + key + "']", shape, "n = len(state['positions'])");
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(a.data()[k]))
      throw py::value_error(std::string("filter: state['") + key + "'] has a non-finite value at flat index " + std::to_string(k));
  return a;
}

// SafetyFilter(obstacles=...): a list of obstacle dicts, in the scenario file's form ({'type': 'circle',
// 'center', 'radius'}, {'type': 'box', 'center', 'half_extents', 'angle_deg'}, {'type': 'polygon',
// 'vertices'}) or in Scenario.obstacles' ('kind', 'angle' in rad), as the scenario document's world.obstacles (replacing its
// clutter layers and map too: Scenario.obstacles lists them expanded).
nlohmann::json obstacles_json(py::handle obstacles) {
  nlohmann::json list = to_json(obstacles, "SafetyFilter: obstacles");
  if (!list.is_array()) throw py::type_error("SafetyFilter: obstacles " + value_text(obstacles) + ": need a list of obstacle dicts");
  for (auto& o : list) {
    if (!o.is_object() || !o.contains("kind")) continue;  // the file's form: the loader checks it
    o["type"] = o["kind"];
    o.erase("kind");
    if (o.contains("angle")) {
      if (!o["angle"].is_number()) continue;  // left for the loader to name
      o["angle_deg"] = o["angle"].get<double>() * 180.0 / std::numbers::pi;
      o.erase("angle");
    }
  }
  return list;
}

// state['messages'][key] as an exactly-shaped array (the messages' own rows, M of them).
py::array message_value(const py::dict& msgs, const char* key, std::vector<py::ssize_t> shape, bool integer) {
  if (!msgs.contains(key)) throw py::key_error(std::string("filter: state['messages'] has no '") + key + "' (required)");
  const std::string what = std::string("filter: state['messages']['") + key + "']";
  const py::array raw = typed_value(msgs[key], what, integer ? "iu" : "iuf", integer ? "integers" : "real numbers");
  check_shape(raw, what, shape, "M = len(state['messages']['pairs'])");
  return raw;
}

struct PySafetyFilter {
  PyScenario scenario;
  std::unique_ptr<SignalField> field;
  std::unique_ptr<SafetyStage> stage;
  ProximityGraphBuilder graph;
  int n = 0;
  int leader = 0;
  long calls = 0;
  bool radio_ideal = true;  // the scenario's comm model: an ideal radio's filter takes every message as fresh
  // The last call's inputs and outputs.
  std::vector<OwnMeasurement> selves;
  std::vector<std::vector<NeighborMessage>> msgs;
  std::vector<SafetyNominal> nominal;
  std::vector<Vec2> positions;
  std::vector<Edge> edges;
  std::vector<std::vector<SensedObstacle>> sensed;  // (n) this call's obstacles per agent (safety.obstacles)
  ObstacleSensing sensing;
  SafetyOutput out;

  PySafetyFilter(const PyScenario& sc, std::optional<int> agents, py::handle obstacles = py::none())
      : scenario(sc) {
    if (!obstacles.is_none()) {
      nlohmann::json doc = sc.doc;
      nlohmann::json& world = doc["world"];
      if (!world.is_object()) world = nlohmann::json::object();
      world.erase("clutter");  // the list replaces every obstacle: listed, clutter layers and map
      world.erase("map");
      world["obstacles"] = obstacles_json(obstacles);
      scenario = make_scenario(std::move(doc), sc.source + " with SafetyFilter(obstacles=...)");
    }
    const Scenario& s = *scenario.model;
    n = agents ? *agents : s.n;
    if (n < 1) throw py::value_error("SafetyFilter: n = " + std::to_string(n) + ", need >= 1");
    leader = s.leader < n ? s.leader : 0;
    radio_ideal = CommChannel(s.radio, 0).ideal();
    field = make_field(s.field);
    SafetyStageDef def = safety_stage_def_of(s, field->curvature_upper(), field->curvature_lower());
    def.filter_def.agents = n;
    stage = std::make_unique<SafetyStage>(def);
    if (!obstacles.is_none() && !stage->senses_obstacles())
      throw py::value_error("SafetyFilter: obstacles given, but the scenario has safety.obstacles = false, so its filter "
                            "has no obstacle rows and would ignore them: set safety.obstacles true");
  }

  // Each agent's sensed obstacles, as a run senses them: a Box2D world holding the scenario's obstacles and
  // arena walls and the agents' bodies at this call's positions, queried by the simulation's ObstacleSensing.
  void sense_obstacles(const DoubleArray& th) {
    const Scenario& s = *scenario.model;
    std::vector<AgentBodyDef> bodies(static_cast<size_t>(n), DefaultAgentBodyDef());
    for (int i = 0; i < n; ++i) {
      bodies[i].position = positions[i];
      bodies[i].theta = th.data()[i];
      bodies[i].radius = s.radius;
      bodies[i].density = s.density;
    }
    World world(s.world, bodies, s.obstacles, s.arena);
    sensed.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) sensing.sense(world, i, stage->sensing_range(), sensed[i]);
  }

  py::tuple call(const py::dict& state, py::handle nominal_obj) {
    check_state_keys(state);
    if (!state.contains("positions")) throw py::key_error("filter: state has no 'positions' (required)");
    const DoubleArray p = *state_array(state, "positions", {n, 2}, true);
    const DoubleArray th = *state_array(state, "headings", {n}, true);
    const DoubleArray v = *state_array(state, "speeds", {n}, true);
    const auto g = state_array(state, "gradients", {n, 2}, false);
    const auto H = state_array(state, "hessians", {n, 2, 2}, false);
    const DoubleArray u = checked_commands(nominal_obj, {n, 2}, "filter: nominal");
    int lead = leader;
    if (state.contains("leader")) {
      lead = static_cast<int>(count_arg(state["leader"], "filter: state['leader']", 0));
      if (lead >= n)
        throw py::value_error("filter: state['leader'] = " + std::to_string(lead) + ", need 0 <= leader < n = " + std::to_string(n));
    }
    const Scenario& s = *scenario.model;
    selves.assign(static_cast<size_t>(n), OwnMeasurement{});
    positions.resize(static_cast<size_t>(n));
    nominal.resize(static_cast<size_t>(n));
    std::vector<Vec2> grads(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) {
      const Vec2 pi(p.data()[2 * i], p.data()[2 * i + 1]);
      positions[i] = pi;
      OwnMeasurement& o = selves[i];
      o.id = i;
      o.grad = g ? Vec2(g->data()[2 * i], g->data()[2 * i + 1]) : field->gradient(pi);
      if (H) {
        const double* h = H->data() + 4 * i;
        o.hess << h[0], h[1], h[2], h[3];
      } else {
        o.hess = field->hessian(pi);
      }
      o.grad_offset = o.grad;  // the filters do not read the offset point
      o.hess_offset = o.hess;
      o.theta = th.data()[i];
      o.v = v.data()[i];
      o.is_leader = i == lead;
      grads[i] = o.grad;
      nominal[i] = SafetyNominal{u.data()[2 * i], u.data()[2 * i + 1]};
    }
    // Neighbours: given pairs, or the scenario's graph rule on the gradients (as Simulation::build_graph).
    edges.clear();
    if (state.contains("edges")) {
      const auto e = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(
          typed_state_value(state, "edges", "iu", "integers (agent indices; a float such as 0.5 names no agent)"));
      if (!e || (!(e.ndim() == 2 && e.shape(1) == 2) && !(e.ndim() == 1 && e.shape(0) == 0)))
        throw py::value_error("filter: state['edges'] must be an (E, 2) integer array of agent pairs (i, j)");
      for (py::ssize_t k = 0; k < e.size() / 2; ++k) {
        const long long a = e.data()[2 * k], b = e.data()[2 * k + 1];
        if (a < 0 || b < 0 || a >= n || b >= n || a == b)
          throw py::value_error("filter: state['edges'][" + std::to_string(k) + "] = (" + std::to_string(a) + ", " +
                                std::to_string(b) + "): need two different agents in [0, " + std::to_string(n) + ")");
        edges.push_back(Edge{static_cast<int>(std::min(a, b)), static_cast<int>(std::max(a, b))});
      }
      std::sort(edges.begin(), edges.end());
      edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
    } else if (s.graph == GraphMode::kComplete) {
      complete_graph_edges(n, edges);
    } else {
      if (s.comm == CommModel::kLineOfSight)
        throw py::value_error("filter: the scenario's comm is line_of_sight, which needs a world: give state['edges']");
      graph.build(grads, s.r, edges);
    }
    Adjacency adj;
    build_adjacency(n, edges, adj);
    msgs.assign(static_cast<size_t>(n), {});
    for (int i = 0; i < n; ++i)
      for (int j : adj.of(i)) {
        NeighborMessage m;
        m.id = j;
        m.grad = selves[j].grad;
        m.hess = selves[j].hess;
        m.v = selves[j].v;
        m.theta = selves[j].theta;
        m.rel_pos = positions[j] - positions[i];
        m.is_leader = j == lead;
        msgs[i].push_back(m);
      }
    if (state.contains("messages")) apply_messages(state["messages"]);
    if (stage->senses_obstacles()) sense_obstacles(th);
    SafetyInput in{selves, msgs, nominal, positions, {}};
    if (stage->senses_obstacles()) in.obstacles = sensed;
    {
      py::gil_scoped_release nogil;
      if (stage->update(in, out) == SafetyStatus::kInvalidInput)
        throw std::logic_error("SafetyFilter: input sizes do not match n");
    }
    ++calls;
    return py::make_tuple(make_array<double>({n, 2}, [&](double* q) {
                            for (int i = 0; i < n; ++i) {
                              q[2 * i] = out.agents[i].a;
                              q[2 * i + 1] = out.agents[i].omega;
                            }
                          }),
                          make_array<std::int32_t>({n}, [&](std::int32_t* q) {
                            for (int i = 0; i < n; ++i) q[i] = static_cast<std::int32_t>(out.agents[i].status);
                          }));
  }

  // state['messages']: what agent i holds of neighbour j when it is not j's state now (a delaying or lossy
  // radio), one row per directed pair (i, j); a pair not listed holds j's state now (age 0). Age −1: nothing
  // from j has arrived, i uses its own estimate (its gradient plus its Hessian times the offset), as a run does.
  void apply_messages(py::handle obj) {
    if (!py::isinstance<py::dict>(obj))
      throw py::type_error("filter: state['messages'] " + value_text(obj) + ": need a dict of arrays (" + message_keys() + ")");
    const py::dict d = py::reinterpret_borrow<py::dict>(obj);
    for (auto kv : d) {
      const std::string key = py::str(kv.first);
      if (std::none_of(std::begin(kMessageKeys), std::end(kMessageKeys), [&](const char* k) { return key == k; }))
        throw py::key_error("filter: state['messages']: unknown key '" + key + "' (allowed: " + message_keys() + ")");
    }
    const py::object given = d.contains("pairs") ? py::object(d["pairs"]) : py::object(py::none());
    const py::array raw_pairs = py::module_::import("numpy").attr("asarray")(given);
    const py::ssize_t M = raw_pairs.ndim() == 2 ? raw_pairs.shape(0) : (raw_pairs.size() == 0 ? 0 : -1);
    if (M < 0) throw py::value_error("filter: state['messages']['pairs'] must be an (M, 2) integer array of (i, j): what i holds of j");
    using Ints = py::array_t<long long, py::array::c_style | py::array::forcecast>;
    using Reals = py::array_t<double, py::array::c_style | py::array::forcecast>;
    const Ints pairs = Ints::ensure(message_value(d, "pairs", {M, 2}, true));
    const Ints ages = Ints::ensure(message_value(d, "ages", {M}, true));
    const Reals g = Reals::ensure(message_value(d, "gradients", {M, 2}, false));
    const Reals H = Reals::ensure(message_value(d, "hessians", {M, 2, 2}, false));
    const Reals v = Reals::ensure(message_value(d, "speeds", {M}, false));
    const Reals th = Reals::ensure(message_value(d, "headings", {M}, false));
    for (py::ssize_t k = 0; k < M; ++k) {
      const long long i = pairs.data()[2 * k], j = pairs.data()[2 * k + 1], age = ages.data()[k];
      const std::string row = "filter: state['messages'] row " + std::to_string(k) + " (i, j) = (" + std::to_string(i) +
                              ", " + std::to_string(j) + ")";
      if (i < 0 || i >= n || j < 0 || j >= n) throw py::value_error(row + ": need agents in [0, " + std::to_string(n) + ")");
      auto& box = msgs[static_cast<size_t>(i)];
      const auto it = std::find_if(box.begin(), box.end(), [&](const NeighborMessage& m) { return m.id == j; });
      if (it == box.end()) throw py::value_error(row + ": j is not a neighbour of i in this call's edges");
      if (age < -1) throw py::value_error(row + ": age " + std::to_string(age) + ", need >= 0, or -1 (nothing heard yet)");
      if (age != 0 && radio_ideal)
        throw py::value_error(row + ": age " + std::to_string(age) + " but the scenario's radio is ideal (comm.delay_steps = 0, "
                              "comm.loss = 0), so its filter would take the message as fresh and its certificate would "
                              "not hold: declare the radio (comm.delay_steps, comm.delay_jitter_steps, comm.loss) so "
                              "that the filter uses its one-sided rows");
      NeighborMessage& m = *it;
      if (age == -1) {
        m.grad = selves[i].grad + selves[i].hess * m.rel_pos;
        m.hess = selves[i].hess;
        m.v = 0.0;
        m.theta = 0.0;
        m.age = NeighborMessage::kNever;
        continue;
      }
      const double vals[] = {g.data()[2 * k], g.data()[2 * k + 1], H.data()[4 * k], H.data()[4 * k + 1], H.data()[4 * k + 2],
                             H.data()[4 * k + 3], v.data()[k], th.data()[k]};
      for (double x : vals)
        if (!std::isfinite(x)) throw py::value_error(row + ": a non-finite value");
      m.grad = Vec2(vals[0], vals[1]);
      m.hess << vals[2], vals[3], vals[4], vals[5];
      m.v = vals[6];
      m.theta = vals[7];
      m.age = static_cast<int>(age);
    }
  }

  static std::string message_keys() {
    std::string r;
    for (const char* k : kMessageKeys) r += std::string(r.empty() ? "" : ", ") + k;
    return r;
  }

  void need_call(const char* what) const {
    if (calls == 0) throw std::runtime_error(std::string("SafetyFilter.") + what + ": no call yet");
  }
};

// The scenario defaults with the "flockbox" filter, on a unit quadratic field (curvature bounds A = B = 1).
PyScenario default_scenario() {
  static const PyScenario s = make_scenario(nlohmann::json::parse(R"({
    "name": "safety_defaults",
    "field": {"type": "quadratic", "eigenvalues": [1.0, 1.0], "center": [0, 0]},
    "agents": {"count": 2, "initial": [[0, 0, 0], [1, 0, 0]]},
    "followers": {"law": "orientation_based", "d_star": 1.0, "k_fv": 0.1, "k_fomega": 0.2},
    "graph": {"type": "dynamic", "r": 10.0},
    "safety": {"filter": "flockbox"}})"), "<safety defaults>");
  return s;
}

// The call's arguments as py::object, so that a wrong call is one line (python/args.hpp), not pybind11's
// listing of every array.
py::dict call_args(const std::string& fn, py::handle state, py::handle nominal, const py::args& extra,
                   const py::kwargs& unknown, std::initializer_list<const char*> names) {
  no_extra_args(fn, extra, unknown, names, 2);
  if (!py::isinstance<py::dict>(state))
    throw py::type_error(fn + ": state " + value_text(state) + ": need a dict of arrays (positions, headings, speeds, ...)");
  if (nominal.is_none()) throw py::type_error(fn + ": nominal is missing: need the (n, 2) commands (v_nom m/s, omega_nom rad/s)");
  return py::reinterpret_borrow<py::dict>(state);
}

}  // namespace

void bind_safety(py::module_& m) {
  py::class_<PySafetyFilter>(m, "SafetyFilter", R"doc(
A scenario's safety filter on arrays, without a Simulation: the simulation's own safety stage (the
same C++ code and parameters), fed agent states and nominal commands you give.

The "flockbox" filter keeps per-agent memory between calls (adopted edges, tracked certificates), as
in a run: call one SafetyFilter once per control step, in order. Fed each step's
Simulation.sensed_state() and nominal_commands it returns exactly (bit for bit) the simulation's
filtered_commands and filter_status (with its 'messages' under a delaying or lossy radio, and with
the scenario's obstacles under safety.obstacles).)doc")
      .def(py::init([](std::optional<PyScenario> sc, std::optional<int> n, py::object obstacles) {
             return std::make_unique<PySafetyFilter>(sc ? *sc : default_scenario(), n, obstacles);
           }),
           py::arg("scenario") = py::none(), py::kw_only(), py::arg("n") = py::none(), py::arg("obstacles") = py::none(), R"doc(
scenario: the filter's name and parameters (safety.*, r, dt, k_a, the field's curvature bounds and, for
  missing gradients, the field itself); None: the scenario defaults with the "flockbox" filter on the
  unit quadratic field J = -|p|^2 / 2 (source at the origin, r = 10).
n: agents per call (default scenario.n); the leader is scenario.leader (0 if that is >= n).
obstacles: a list of obstacle dicts replacing every obstacle of the scenario (world.obstacles, clutter
  and map; the arena walls stay), in the scenario file's form
  ({'type': 'circle', 'center': [x, y], 'radius'}, {'type': 'box', 'center', 'half_extents', 'angle_deg'},
  {'type': 'polygon', 'vertices'}, m) or as Scenario.obstacles gives them ('kind', 'angle' in rad);
  checked as a scenario's (ScenarioError naming obstacles[k] and the rule). None: the scenario's own.
  With safety.obstacles = true every call senses them as a run does (a Box2D world with the obstacles, the
  arena walls and the agents' bodies at the call's positions; World.sense_obstacles within
  safety.sensing_range) and the filter adds its obstacle rows; obstacles given with safety.obstacles =
  false is a ValueError (the filter would ignore them).)doc")
      .def("__call__", [](PySafetyFilter& f, py::object state, py::object nominal, const py::args& extra,
                          const py::kwargs& unknown) {
             return f.call(call_args("SafetyFilter", state, nominal, extra, unknown, {"state", "nominal"}), nominal);
           }, py::arg("state") = py::none(), py::arg("nominal") = py::none(), R"doc(
Filter one step's nominal commands: returns (safe, status).

state: dict of arrays (n agents)
  'positions' (n, 2) m, 'headings' (n,) rad, 'speeds' (n,) m/s signed forward speed: required;
  'gradients' (n, 2) measured grad J, 'hessians' (n, 2, 2): default the scenario field's at positions;
  'edges' (E, 2) int pairs (i, j), either order, duplicates ignored: default the scenario's graph rule
  (|grad J_j - grad J_i| < r, or the complete graph);
  'leader' int: default the scenario's;
  'messages': what agents hold of their neighbours under a delaying or lossy radio, a dict of arrays over
  M directed pairs: 'pairs' (M, 2) int (i, j) = what i holds of j (j must be i's neighbour), 'gradients'
  (M, 2), 'hessians' (M, 2, 2), 'speeds' (M,), 'headings' (M,) as j sent them, 'ages' (M,) int steps since
  j sent them (-1: nothing heard yet; i then uses its own estimate); a pair not listed holds j's state
  now. Ages other than 0 need a scenario whose radio is not ideal (comm.*), so that the filter uses its
  one-sided rows; Simulation.sensed_state() gives exactly what a run's filter received.
  Any other key is a KeyError and a wrong dtype a TypeError (edges must be integers; the arrays real
  numbers, not bool, complex or str), as unknown keys in scenario files.
nominal: (n, 2) float64 (v_nom m/s, omega_nom rad/s), what the nominal laws or your policy ask.
safe: (n, 2) float64 (a m/s^2, omega rad/s), the command the filter lets through;
status: (n,) int32 QP status (0 optimal, 1 infeasible, 2 max iterations, 3 invalid input).)doc")
      .def_property_readonly("n", [](const PySafetyFilter& f) { return f.n; }, "agents per call")
      .def_property_readonly("name", [](const PySafetyFilter& f) { return f.stage->filter_name(); },
                             "the registered filter name ('off', 'paper', 'flockbox', 'si_barrier', 'dcbf')")
      .def_property_readonly("calls", [](const PySafetyFilter& f) { return f.calls; }, "calls made so far")
      .def_property_readonly("active", [](const PySafetyFilter& f) {
        f.need_call("active");
        return make_array<std::int32_t>({f.n}, [&](std::int32_t* q) {
          for (int i = 0; i < f.n; ++i) q[i] = f.out.agents[i].active_rows;
        }); }, "(n,) int32: the last call's binding constraint rows per agent (0: command left alone)")
      .def_property_readonly("v_next", [](const PySafetyFilter& f) {
        f.need_call("v_next");
        return make_array<double>({f.n}, [&](double* q) { std::copy(f.out.v_next.begin(), f.out.v_next.end(), q); }); },
        "(n,) m/s: the last call's speed for the next step (v + a dt; v_nom for the kinematic 'off' filter)")
      .def_property_readonly("min_h", [](const PySafetyFilter& f) {
        f.need_call("min_h");
        return make_array<double>({f.n}, [&](double* q) {
          for (int i = 0; i < f.n; ++i) q[i] = f.out.agents[i].min_h;
        }); }, "(n,) the last call's min_j h_ij per agent (0 without neighbours)")
      .def_property_readonly("slack", [](const PySafetyFilter& f) {
        f.need_call("slack");
        return make_array<double>({f.n}, [&](double* q) {
          for (int i = 0; i < f.n; ++i) q[i] = f.out.agents[i].slack;
        }); }, "(n,) the last call's largest row violation allowed per agent (dcbf's slack; 0 for hard rows)")
      .def_property_readonly("certificate_holds", [](const PySafetyFilter& f) {
        f.need_call("certificate_holds");
        const bool has = f.stage->filter_name() != "off";
        return make_array<bool>({f.n}, [&](bool* q) {
          for (int i = 0; i < f.n; ++i) q[i] = has && certificate_holds(f.out.agents[i]);
        }); }, "(n,) bool: the last call's own verdict on the certificate (Simulation.certificate_holds)")
      .def_property_readonly("edges", [](const PySafetyFilter& f) {
        f.need_call("edges");
        return make_array<std::int32_t>({static_cast<py::ssize_t>(f.edges.size()), 2}, [&](std::int32_t* q) {
          for (size_t k = 0; k < f.edges.size(); ++k) {
            q[2 * k] = f.edges[k].i;
            q[2 * k + 1] = f.edges[k].j;
          }
        }); }, "(E, 2) int32: the last call's undirected edges (i < j), sorted")
      .def("__repr__", [](const PySafetyFilter& f) {
        return "<flockbox.SafetyFilter '" + f.stage->filter_name() + "' n=" + std::to_string(f.n) + ">"; });

  m.def("filter", [](py::object state_obj, py::object nominal, const py::args& extra, py::object scenario,
                     const py::kwargs& unknown) {
          const py::dict state = call_args("filter", state_obj, nominal, extra, unknown, {"state", "nominal", "scenario"});
          if (!scenario.is_none() && !py::isinstance<PyScenario>(scenario))
            throw py::type_error("filter: scenario " + value_text(scenario) + ": need a Scenario (load_scenario) or None");
          const auto n = static_cast<int>(py::len(state.contains("positions") ? state["positions"] : py::list()));
          PySafetyFilter f(scenario.is_none() ? default_scenario() : scenario.cast<PyScenario>(), n);
          return f.call(state, nominal);
        },
        py::arg("state") = py::none(), py::arg("nominal") = py::none(), py::kw_only(), py::arg("scenario") = py::none(), R"doc(
One call of a fresh SafetyFilter(scenario, n=len(state['positions'])): returns (safe, status).

The flockbox filter's memory starts empty, so this is the first step's decision for the given state;
for a sequence of steps keep one SafetyFilter. state, nominal, safe and status as SafetyFilter.__call__.)doc");
}

}  // namespace flockbox::python
