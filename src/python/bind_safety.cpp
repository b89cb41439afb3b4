// flockbox.SafetyFilter and flockbox.filter: a scenario's safety filter (the simulation's SafetyStage,
// the same code) applied to agent states and nominal commands given as arrays, without a Simulation.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <memory>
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
#include "scenario/field_factory.hpp"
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
constexpr const char* kStateKeys[] = {"positions", "headings", "speeds", "gradients", "hessians", "edges", "leader"};

void check_state_keys(const py::dict& state) {
  std::string allowed;
  for (const char* k : kStateKeys) allowed += std::string(allowed.empty() ? "" : ", ") + k;
  for (auto kv : state) {
    const std::string key = py::str(kv.first);
    if (std::none_of(std::begin(kStateKeys), std::end(kStateKeys), [&](const char* k) { return key == k; }))
      throw py::key_error("filter: state: unknown key '" + key + "' (allowed: " + allowed + ")");
  }
}

// state[key] as a NumPy array whose dtype kind is one of `kinds` ('i' int, 'u' unsigned, 'f' float);
// bool, complex, object and str arrays are refused rather than cast.
py::array typed_state_value(const py::dict& state, const char* key, const std::string& kinds, const char* need) {
  const py::array raw = py::module_::import("numpy").attr("asarray")(state[key]);
  const char kind = raw.dtype().kind();
  if (raw.size() > 0 && kinds.find(kind) == std::string::npos)
    throw py::type_error(std::string("filter: state['") + key + "'] has dtype " + std::string(py::str(raw.dtype())) +
                         ", need " + need);
  return raw;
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
  bool ok = a.ndim() == static_cast<py::ssize_t>(shape.size());
  for (size_t k = 0; ok && k < shape.size(); ++k) ok = a.shape(static_cast<py::ssize_t>(k)) == shape[k];
  if (!ok) {
    std::string need = "(";
    for (size_t k = 0; k < shape.size(); ++k) need += std::to_string(shape[k]) + (k + 1 < shape.size() ? ", " : "");
    need += shape.size() == 1 ? ",)" : ")";
    throw py::value_error(std::string("filter: state['") + key + "'] has shape " + shape_text(a) + ", need " + need +
                          " (n = len(state['positions']))");
  }
  for (py::ssize_t k = 0; k < a.size(); ++k)
    if (!std::isfinite(a.data()[k]))
      throw py::value_error(std::string("filter: state['") + key + "'] has a non-finite value at flat index " + std::to_string(k));
  return a;
}

struct PySafetyFilter {
  PyScenario scenario;
  std::unique_ptr<SignalField> field;
  std::unique_ptr<SafetyStage> stage;
  ProximityGraphBuilder graph;
  int n = 0;
  int leader = 0;
  long calls = 0;
  // The last call's inputs and outputs.
  std::vector<OwnMeasurement> selves;
  std::vector<std::vector<NeighborMessage>> msgs;
  std::vector<SafetyNominal> nominal;
  std::vector<Vec2> positions;
  std::vector<Edge> edges;
  SafetyOutput out;

  PySafetyFilter(const PyScenario& sc, std::optional<int> agents) : scenario(sc) {
    const Scenario& s = *sc.model;
    n = agents ? *agents : s.n;
    if (n < 1) throw py::value_error("SafetyFilter: n = " + std::to_string(n) + ", need >= 1");
    leader = s.leader < n ? s.leader : 0;
    field = make_field(s.field);
    SafetyStageDef def = safety_stage_def_of(s, field->curvature_upper(), field->curvature_lower());
    def.filter_def.agents = n;
    stage = std::make_unique<SafetyStage>(def);
    if (stage->senses_obstacles())
      throw py::value_error("SafetyFilter: the scenario has safety.obstacles = true; its obstacle rows need obstacles "
                            "sensed in a Box2D world, which an array filter has not: set safety.obstacles false");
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
    SafetyInput in{selves, msgs, nominal, positions, {}};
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
filtered_commands and filter_status (ideal radio; safety.obstacles off).)doc")
      .def(py::init([](std::optional<PyScenario> sc, std::optional<int> n) {
             return std::make_unique<PySafetyFilter>(sc ? *sc : default_scenario(), n);
           }),
           py::arg("scenario") = py::none(), py::kw_only(), py::arg("n") = py::none(), R"doc(
scenario: the filter's name and parameters (safety.*, r, dt, k_a, the field's curvature bounds and, for
  missing gradients, the field itself); None: the scenario defaults with the "flockbox" filter on the
  unit quadratic field J = -|p|^2 / 2 (source at the origin, r = 10).
n: agents per call (default scenario.n); the leader is scenario.leader (0 if that is >= n).
Raises ValueError for safety.obstacles = true (obstacle rows need a Box2D world).)doc")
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
  'leader' int: default the scenario's.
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
