// flockbox.Simulation: stepping (GIL released), state as NumPy arrays, user controllers.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cstring>

#include "python/args.hpp"
#include "python/arrays.hpp"
#include "python/bindings.hpp"
#include "python/py_json.hpp"
#include "python/sim_handle.hpp"
#include "world/world.hpp"

namespace py = pybind11;

namespace flockbox::python {
namespace {

// The external input of consecutive steps: the (n x 2) commands that replaced the laws, or none (empty).
struct InputRun {
  long steps = 0;
  std::vector<double> nominal;
};
// Every input since the episode's start. Replaying it on a rebuilt simulation is the one exact copy:
// Box2D 2.4 cannot copy a b2World (contacts, warm starts, islands).
using InputLog = std::vector<InputRun>;

void log_input(InputLog& log, long steps, std::span<const double> nominal) {
  if (steps <= 0) return;
  const auto same = [&](const InputRun& r) {  // bitwise: -0.0 and 0.0 must not merge
    return r.nominal.size() == nominal.size() &&
           (nominal.empty() || std::memcmp(r.nominal.data(), nominal.data(), nominal.size_bytes()) == 0);
  };
  if (!log.empty() && same(log.back())) log.back().steps += steps;
  else log.push_back(InputRun{steps, {nominal.begin(), nominal.end()}});
}

struct PySnapshot {
  PyScenario scenario;
  std::uint64_t seed_state = 0;
  long step_index = 0;
  std::shared_ptr<const InputLog> inputs;
};

struct PySimulation {
  PyScenario scenario;
  std::unique_ptr<SimHandle> handle;
  std::optional<std::filesystem::path> trace_dir;
  bool trails = true;
  bool stepping = false;          // inside step(): re-entrant and concurrent calls are refused
  std::uint64_t seed_state = 0;   // reset(seed=None) draws the next episode's seed from here
  InputLog inputs{};              // since the episode's start, for snapshot()
  bool record_inputs = true;      // false: no log (and no snapshot), for long controller-driven runs

  void build() {
    handle = std::make_unique<SimHandle>(*scenario.model, trace_dir, trails);
    inputs.clear();
  }
};

struct SteppingGuard {
  bool& flag;
  explicit SteppingGuard(bool& f, const char* what) : flag(f) {
    if (flag)
      throw std::runtime_error(std::string(what) + ": this Simulation is already inside step() (a controller must "
                               "return commands, not step or reset the simulation; or another thread is stepping it)");
    flag = true;
  }
  ~SteppingGuard() { flag = false; }
};

py::tuple last_commands(const SimHandle& h) {
  const py::ssize_t n = h.n();
  return py::make_tuple(make_array<double>({n, 2}, [&](double* p) { h.filtered_commands(p); }),
                        make_array<std::int32_t>({n}, [&](std::int32_t* p) { h.filter_status(p); }));
}

py::tuple step(py::object self, py::object k_obj, const py::args& extra, py::object nominal, py::object controller,
               const py::kwargs& unknown) {
  auto& s = self.cast<PySimulation&>();
  no_extra_args("step", extra, unknown, {"k", "nominal", "controller"}, 1);
  long k = count_arg(k_obj, "step: k", 0);
  SteppingGuard guard(s.stepping, "step");
  SimHandle& h = *s.handle;
  const py::ssize_t n = h.n();
  if (!nominal.is_none() && !controller.is_none()) throw py::value_error("step: give nominal or controller, not both");
  if (!controller.is_none() && !PyCallable_Check(controller.ptr()))
    throw py::type_error("step: controller " + value_text(controller) + ": need a callable controller(sim) -> (n, 2)");
  const long total = h.sim().scenario().steps;
  const long left = std::max(0L, total - h.steps_done());
  if (k > 0 && left == 0)
    throw std::runtime_error("step: the run is over (step_index = scenario.steps = " + std::to_string(total) +
                             "); reset() starts a new episode");
  k = std::min(k, left);  // never past the horizon: the trace stays the CLI's
  DoubleArray a;
  if (!nominal.is_none()) a = checked_commands(nominal, {n, 2}, "nominal");
  // Called inside each step, after the laws and before the filter: the GIL is taken back for it.
  std::vector<double> asked;  // the controller's commands, step after step (for the input log)
  const Simulation::NominalOverride hook = [&](const SimData&, std::span<double> vw) {
    py::gil_scoped_acquire gil;
    const DoubleArray c = checked_commands(controller(self), {n, 2}, "controller(sim)");
    std::copy(c.data(), c.data() + c.size(), vw.begin());
    asked.insert(asked.end(), c.data(), c.data() + c.size());
  };
  const std::span<const double> fixed = nominal.is_none() ? std::span<const double>{}
                                                          : std::span<const double>(a.data(), static_cast<size_t>(a.size()));
  const Simulation::NominalOverride none;
  struct LogTaken {  // also when Ctrl-C or a controller's exception ends the call: the steps taken stay logged
    PySimulation& s;
    long before;
    const std::vector<double>& asked;
    std::span<const double> fixed;
    bool per_step;
    ~LogTaken() {
      const long taken = s.handle->steps_done() - before;
      const size_t row = 2 * static_cast<size_t>(s.handle->n());
      if (!s.record_inputs) return;
      if (!per_step) log_input(s.inputs, taken, fixed);
      else
        for (long q = 0; q < taken; ++q) log_input(s.inputs, 1, std::span<const double>(asked).subspan(q * row, row));
    }
  } log{s, h.steps_done(), asked, fixed, !controller.is_none()};
  run_interruptible(k, [&](long c) { h.step(c, fixed, controller.is_none() ? none : hook); });
  return last_commands(h);
}

py::dict sensed_state(const SimHandle& h) {
  if (h.steps_done() == 0) throw std::runtime_error("sensed_state: no step taken yet (it is a step's sensed input)");
  const Simulation& sim = h.sim();
  const auto& ag = sim.data().agents;
  const auto& me = sim.measurements();
  const py::ssize_t n = h.n();
  py::dict d;
  d["positions"] = make_array<double>({n, 2}, [&](double* q) {
    for (py::ssize_t i = 0; i < n; ++i) { q[2 * i] = ag[i].p.x(); q[2 * i + 1] = ag[i].p.y(); } });
  d["headings"] = make_array<double>({n}, [&](double* q) { for (py::ssize_t i = 0; i < n; ++i) q[i] = me[i].theta; });
  d["speeds"] = make_array<double>({n}, [&](double* q) { for (py::ssize_t i = 0; i < n; ++i) q[i] = me[i].v; });
  d["gradients"] = make_array<double>({n, 2}, [&](double* q) {
    for (py::ssize_t i = 0; i < n; ++i) { q[2 * i] = me[i].grad.x(); q[2 * i + 1] = me[i].grad.y(); } });
  d["hessians"] = make_array<double>({n, 2, 2}, [&](double* q) {
    for (py::ssize_t i = 0; i < n; ++i) {
      const Mat2& H = me[i].hess;
      q[4 * i] = H(0, 0); q[4 * i + 1] = H(0, 1); q[4 * i + 2] = H(1, 0); q[4 * i + 3] = H(1, 1);
    } });
  const auto& edges = sim.data().edges;
  d["edges"] = make_array<std::int32_t>({static_cast<py::ssize_t>(edges.size()), 2}, [&](std::int32_t* q) {
    for (size_t e = 0; e < edges.size(); ++e) { q[2 * e] = edges[e].i; q[2 * e + 1] = edges[e].j; } });
  d["leader"] = sim.scenario().leader;
  // What each agent's filter received of each neighbour (old or missing under a delaying or lossy radio).
  const auto& box = sim.messages();
  py::ssize_t M = 0;
  for (const auto& b : box) M += static_cast<py::ssize_t>(b.size());
  auto each = [&](auto&& f) {
    py::ssize_t k = 0;
    for (py::ssize_t i = 0; i < n; ++i)
      for (const NeighborMessage& m : box[static_cast<size_t>(i)]) f(k++, i, m);
  };
  py::dict msgs;
  msgs["pairs"] = make_array<std::int32_t>({M, 2}, [&](std::int32_t* q) {
    each([&](py::ssize_t k, py::ssize_t i, const NeighborMessage& m) { q[2 * k] = static_cast<std::int32_t>(i); q[2 * k + 1] = m.id; }); });
  msgs["gradients"] = make_array<double>({M, 2}, [&](double* q) {
    each([&](py::ssize_t k, py::ssize_t, const NeighborMessage& m) { q[2 * k] = m.grad.x(); q[2 * k + 1] = m.grad.y(); }); });
  msgs["hessians"] = make_array<double>({M, 2, 2}, [&](double* q) {
    each([&](py::ssize_t k, py::ssize_t, const NeighborMessage& m) {
      q[4 * k] = m.hess(0, 0); q[4 * k + 1] = m.hess(0, 1); q[4 * k + 2] = m.hess(1, 0); q[4 * k + 3] = m.hess(1, 1); }); });
  msgs["speeds"] = make_array<double>({M}, [&](double* q) { each([&](py::ssize_t k, py::ssize_t, const NeighborMessage& m) { q[k] = m.v; }); });
  msgs["headings"] = make_array<double>({M}, [&](double* q) { each([&](py::ssize_t k, py::ssize_t, const NeighborMessage& m) { q[k] = m.theta; }); });
  msgs["ages"] = make_array<std::int32_t>({M}, [&](std::int32_t* q) {
    each([&](py::ssize_t k, py::ssize_t, const NeighborMessage& m) { q[k] = m.age == NeighborMessage::kNever ? -1 : m.age; }); });
  d["messages"] = msgs;
  return d;
}

template <class F>
py::array_t<double> kinematics(const SimHandle& h, py::ssize_t width, F&& f) {
  std::vector<py::ssize_t> shape{h.n()};
  if (width > 1) shape.push_back(width);
  return make_array<double>(shape, [&](double* q) {
    for (int i = 0; i < h.n(); ++i) f(h.sim().world().agent(i), q + width * i);
  });
}

// Rebuilds `s` from the snapshot's scenario and replays its inputs: the same steps, bit for bit.
void restore(PySimulation& s, const PySnapshot& snap) {
  SteppingGuard guard(s.stepping, "restore");
  s.scenario = snap.scenario;
  s.seed_state = snap.seed_state;
  s.build();
  {
    py::gil_scoped_release nogil;
    for (const InputRun& r : *snap.inputs) s.handle->step(r.steps, r.nominal);
  }
  s.inputs = *snap.inputs;
  if (s.handle->steps_done() != snap.step_index)
    throw std::logic_error("restore: replay reached step " + std::to_string(s.handle->steps_done()) + ", not " +
                           std::to_string(snap.step_index));
}

PySnapshot snapshot(const PySimulation& s) {
  if (s.stepping)  // the running call's steps are not logged yet
    throw std::runtime_error("snapshot: this Simulation is inside step() (a controller cannot snapshot or copy it)");
  if (!s.record_inputs)
    throw std::runtime_error("snapshot: this Simulation was made with record_inputs=False (no input log to replay)");
  return PySnapshot{s.scenario, s.seed_state, s.handle->steps_done(), std::make_shared<const InputLog>(s.inputs)};
}

using SimClass = py::class_<PySimulation>;

// Construction, stepping and episode resets.
void bind_episode(SimClass& cls) {
  cls.def(py::init([](const PyScenario& sc, std::optional<std::filesystem::path> trace_dir, bool trails,
                      bool record_inputs) {
             PySimulation s{sc, nullptr, trace_dir, trails};
             s.seed_state = sc.model->seed;
             s.record_inputs = record_inputs;
             s.build();
             return s;
           }),
           py::arg("scenario"), py::kw_only(), py::arg("trace_dir") = py::none(), py::arg("trails") = true,
           py::arg("record_inputs") = true, R"doc(
scenario: a Scenario from load_scenario().
trace_dir: if given, a run folder as ``flockbox run`` writes it: scenario.resolved.json, the same
  trace rows (trace/agents.csv, trace/edges.csv, or trace/trace.h5 for trace_format "hdf5") and, from
  finish_trace(), summary.json; read_run()
  and ``flockbox render`` read it. The CLI's folder rule holds (ValueError for a non-empty folder that
  is no run, or one holding a file flockbox did not write); the folder is built beside trace_dir and
  swapped in when the trace finishes, so a run already there stays whole until then. The trace
  finishes at the horizon and when the Simulation is garbage-collected or reset, without a call.
trails: keep each step's positions for render()'s trails (memory n x steps).
record_inputs: keep the input log snapshot() replays (memory about 16 n bytes per step driven by a
  controller or a changing nominal, like trails; 32 bytes per run of equal steps); False: none, and
  snapshot() / copy() raise.)doc")
      .def("step", &step, py::arg("k") = 1, py::kw_only(), py::arg("nominal") = py::none(),
           py::arg("controller") = py::none(), R"doc(
Advance k steps of dt (the GIL is released while C++ runs).

nominal: (n, 2) array of (v m/s, omega rad/s) replacing the paper's nominal laws in each of the k
  steps; the scenario's safety filter still filters it (with the filter off it is applied as is).
controller: callable controller(sim) -> (n, 2) array, called inside every step after the laws and
  before the filter; during the call the state arrays are the step's sensed state and
  nominal_commands are the paper's laws' commands for it.

k is cut at the horizon: step(k) never runs past scenario.steps (so a traced run's hash is the CLI's);
stepping a finished run (done) raises RuntimeError. Ctrl-C (SIGINT) interrupts a long call with
KeyboardInterrupt at a step boundary (within ~0.1 s; the steps taken are kept). Calling step() or
reset() from inside a controller raises RuntimeError.

Returns (filtered_commands, filter_status) of the last step: (n, 2) float64 (a m/s^2, omega rad/s)
and (n,) int32; compare with nominal_commands / nominal_accel to see what the filter changed.)doc")
      .def("reset", [](PySimulation& s, py::object seed, const py::args& extra, const py::kwargs& unknown) {
             no_extra_args("reset", extra, unknown, {"seed"}, 1);
             SteppingGuard guard(s.stepping, "reset");
             const std::uint64_t sd = seed.is_none() ? next_seed(s.seed_state) : seed_arg(seed, "reset: seed");
             if (!seed.is_none()) s.seed_state = sd;
             s.scenario = with_seed(s.scenario, sd);
             s.build();
           }, py::arg("seed") = py::none(), R"doc(
Start a new episode: rebuild the run from the scenario re-drawn with a seed (random initial states,
sensing noise and radio follow it, as ``flockbox run --seed``). seed: an int in [0, 2^64 - 1]
(anything else raises ScenarioError naming the rule); None: the next seed of this Simulation's own
generator (SplitMix64 started at the scenario's seed, re-started by each explicit seed), so repeated
reset() calls give new, reproducible episodes. A scenario without random draws (listed starts, exact
sensing, ideal radio) is the same episode for every seed. scenario.seed shows the seed in use.
With trace_dir the run folder is started again.)doc")
      .def("snapshot", &snapshot, R"doc(
A Snapshot of this run: its scenario (with the episode's seed), the step index, the reset() generator's
state and every external input since the episode's start (each step's nominal commands or
controller outputs; runs of equal steps are stored once). Box2D 2.4 cannot copy its world, so this
is a record to replay, not a copy of the state: cheap to take (the input log is copied: about 16 n + 32
bytes per step driven by a controller or a changing nominal, 32 bytes per run of equal steps).)doc")
      .def("restore", [](PySimulation& s, const PySnapshot& snap, const py::args& extra, const py::kwargs& unknown) {
             no_extra_args("restore", extra, unknown, {"snapshot"}, 1);
             restore(s, snap);
           }, py::arg("snapshot"), R"doc(
Go back to a Snapshot (of this or any Simulation): the run is rebuilt from the snapshot's scenario and
its inputs replayed in C++ (GIL released, no Python controller called), so continuing from here gives
bit-identical positions and trace rows. Cost: as much time as running snapshot.step_index steps
again. With trace_dir the run folder is started again and the replayed steps traced, as reset()
does. The Simulation keeps its own trace_dir and trails.)doc")
      .def("copy", [](const PySimulation& s) {
             PySimulation c{s.scenario, nullptr, std::nullopt, s.trails};
             c.record_inputs = s.record_inputs;
             c.seed_state = s.seed_state;
             restore(c, snapshot(s));
             return c;
           }, R"doc(
An independent Simulation at the same step: restore(snapshot()) into a new one (no trace_dir; the
same trails setting). Costs a replay of step_index steps.)doc")
      .def("sensed_state", [](const PySimulation& s) { return sensed_state(*s.handle); }, R"doc(
The last step's input to its safety filter, as SafetyFilter takes it: {'positions' (n, 2) m,
'headings' (n,) rad, 'speeds' (n,) m/s, 'gradients' (n, 2) measured grad J (noise included),
'hessians' (n, 2, 2) measured, 'edges' (E, 2) int32 undirected pairs (i < j), 'leader' int,
'messages': what each agent's filter received of each neighbour, {'pairs' (M, 2) int32 (i, j), 'gradients'
(M, 2), 'hessians' (M, 2, 2), 'speeds' (M,), 'headings' (M,), 'ages' (M,) int32 (-1: nothing heard)}},
all as sensed at the start of that step. Raises RuntimeError before the first step.)doc");
}

// The bodies now (before the first step: the initial state) and the run's scalars.
void bind_body_state(SimClass& cls) {
  cls.def_property_readonly("velocities", [](const PySimulation& s) {
        return kinematics(*s.handle, 2, [](const AgentKinematics& k, double* q) { q[0] = k.velocity.x(); q[1] = k.velocity.y(); }); },
        "(n, 2) m/s: world-frame body velocities now (Box2D)")
      .def_property_readonly("omegas", [](const PySimulation& s) {
        return kinematics(*s.handle, 1, [](const AgentKinematics& k, double* q) { q[0] = k.omega; }); },
        "(n,) rad/s: turn rates now (velocity mode: the last applied command; force mode: the body's)")
      .def_property_readonly("radius", [](const PySimulation& s) { return s.handle->sim().scenario().radius; },
                             "agent body radius (m)")
      .def_property_readonly("t", [](const PySimulation& s) { return static_cast<double>(s.handle->steps_done()) * s.handle->sim().scenario().dt; },
                             "current time (s) = step_index * dt")
      .def_property_readonly("step_index", [](const PySimulation& s) { return s.handle->steps_done(); }, "steps taken")
      .def_property_readonly("done", [](const PySimulation& s) { return s.handle->sim().done(); },
                             "step_index >= scenario.steps: the run is over (step() then raises; reset() starts again)")
      .def_property_readonly("time_to_source", [](const PySimulation& s) -> std::optional<double> {
        const double t = s.handle->sim().stats().time_to_source;
        return t >= 0 ? std::optional<double>(t) : std::nullopt; },
        "the t (s, the step's start time, as summary.json's time_to_source) of the first step that ended with "
        "the leader within metrics.source_tolerance of the source, or None (BatchSimulation's 'terminated')")
      .def_property_readonly("n", [](const PySimulation& s) { return s.handle->n(); }, "number of agents")
      .def_property_readonly("scenario", [](const PySimulation& s) { return s.scenario; },
                             "the Scenario being run (after reset(): re-drawn with the episode's seed)")
      .def_property_readonly("positions", [](const PySimulation& s) {
        return make_array<double>({s.handle->n(), 2}, [&](double* p) { s.handle->positions(p); }); },
        "(n, 2) m: body centres now")
      .def_property_readonly("headings", [](const PySimulation& s) {
        return make_array<double>({s.handle->n()}, [&](double* p) { s.handle->headings(p); }); },
        "(n,) rad in (-pi, pi]: headings now")
      .def_property_readonly("speeds", [](const PySimulation& s) {
        return make_array<double>({s.handle->n()}, [&](double* p) { s.handle->speeds(p); }); },
        "(n,) m/s: signed forward speeds now, <velocity, o(theta)>")
      .def_property_readonly("gradients", [](const PySimulation& s) {
        return make_array<double>({s.handle->n(), 2}, [&](double* p) { s.handle->gradients(p); }); },
        "(n, 2) signal/m: the field's gradient at the positions now (noise-free)");
}

// The decisions of the last step taken: commands, filter outcome, edges.
void bind_last_step(SimClass& cls) {
  cls.def_property_readonly("nominal_commands", [](const PySimulation& s) {
        return make_array<double>({s.handle->n(), 2}, [&](double* p) { s.handle->nominal_commands(p); }); },
        "(n, 2): last step's nominal (v m/s, omega rad/s), the paper's laws or yours")
      .def_property_readonly("nominal_accel", [](const PySimulation& s) {
        return make_array<double>({s.handle->n()}, [&](double* p) { s.handle->nominal_accel(p); }); },
        "(n,) m/s^2: last step's a_nom = k_a (v_nom - v), what the filter receives")
      .def_property_readonly("filtered_commands", [](const PySimulation& s) {
        return make_array<double>({s.handle->n(), 2}, [&](double* p) { s.handle->filtered_commands(p); }); },
        "(n, 2): last step's applied (a m/s^2, omega rad/s); = (a_nom, omega_nom) with the filter off")
      .def_property_readonly("filter_status", [](const PySimulation& s) {
        return make_array<std::int32_t>({s.handle->n()}, [&](std::int32_t* p) { s.handle->filter_status(p); }); },
        "(n,) int32: last step's QP status per agent (0 optimal, 1 infeasible, 2 max iterations, 3 invalid input); "
        "'optimal' means the QP was solved, not that it was safe: see certificate_holds and filter_slack")
      .def_property_readonly("filter_active", [](const PySimulation& s) {
        return make_array<std::int32_t>({s.handle->n()}, [&](std::int32_t* p) { s.handle->filter_active(p); }); },
        "(n,) int32: last step's binding constraint rows per agent (0: the filter left the command alone)")
      .def_property_readonly("edges", [](const PySimulation& s) {
        const py::ssize_t e = s.handle->edge_count();
        std::vector<double> mu(static_cast<size_t>(e)), h(static_cast<size_t>(e));
        return make_array<std::int32_t>({e, 2}, [&](std::int32_t* p) { s.handle->edges(p, mu.data(), h.data()); }); },
        "(E, 2) int32: last step's directed edges (i, j), i's view of neighbour j (both directions listed)")
      .def_property_readonly("mu", [](const PySimulation& s) {
        const py::ssize_t e = s.handle->edge_count();
        std::vector<std::int32_t> ij(2 * static_cast<size_t>(e));
        std::vector<double> h(static_cast<size_t>(e));
        return make_array<double>({e}, [&](double* p) { s.handle->edges(ij.data(), p, h.data()); }); },
        "(E,) signal/m: the *measured* mu_ij = |grad J_j - grad J_i| per edge, what agent i's filter used: its own "
        "reading and j's message, both with the sensing noise (sensing.*), j's possibly old under a delaying or "
        "lossy radio (message_ages). Without noise and with an ideal radio it equals mu_true.")
      .def_property_readonly("mu_true", [](const PySimulation& s) {
        return make_array<double>({s.handle->edge_count()}, [&](double* p) { s.handle->true_mu(p); }); },
        "(E,) signal/m: the true mu_ij per edge, in the order of edges: the noise-free grad J at both agents' "
        "positions at the start of the last step (when they sensed), with no delay")
      .def_property_readonly("message_ages", [](const PySimulation& s) {
        return make_array<std::int32_t>({s.handle->edge_count()}, [&](std::int32_t* p) { s.handle->message_ages(p); }); },
        "(E,) int32 per edge, in the order of edges: steps since j broadcast the message i used in the last step "
        "(0: this step's; always 0 with an ideal radio); -1: j is in range but nothing from it has arrived, "
        "i used its own estimate")
      .def_property_readonly("filter_slack", [](const PySimulation& s) {
        return make_array<double>({s.handle->n()}, [&](double* p) { s.handle->filter_slack(p); }); },
        "(n,) last step's largest row violation the filter allowed per agent (the dcbf filter's slack s = gamma/w, "
        "in row units; 0 for filters with hard rows and when no row was relaxed)")
      .def_property_readonly("max_slack", [](const PySimulation& s) { return s.handle->max_slack(); },
        "the largest filter_slack of any agent and step since the start (0: the filter never relaxed a row)")
      .def_property_readonly("certificate_holds", [](const PySimulation& s) {
        return make_array<bool>({s.handle->n()}, [&](bool* p) { s.handle->certificate(p); }); },
        "(n,) bool: the filter's own verdict on its certificate for the last step: QP optimal, no brake "
        "fallback, no slack used, every edge inside its band, no adopted edge lost. filter_status 0 ('optimal') "
        "alone does not say this (dcbf's soft rows are solved optimally while violated). False with the filter off.")
      .def_property_readonly("h", [](const PySimulation& s) {
        const py::ssize_t e = s.handle->edge_count();
        std::vector<std::int32_t> ij(2 * static_cast<size_t>(e));
        std::vector<double> mu(static_cast<size_t>(e));
        return make_array<double>({e}, [&](double* p) { s.handle->edges(ij.data(), mu.data(), p); }); },
        "(E,) ZCBF value h_ij per edge (eq:hij)");
}

// Contacts, summary and trace of the run.
void bind_run_outputs(SimClass& cls) {
  cls.def("contacts", [](const PySimulation& s) {
        const ContactStats c = s.handle->sim().world().contacts();
        py::dict d;
        d["agent_agent"] = c.agent_agent_begins;
        d["agent_obstacle"] = c.agent_obstacle_begins;
        d["touching_agent_pairs"] = s.handle->sim().world().touching_agent_pairs();
        d["min_surface_gap"] = s.handle->sim().world().min_agent_surface_gap();
        return d; },
        "Box2D contact counts since the start: {'agent_agent', 'agent_obstacle' (begin events), "
        "'touching_agent_pairs' (now), 'min_surface_gap' (m, now)}")
      .def("summary", [](PySimulation& s) { return from_json(s.handle->summary()); },
           "summary.json of the run so far (docs/outputs.md); trace_hash is '' until finish_trace().")
      .def("finish_trace", [](PySimulation& s) { return s.handle->finish_trace(); },
           "Write the last row if needed, move the trace files into place, write summary.json and swap the "
           "run folder in; returns the trace hash (16 hex digits, the trace_hash `flockbox run` gives for the "
           "same scenario and seed). Once finished (also by itself at the horizon) it returns the same hash.")
      .def("__repr__", [](const PySimulation& s) {
        return "<flockbox.Simulation '" + s.scenario.model->name + "' step " + std::to_string(s.handle->steps_done()) + ">"; });
}

}  // namespace

void bind_simulation(py::module_& m) {
  py::class_<PySnapshot>(m, "Snapshot", R"doc(
Simulation.snapshot(): the scenario, the step index and every external input since the episode's
start; Simulation.restore(snapshot) rebuilds the run and replays them (bit-identical continuation).)doc")
      .def_property_readonly("step_index", [](const PySnapshot& s) { return s.step_index; }, "steps taken when it was taken")
      .def_property_readonly("scenario", [](const PySnapshot& s) { return s.scenario; }, "the Scenario (with the episode's seed)")
      .def_property_readonly("input_runs", [](const PySnapshot& s) { return s.inputs->size(); },
                             "runs of equal steps in the input log (its size: 16 n bytes each with commands)")
      .def("__repr__", [](const PySnapshot& s) {
        return "<flockbox.Snapshot '" + s.scenario.model->name + "' step " + std::to_string(s.step_index) + ">"; });

  SimClass cls(m, "Simulation", R"doc(
One run of a scenario: the C++ step (sense -> graph -> nominal law -> safety filter -> actuate ->
Box2D -> record) driven from Python.

State arrays (positions, headings, speeds, gradients) are the bodies *now*: before the first step,
the initial state. Command, status and edge arrays are the decisions of the *last* step taken.
Every property returns a fresh array (float64 unless stated).)doc");
  bind_episode(cls);
  bind_body_state(cls);
  bind_last_step(cls);
  bind_run_outputs(cls);
}

// Used by render() (bind_run.cpp).
SimHandle* sim_handle_or_null(py::handle sim) {
  return py::isinstance<PySimulation>(sim) ? sim.cast<PySimulation&>().handle.get() : nullptr;
}

}  // namespace flockbox::python
